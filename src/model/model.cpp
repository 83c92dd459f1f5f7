#include "nomoto/core/format.hpp"
#include "nomoto/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace nomoto {
namespace {

std::vector<ParamInfo> base_params(BaseModel b) {
  const double inf = std::numeric_limits<double>::infinity();
  auto with = [](ParamInfo p, ParamRole r) {
    p.role = r;
    return p;
  };
  if (b == BaseModel::kNomoto1) {
    return {with({"K", "1/s", -inf, inf, 0.05, "turning ability (steady r per unit delta)"}, ParamRole::kGain),
            with({"T", "s", -inf, inf, 30.0, "time constant: quick response and course stability"},
                 ParamRole::kTimeConstant)};
  }
  return {with({"K", "1/s", -inf, inf, 0.05, "turning ability"}, ParamRole::kGain),
          with({"T1", "s", -inf, inf, 30.0, "dominant time constant (negative: course-unstable)"},
               ParamRole::kTimeConstant),
          with({"T2", "s", -inf, inf, 3.0, "small time constant"}, ParamRole::kSecondTimeConstant),
          with({"T3", "s", -1e4, 1e4, 5.0, "rudder-rate lead time constant"}, ParamRole::kLeadTime)};
}


}  // namespace

Model::Model(const Model& other) { *this = other; }

Model& Model::operator=(const Model& other) {
  if (this == &other) return *this;
  Model m = parse(other.spec_);
  *this = std::move(m);
  return *this;
}

Model Model::parse(const std::string& spec) {
  Model m;
  m.spec_ = spec;
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : spec) {
    if (ch == '+') {
      parts.push_back(cur);
      cur.clear();
    } else if (!std::isspace(static_cast<unsigned char>(ch))) {
      cur += ch;
    }
  }
  parts.push_back(cur);
  if (parts.empty() || parts[0].empty()) {
    throw std::invalid_argument("model spec '" + spec +
                                "' is empty; it starts with a base model: nomoto1 or nomoto2");
  }
  if (parts[0] == "nomoto1") {
    m.base_ = BaseModel::kNomoto1;
  } else if (parts[0] == "nomoto2") {
    m.base_ = BaseModel::kNomoto2;
  } else {
    std::string known;
    for (const auto& n : effect_names()) known += ", " + n;
    throw std::invalid_argument("model spec '" + spec + "' must start with a base model (nomoto1 or nomoto2), not '" +
                                parts[0] + "'; effects known: " + known.substr(2));
  }
  for (size_t i = 1; i < parts.size(); ++i) {
    const std::string& name = parts[i];
    if (name.empty()) throw std::invalid_argument("model spec '" + spec + "' has an empty part");
    if (name == "nomoto1" || name == "nomoto2") {
      throw std::invalid_argument("model spec '" + spec + "': base model '" + name +
                                  "' may only come first");
    }
    if (m.has_effect(name)) {
      throw std::invalid_argument("model spec '" + spec + "' names effect '" + name + "' twice");
    }
    auto e = make_effect(name);  // throws, listing the known names
    for (const auto& x : m.effects_) {
      const bool a = holds_special_case(*x, name);
      if (a || holds_special_case(*e, x->name()))
        throw std::invalid_argument("model spec '" + spec + "': " + (a ? x->name() : name) + " holds " +
                                    (a ? name : x->name()) + " as a special case; a model has one or the other");
    }
    if (e->makes_second_order()) {
      if (m.base_ == BaseModel::kNomoto2) {
        throw std::invalid_argument("model spec '" + spec +
                                    "': second_order turns nomoto1 into nomoto2; nomoto2 already is");
      }
      m.base_ = BaseModel::kNomoto2;
    }
    m.effects_.push_back(std::move(e));
  }
  m.build_blocks();
  return m;
}

void Model::build_blocks() {
  blocks_.clear();
  size_t off = 0;
  ParamBlock base;
  base.name = base_ == BaseModel::kNomoto1 ? "nomoto1" : "nomoto2";
  base.params = base_params(base_);
  base.offset = off;
  off += base.params.size();
  blocks_.push_back(base);
  has_yaw_terms_ = false;
  has_forcing_ = false;
  has_rudder_map_ = false;
  for (const auto& e : effects_) {
    ParamBlock b;
    b.name = e->name();
    b.params = e->params();
    b.effect = e.get();
    b.offset = off;
    off += b.params.size();
    has_yaw_terms_ = has_yaw_terms_ || e->has_yaw_term();
    has_forcing_ = has_forcing_ || e->has_forcing();
    has_rudder_map_ = has_rudder_map_ || e->has_rudder_map();
    blocks_.push_back(b);  // parameterless effects keep a block too, for reporting
  }
  num_params_ = off;
}

bool Model::has_effect(const std::string& name) const {
  for (const auto& e : effects_)
    if (e->name() == name) return true;
  return false;
}

std::vector<std::string> Model::param_names() const {
  std::vector<std::string> names;
  for (const auto& b : blocks_)
    for (const auto& p : b.params) names.push_back(b.name + "." + p.name);
  return names;
}

std::optional<size_t> Model::find_param(const std::string& name) const {
  const auto dot = name.find('.');
  for (const auto& b : blocks_) {
    for (size_t i = 0; i < b.params.size(); ++i) {
      const std::string full = b.name + "." + b.params[i].name;
      if (full == name) return b.offset + i;
      if (dot == std::string::npos && b.effect == nullptr && b.params[i].name == name)
        return b.offset + i;
    }
  }
  return std::nullopt;
}

std::optional<size_t> Model::find_role(ParamRole role) const {
  for (const auto& b : blocks_)
    for (size_t j = 0; j < b.params.size(); ++j)
      if (b.params[j].role == role) return b.offset + j;
  return std::nullopt;
}

std::string Model::role_name(ParamRole role) const {
  const auto i = find_role(role);
  return i ? param_names()[*i] : std::string();
}

const ParamInfo& Model::param_info(size_t index) const {
  for (const auto& b : blocks_)
    if (index >= b.offset && index < b.offset + b.params.size()) return b.params[index - b.offset];
  throw std::out_of_range("parameter index out of range");
}

YawCoefficients Model::coefficients(const double* p, const Signals& s, const ModelContext& ctx) const {
  YawCoefficients c;
  c.K = p[0];
  c.T1 = p[1];
  if (base_ == BaseModel::kNomoto2) {
    c.T2 = p[2];
    c.T3 = p[3];
  }
  for (size_t i = 1; i < blocks_.size(); ++i)
    blocks_[i].effect->contribute(c, p + blocks_[i].offset);
  for (size_t i = 1; i < blocks_.size(); ++i)
    blocks_[i].effect->scale(c, s, ctx, p + blocks_[i].offset);
  if (has_forcing_)
    for (size_t i = 1; i < blocks_.size(); ++i)
      blocks_[i].effect->force(c, s.t_s, p + blocks_[i].offset);
  return c;
}

double Model::apply_rudder_maps(double delta, const double* p) const {
  for (size_t i = 1; i < blocks_.size(); ++i)
    if (blocks_[i].effect->has_rudder_map()) delta = blocks_[i].effect->rudder_map(delta, p + blocks_[i].offset);
  return delta;
}

double Model::yaw_terms(double r, const YawCoefficients& c, const double* p) const {
  double n = 0.0;
  for (size_t i = 1; i < blocks_.size(); ++i)
    n += blocks_[i].effect->yaw_term(r, c, p + blocks_[i].offset);
  return n;
}

void Model::yaw_rhs(const YawCoefficients& c, const double* p, double delta, const double* y, double* ydot) const {
  const double d = effective_rudder(delta, p) + c.bias_rad;
  const double r = y[1];
  double lhs = r + c.p * r * r * r;
  if (has_yaw_terms_) lhs += yaw_terms(r, c, p);
  ydot[0] = r;
  if (base_ == BaseModel::kNomoto1) {
    ydot[1] = (c.K * d - lhs) / c.T1;
    return;
  }
  const double t1t2 = c.T1 * c.T2;
  const double rdot = y[2] + c.K * c.T3 * d / t1t2;
  ydot[1] = rdot;
  ydot[2] = (c.K * d - lhs - (c.T1 + c.T2) * rdot) / t1t2;
}

double Model::sensor_delay_s(const std::vector<double>& p) const {
  double d = 0.0;
  for (size_t i = 1; i < blocks_.size(); ++i)
    d += blocks_[i].effect->sensor_delay_s(p.data() + blocks_[i].offset);
  return d;
}

double Model::rudder_rate_limit_radps(const std::vector<double>& p) const {
  double rate = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < blocks_.size(); ++i)
    rate = std::min(rate, blocks_[i].effect->rudder_rate_limit_radps(p.data() + blocks_[i].offset));
  return rate;
}

bool Model::needs_speed() const {
  for (const auto& e : effects_)
    if (e->needs_speed()) return true;
  return false;
}

std::string Model::check(const std::vector<double>& p, bool allow_unstable) const {
  if (p.size() != num_params_) {
    return "model " + spec_ + " has " + std::to_string(num_params_) + " parameters, got " +
           std::to_string(p.size());
  }
  const std::string unstable_hint = " (a course-unstable ship needs allow_unstable = true)";
  for (const auto& b : blocks_) {
    for (size_t i = 0; i < b.params.size(); ++i) {
      const ParamInfo& info = b.params[i];
      const double v = p[b.offset + i];
      const std::string what = (b.effect ? b.name + "." : std::string()) + info.name + " = " +
                               fmt(v) + " " + info.unit;
      if (!std::isfinite(v)) return what + ": must be a finite number";
      if (v < info.lower || v > info.upper) {
        return what + ": must be in [" + fmt(info.lower) + ", " + fmt(info.upper) + "]";
      }
    }
  }
  const double K = p[0], T1 = p[1];
  const std::string tname = base_ == BaseModel::kNomoto1 ? "T" : "T1";
  if (K == 0.0) return "K = 0 1/s: must be nonzero (> 0 for a course-stable ship)";
  if (T1 == 0.0) return tname + " = 0 s: must be nonzero (> 0 for a course-stable ship)";
  if (!allow_unstable) {
    if (K < 0.0) return "K = " + fmt(K) + " 1/s: must be > 0" + unstable_hint;
    if (T1 < 0.0) return tname + " = " + fmt(T1) + " s: must be > 0" + unstable_hint;
  }
  if (base_ == BaseModel::kNomoto2) {
    const double T2 = p[2];
    if (T2 == 0.0) return "T2 = 0 s: must be nonzero (> 0 for a course-stable ship)";
    if (!allow_unstable && T2 < 0.0) return "T2 = " + fmt(T2) + " s: must be > 0" + unstable_hint;
    if (std::abs(T2) > std::abs(T1)) {
      return "T2 = " + fmt(T2) + " s: must satisfy abs(T2) <= abs(T1) = " + fmt(std::abs(T1)) +
             " s (T1 is the dominant time constant)";
    }
  }
  return {};
}

}  // namespace nomoto
