// Naming a change: the window since it began fitted with each candidate
// (ident's fit, warm-started from the model, one parameter free).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <map>

#include "nomoto/ident/fit.hpp"
#include "nomoto/watch/watch.hpp"

namespace nomoto {

std::vector<Candidate> candidates(const std::string& spec, const std::vector<double>& params) {
  const Model m = Model::parse(spec);
  if (params.size() != m.num_params())
    throw std::invalid_argument("the model " + spec + ": " + std::to_string(params.size()) + " values for " +
                                std::to_string(m.num_params()) + " parameters");
  std::vector<Candidate> out;
  if (const auto k = m.find_role(ParamRole::kGain)) out.push_back({m.blocks().front().name, spec, params, *k});
  const auto known = effect_names();
  for (const std::string e : {"rudder_bias", "sensor_delay"}) {
    if (std::find(known.begin(), known.end(), e) == known.end()) continue;
    Candidate c;
    c.effect = e;
    c.spec = m.has_effect(e) ? spec : spec + "+" + e;
    const Model cm = Model::parse(c.spec);
    for (const auto& name : cm.param_names()) {
      const auto i = m.find_param(name);
      const auto& info = cm.param_info(*cm.find_param(name));
      c.params.push_back(i ? params[*i] : std::isfinite(info.null_value) ? info.null_value : info.typical);
    }
    for (const auto& b : cm.blocks())
      if (b.name == e && !b.params.empty()) c.free = b.offset;
    out.push_back(c);
  }
  return out;
}

namespace {
struct Tried {
  const Candidate* c = nullptr;
  FitResult fit;
  double gain = -1.0;  ///< the fraction of the window's squared heading error it removes
  bool significant = false;
};

/// A change a ship can make within an hour: K within a factor of 3 of its
/// own (never of the other sign), a helm within 10 deg, a delay within 10 s.
bool plausible(ParamRole role, double was, double now) {
  switch (role) {
    case ParamRole::kGain: return now / was >= 1.0 / 3 && now / was <= 3;
    case ParamRole::kRudderBias: return std::abs(now - was) <= 10;
    case ParamRole::kDelay: return now >= 0 && now <= 10;
    default: return true;
  }
}

FitOptions window_options() {
  FitOptions fo;
  fo.shooting = Shooting::kSingle;
  fo.known_disturbance = false;  // (a ship never measures the seaway)
  fo.max_iterations = 30;
  return fo;
}
}  // namespace

Naming name_change(const TimeSeries& window, const std::string& spec, const std::vector<double>& params,
                   const WatchOptions& o, const std::map<std::string, double>& floor_se,
                   const std::array<double, 3>& start) {
  Naming out;
  FitOptions base = window_options();
  if (std::isfinite(start[0]) && std::isfinite(start[1]) && std::isfinite(start[2])) {
    base.estimate_initial_state = !o.anchored_start;
    base.start_states = {start};
  }
  const FitResult null = evaluate_model({window}, spec, params, base);
  const double e0 = null.cost;
  if (!(e0 > 0)) return out;
  const auto cands = candidates(spec, params);
  std::vector<Tried> tried;
  for (const auto& c : cands) {
    const Model cm = Model::parse(c.spec);
    FitOptions fo = base;
    const auto names = cm.param_names();
    for (size_t i = 0; i < names.size(); ++i) {
      if (i != c.free) fo.fixed.push_back(names[i]);
      double start = c.params[i];
      if (i == c.free && cm.param_info(i).role == ParamRole::kDelay) start = std::max(start, 0.5);
      fo.start.emplace_back(names[i], start);
    }
    Tried t;
    t.c = &c;
    try {
      t.fit = fit_model({window}, c.spec, fo);
    } catch (const std::exception&) {
      continue;  // (this candidate cannot be fitted on the window: it does not name it)
    }
    if (!std::isfinite(t.fit.cost)) continue;
    t.gain = (e0 - t.fit.cost) / e0;
    const double v = t.fit.params[c.free];
    double se = t.fit.stderr_[c.free];
    const auto fl = floor_se.find(c.effect);
    if (fl != floor_se.end() && std::isfinite(fl->second)) se = std::hypot(se, fl->second);
    t.fit.stderr_[c.free] = se;
    t.significant = std::isfinite(se) && se > 0 && std::abs(v - c.params[c.free]) > 1.96 * se &&
                    plausible(cm.param_info(c.free).role, c.params[c.free], v);
    tried.push_back(std::move(t));
  }
  // (a fit outside what a ship does, or not told from no change, competes with nothing)
  tried.erase(std::remove_if(tried.begin(), tried.end(), [](const Tried& t) { return !t.significant; }), tried.end());
  std::sort(tried.begin(), tried.end(), [](const Tried& a, const Tried& b) { return a.gain > b.gain; });
  if (tried.empty()) return out;
  const Tried& best = tried.front();
  const double second_cost = tried.size() > 1 ? tried[1].fit.cost : null.cost;
  if (best.gain < o.explains || second_cost < (1 + o.margin) * best.fit.cost) return out;
  const Candidate& c = *best.c;
  out.effect = c.effect;
  out.spec = c.spec;
  out.values = c.params;
  out.values[c.free] = best.fit.params[c.free];
  const std::string full = best.fit.names[c.free];
  const size_t dot = full.find('.');
  WatchParam p;
  p.block = full.substr(0, dot);
  p.name = dot == std::string::npos ? full : full.substr(dot + 1);
  p.value = best.fit.params[c.free];
  p.ci95_low = p.value - 1.96 * best.fit.stderr_[c.free];
  p.ci95_high = p.value + 1.96 * best.fit.stderr_[c.free];
  out.params.push_back(p);
  return out;
}

}  // namespace nomoto
