// The fit's problem (fit_problem.hpp): set up from the options (which
// parameters are free, held or per file, their starts, bounds and scales,
// the initial states) and its shooting segments.
#include "fit_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "nomoto/core/units.hpp"
#include "nomoto/gear/steering_gear.hpp"

namespace nomoto::ident_detail {

std::vector<std::pair<size_t, size_t>> shooting_segments(const Prepared& d, bool multiple, double segment_s) {
  if (!multiple) return {{0, d.t.size()}};
  std::vector<std::pair<size_t, size_t>> segs;
  size_t a = 0;
  while (a < d.t.size()) {
    size_t b = a + 1;  // at least one sample: the loop always advances
    while (b < d.t.size() && d.t[b] - d.t[a] < segment_s) ++b;
    if (d.t.size() - b < 20) b = d.t.size();
    segs.push_back({a, b});
    a = b;
  }
  return segs;
}

Eigen::VectorXd Problem::pack(const std::vector<double>& mp, const std::vector<double>& ics,
                              const std::vector<double>& pfv) const {
  const size_t npf = pf.size();
  Eigen::VectorXd th(ntheta());
  for (size_t j = 0; j < free.size(); ++j) th(j) = mp[free[j]];
  for (size_t f = 0; f < files.size(); ++f) {
    for (size_t si = 0; si < nseg[f]; ++si)
      for (size_t j = 0; j < n_ic; ++j) th(th_ic(f, j, si)) = ics[ic_at(f, j, si)];
    for (size_t k = 0; k < npf; ++k) th(th_pf(f, k)) = pfv[f * npf + k];
  }
  return th;
}

void Problem::unpack(const Eigen::VectorXd& th, const std::vector<double>& mp0, const std::vector<double>& ics0,
                     const std::vector<double>& pfv0, std::vector<double>* m, std::vector<double>* ic,
                     std::vector<double>* pv) const {
  const size_t npf = pf.size();
  *m = mp0;
  *ic = ics0;
  *pv = pfv0;
  for (size_t j = 0; j < free.size(); ++j) (*m)[free[j]] = std::clamp(th(j), lower[free[j]], upper[free[j]]);
  for (size_t f = 0; f < files.size(); ++f) {
    for (size_t si = 0; si < nseg[f]; ++si)
      for (size_t j = 0; j < n_ic; ++j) (*ic)[ic_at(f, j, si)] = th(th_ic(f, j, si));
    for (size_t k = 0; k < npf; ++k) (*pv)[f * npf + k] = std::clamp(th(th_pf(f, k)), lower[pf[k]], upper[pf[k]]);
  }
}

std::vector<std::pair<size_t, size_t>> Problem::segments_of(size_t f) const {
  return shooting_segments(files[f], cont, opt.segment_s);
}

namespace {

/// An effect the exact discretisation holds: the second order (its
/// parameters are the base's T2, T3), or a rudder bias or a delay of the
/// measurements with no other term (linear_fit.hpp).
bool linear_in_state(const Effect& e) {
  if (e.has_yaw_term() || e.has_rudder_map() || e.has_forcing() || e.needs_speed()) return false;
  const auto ps = e.params();
  if (ps.empty()) return e.makes_second_order();
  return ps.size() == 1 && (ps[0].role == ParamRole::kRudderBias || ps[0].role == ParamRole::kDelay);
}

/// The exact discretisation replaces CVODES where the model is linear in its state.
void choose_linear_path(Problem& P) {
  const Model& model = P.model;
  // linear in the state: a second order, a rudder bias and a delay on top of the base
  bool linear = P.opt.exact_linear && !P.cont;
  for (const auto& e : model.effects()) linear = linear && linear_in_state(*e);
  if (!linear) return;
  auto at = [&](ParamRole role) {
    const auto i = model.find_role(role);
    return i ? static_cast<int>(*i) : -1;
  };
  P.linear = true;
  P.iK = at(ParamRole::kGain);
  P.iT1 = at(ParamRole::kTimeConstant);
  P.iT2 = at(ParamRole::kSecondTimeConstant);
  P.iT3 = at(ParamRole::kLeadTime);
  P.ibias = at(ParamRole::kRudderBias);
  P.idelay = at(ParamRole::kDelay);
}

/// Start values, scales and bounds: the base model's from the equation-error
/// regression, each effect's from its own start() and fit_scales(), then the
/// options' starts.
void starts_and_scales(Problem& P, const std::vector<TimeSeries>& series, FitStart* S) {
  const Model& model = P.model;
  const FitOptions& opt = P.opt;
  const std::string& spec = model.spec();
  const size_t np = model.num_params();
  std::vector<double>& mp = S->mp;
  DataSummary& summary = S->summary;
  mp.assign(np, 0.0);
  summary = summarise(P.files, series);
  if (const auto rate = model.find_role(ParamRole::kRudderRate)) {
    // The regression start needs the rudder the ship saw, not the command:
    // pass each command through a gear at the effect's start rate, from rest.
    double rate0 = 2.0;
    for (const auto& b : model.blocks())
      if (b.effect && *rate >= b.offset && *rate < b.offset + b.params.size()) {
        std::vector<double> s(b.params.size(), 0.0);
        b.effect->start(summary, s.data());
        rate0 = s[*rate - b.offset];
      }
    std::vector<Prepared> seen = P.files;
    for (auto& d : seen) {
      double delta = 0.0;
      for (size_t i = 0; i < d.delta.size(); ++i) {
        if (i > 0) delta = gear_step(delta, d.delta[i], 0.0, rate0 * kRad, d.t[i] - d.t[i - 1]);
        d.delta[i] = delta;
      }
    }
    data_start(seen, &summary);
  }
  P.scale.assign(np, 1.0);
  P.lower.assign(np, -INFINITY);
  P.upper.assign(np, INFINITY);
  for (size_t i = 0; i < np; ++i) {
    const ParamInfo& info = model.param_info(i);
    P.lower[i] = info.lower;
    P.upper[i] = info.upper;
  }
  double K0 = summary.K0, T0 = summary.T0;  // the base's start, unless an effect implies another
  for (const auto& e : model.effects()) e->base_start(summary, &K0, &T0);
  for (const auto& b : model.blocks()) {
    if (b.effect) {
      if (b.params.empty()) continue;
      b.effect->start(summary, &mp[b.offset]);
      b.effect->fit_scales(summary, &P.scale[b.offset]);
      continue;
    }
    for (size_t j = 0; j < b.params.size(); ++j) {
      const ParamRole role = b.params[j].role;
      const size_t i = b.offset + j;
      if (role == ParamRole::kGain) mp[i] = K0, P.scale[i] = std::abs(K0);
      else if (role == ParamRole::kTimeConstant) mp[i] = T0, P.scale[i] = std::abs(T0);
      else mp[i] = 0.1 * std::abs(T0), P.scale[i] = 1.0;  // T2, T3
    }
  }
  for (const auto& [name, v] : opt.start) {
    auto idx = model.find_param(name);
    if (!idx) throw std::invalid_argument("start value for unknown parameter " + name + " of model " + spec);
    mp[*idx] = v;
  }
}

/// Which parameters are held, per file or shared and free; the per-file values.
void estimated_set(Problem& P, const std::vector<double>* fixed_params, FitStart* S) {
  const Model& model = P.model;
  const FitOptions& opt = P.opt;
  const std::string& spec = model.spec();
  const size_t np = model.num_params();
  std::vector<double>& mp = S->mp;
  std::vector<double>& pfv = S->pfv;
  P.is_fixed.assign(np, false);
  if (fixed_params) {
    mp = *fixed_params;
    P.is_fixed.assign(np, true);
  }
  for (const auto& name : opt.fixed) {
    auto idx = model.find_param(name);
    if (!idx) throw std::invalid_argument("cannot fix unknown parameter " + name + " of model " + spec);
    P.is_fixed[*idx] = true;
  }
  for (const auto& name : opt.per_file) {
    auto idx = model.find_param(name);
    if (!idx) throw std::invalid_argument("cannot estimate unknown parameter " + name + " of model " + spec + " per file");
    if (!model.param_info(*idx).per_file)
      throw std::invalid_argument("parameter " + name + " cannot be estimated per file (its effect does not declare it so)");
    if (std::find(P.pf.begin(), P.pf.end(), *idx) == P.pf.end()) P.pf.push_back(*idx);
  }
  for (size_t i = 0; i < np; ++i)
    if (!P.is_fixed[i] && std::find(P.pf.begin(), P.pf.end(), i) == P.pf.end()) P.free.push_back(i);
  pfv.assign(P.pf.size() * P.files.size(), 0.0);
  for (size_t f = 0; f < P.files.size(); ++f)
    for (size_t k = 0; k < P.pf.size(); ++k) pfv[f * P.pf.size() + k] = mp[P.pf[k]];
  for (const auto& [name, values] : opt.start_per_file) {
    auto idx = model.find_param(name);
    const auto at = idx ? std::find(P.pf.begin(), P.pf.end(), *idx) : P.pf.end();
    if (at == P.pf.end() || values.size() != P.files.size()) continue;
    for (size_t f = 0; f < P.files.size(); ++f)
      if (std::isfinite(values[f])) pfv[f * P.pf.size() + (at - P.pf.begin())] = values[f];
  }
}

/// Norrbin's coordinates where the model has a cubic (unless one of K, T, p is held or per file).
void norrbin_coordinates(Problem& P, FitStart* S) {
  const Model& model = P.model;
  std::vector<double>& mp = S->mp;
  if (const auto cubic = model.find_role(ParamRole::kCubic); cubic && !P.linear) {
    Norrbin n;
    n.iK = static_cast<int>(*model.find_role(ParamRole::kGain));
    n.iT = static_cast<int>(*model.find_role(ParamRole::kTimeConstant));
    n.ip = static_cast<int>(*cubic);
    bool usable = mp[n.iT] != 0.0;
    for (int i : {n.iK, n.iT, n.ip})
      usable = usable && !P.is_fixed[i] && std::find(P.pf.begin(), P.pf.end(), static_cast<size_t>(i)) == P.pf.end();
    if (usable) {
      const double T0 = mp[n.iT];
      P.scale[n.iK] = std::max(std::abs(mp[n.iK]), P.scale[n.iK]) / std::abs(T0);
      P.scale[n.ip] = std::max(std::abs(mp[n.ip]), P.scale[n.ip]) / std::abs(T0);
      P.scale[n.iT] = 1.0 / std::abs(T0);
      for (int i : {n.iK, n.iT, n.ip}) P.lower[i] = -INFINITY, P.upper[i] = INFINITY;
      n.to_internal(mp.data());
      P.norrbin = n;
    }
  }
}

/// The initial states (of each segment with continuity): heading offset 0,
/// the measured yaw rate and its derivative, or the options' start states.
void initial_states(Problem& P, FitStart* S) {
  const FitOptions& opt = P.opt;
  std::vector<double>& ics = S->ics;
  P.layout();
  ics.assign(P.num_ics(), 0.0);
  for (size_t f = 0; f < P.files.size(); ++f) {
    const auto segs = P.segments_of(f);
    const auto& d = P.files[f];
    for (size_t si = 0; si < P.nblk[f]; ++si) {
      const size_t a = P.cont ? segs[si].first : 0;
      ics[P.ic_at(f, 0, si)] = d.psi_s[a] - d.psi[a];
      ics[P.ic_at(f, 1, si)] = d.r_s[a];
      if (P.n_ic > 2) ics[P.ic_at(f, 2, si)] = d.rdot_s[a];
    }
    if (opt.start_states.size() == P.files.size()) {
      const auto& s = opt.start_states[f];
      if (std::isfinite(s[0])) ics[P.ic_at(f, 0)] = s[0] * kRad - d.psi[0];
      if (std::isfinite(s[1])) ics[P.ic_at(f, 1)] = s[1] * kRad;
      if (P.n_ic > 2 && std::isfinite(s[2])) ics[P.ic_at(f, 2)] = s[2] * kRad;
    }
  }
}

}  // namespace

FitStart set_up(Problem& P, const std::vector<TimeSeries>& series, const std::vector<double>* fixed_params,
                Shooting how) {
  const bool multiple = how == Shooting::kMultiple;
  const Model& model = P.model;
  const FitOptions& opt = P.opt;
  FitStart S;
  for (const auto& ts : series) P.files.push_back(prepare(ts, model, opt));
  P.n_ic = model.second_order() ? 3 : 2;
  P.ic = opt.estimate_initial_state && !multiple;
  P.cont = how == Shooting::kContinuity;
  choose_linear_path(P);
  starts_and_scales(P, series, &S);
  estimated_set(P, fixed_params, &S);
  norrbin_coordinates(P, &S);
  initial_states(P, &S);
  return S;
}

}  // namespace nomoto::ident_detail
