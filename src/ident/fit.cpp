// The fit's policy: the problem set up from the options, one bounded
// Levenberg-Marquardt over it, the standard errors, the whole-run and
// short-horizon errors beside the criterion, and the fallback from single
// shooting to continuity and multiple shooting (fit_model).
#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include "nomoto/core/parallel.hpp"

#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/ident/least_squares.hpp"
#include "linear_fit.hpp"
#include "sparse_rows.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/sim/integrator.hpp"

#include "fit_covariance.hpp"
#include "fit_data.hpp"
#include "fit_problem.hpp"
#include "fit_residuals.hpp"
#include "signal_stats.hpp"

namespace nomoto {
namespace {
using namespace ident_detail;

/// A yaw time constant of the base model (T, T1, T2; not the lead T3).
bool time_constant(const ParamInfo& p) {
  return p.role == ParamRole::kTimeConstant || p.role == ParamRole::kSecondTimeConstant;
}

/// Beside the criterion: each file's whole-run simulation (from its first
/// segment's state where the fit was continuity) and short-horizon
/// prediction errors, and the pooled ones.
void whole_run_and_prediction(Problem& P, const std::vector<double>& mp, const std::vector<double>& ics,
                              const std::vector<double>& pfv, bool multiple, const std::vector<FileFit>& per_file,
                              FitResult* out) {
  FitResult& R = *out;
  // whole-run simulation and short-horizon prediction, beside the criterion
  std::vector<FileFit> sim_files, pred_files;
  Eigen::VectorXd tmp;
  bool sim_ok = true;
  if (P.cont) {
    // the whole run from each file's first segment's state
    std::vector<double> ics1;
    for (size_t f = 0; f < P.files.size(); ++f)
      for (size_t j = 0; j < P.n_ic; ++j) ics1.push_back(ics[P.ic_at(f, j)]);
    P.cont = false;
    P.layout();
    sim_ok = evaluate(P, mp, ics1, pfv, &tmp, nullptr, &sim_files, false);
    P.cont = true;
    P.layout();
    if (sim_ok)
      for (size_t f = 0; f < R.files.size(); ++f) R.files[f].model_heading_deg = sim_files[f].model_heading_deg;
  } else if (multiple || !P.ic) {
    sim_ok = evaluate(P, mp, ics, pfv, &tmp, nullptr, &sim_files, false);
  } else {
    sim_files = per_file;  // single shooting: the criterion is the whole-run simulation
  }
  const bool pred_ok = evaluate(P, mp, ics, pfv, &tmp, nullptr, &pred_files, true);
  double ss = 0, ss_sim = 0, ss_pred = 0;
  size_t cnt = 0;
  for (size_t f = 0; f < R.files.size(); ++f) {
    auto& ff = R.files[f];
    ff.sim_rms_heading_deg = sim_ok ? sim_files[f].rms_heading_deg : NAN;
    ff.pred_rms_heading_deg = pred_ok ? pred_files[f].rms_heading_deg : NAN;
    if (multiple && sim_ok) {
      ff.psi0_deg = sim_files[f].psi0_deg;
      ff.r0_degps = sim_files[f].r0_degps;
    }
    ss += ff.rms_heading_deg * ff.rms_heading_deg * ff.samples;
    ss_sim += ff.sim_rms_heading_deg * ff.sim_rms_heading_deg * ff.samples;
    ss_pred += ff.pred_rms_heading_deg * ff.pred_rms_heading_deg * ff.samples;
    cnt += ff.samples;
  }
  R.rms_heading_deg = std::sqrt(ss / cnt);
  R.sim_rms_heading_deg = std::sqrt(ss_sim / cnt);
  R.pred_rms_heading_deg = std::sqrt(ss_pred / cnt);
}

/// A point the fit may try: every yaw time constant at least the sampling
/// interval (a shorter one is beyond what the data resolve), a gain that is
/// not 0, and a second order with 0 < T2 <= |T1|.
bool resolvable(const Model& model, double sample_s, const std::vector<double>& m) {
  for (size_t i = 0; i < model.num_params(); ++i) {
    const ParamInfo& info = model.param_info(i);
    if (time_constant(info) && std::abs(m[i]) < std::max(0.05, sample_s)) return false;
    if (info.role == ParamRole::kGain && m[i] == 0.0) return false;
  }
  if (model.second_order()) {
    const double T1 = m[*model.find_role(ParamRole::kTimeConstant)];
    const double T2 = m[*model.find_role(ParamRole::kSecondTimeConstant)];
    if (T2 <= 0.0 || std::abs(T2) > std::abs(T1)) return false;
  }
  return true;
}

/// The Levenberg-Marquardt's stopping rules (and the fit's progress lines).
LeastSquaresOptions lm_options(const FitOptions& opt, const std::string& spec) {
  LeastSquaresOptions lo;
  lo.max_iterations = opt.max_iterations;
  // Converged when the model predicts less decrease than the simulation's own
  // noise can resolve (chi-square units): at the first trial, or once a trial
  // has failed there; or when an accepted step gains less than that.
  lo.predicted_abs = 0.01;
  lo.predicted_rel = 1e-6;
  lo.predicted_retry_abs = 0.5;
  lo.predicted_retry_rel = 1e-5;
  lo.decrease_abs = 0.1;
  lo.decrease_rel = 1e-5;
  if (opt.progress) {
    lo.on_accept = [&opt, spec](int it, double cost, double lambda) {
      char b[256];
      std::snprintf(b, sizeof b, "%s: iteration %d cost %.6g lambda %.2g", spec.c_str(), it, cost, lambda);
      opt.progress(it, b);
    };
    lo.on_reject = [&opt, spec](int it, int trial, double lambda, double predicted) {
      char b[256];
      std::snprintf(b, sizeof b, "%s: iteration %d trial %d rejected (lambda %.2g, predicted decrease %.3g)",
                    spec.c_str(), it, trial, lambda, predicted);
      opt.progress(it, b);
    };
  }
  return lo;
}

/// The estimate of a finished Levenberg-Marquardt into R: convergence, the
/// parameters (a per-file one's value over the files into mp), the files,
/// the standard errors, which parameters sit on a bound.
void estimate_into(const Problem& P, const LeastSquaresResult& L, const std::vector<double>& pfv,
                   const std::vector<FileFit>& per_file, std::vector<double>* mp_out, FitResult* out) {
  FitResult& R = *out;
  std::vector<double>& mp = *mp_out;
  const size_t np = P.model.num_params(), npf = P.pf.size();
  const auto names = P.model.param_names();
  const Eigen::VectorXd& res = L.r;
  const Eigen::MatrixXd& J = L.J;
  R.converged = L.converged;
  R.termination = L.termination;
  R.stopped = L.stopped;
  R.iterations = L.iterations;
  R.params = mp;
  R.cost = L.cost;
  R.fixed = P.is_fixed;
  R.stderr_.assign(np, 0.0);
  R.fitted_z.assign(np, NAN);
  R.at_bound.assign(np, false);
  for (size_t i : P.pf) R.per_file.push_back(names[i]);
  R.files = per_file;
  for (size_t f = 0; f < R.files.size(); ++f) {
    R.files[f].per_file_values.assign(pfv.begin() + f * npf, pfv.begin() + (f + 1) * npf);
    R.files[f].per_file_stderr.assign(npf, 0.0);
  }
  per_file_values(P, pfv, &mp, &R);
  R.params = mp;
  P.norrbin.to_model(R.params.data());
  standard_errors(P, res, J, per_file, mp, &R);
  for (size_t i = 0; i < np; ++i)
    R.at_bound[i] = !P.is_fixed[i] && (mp[i] <= P.lower[i] + 1e-12 || mp[i] >= P.upper[i] - 1e-12);
}

/// One fit with the criterion `how` (kSingle, kMultiple or kContinuity; never kAuto).
FitResult solve(const std::vector<TimeSeries>& series, const std::string& spec, const FitOptions& opt,
                const std::vector<double>* fixed_params, Shooting how) {
  const bool multiple = how == Shooting::kMultiple;
  if (!(opt.segment_s > 0.0 && std::isfinite(opt.segment_s)))
    throw std::invalid_argument("multiple shooting segment length must be > 0 s (got " +
                                std::to_string(opt.segment_s) + ")");
  if (opt.max_iterations < 0) throw std::invalid_argument("max iterations must be >= 0");
  Model model = Model::parse(spec);
  Problem P(model, opt);
  FitStart S = set_up(P, series, fixed_params, how);
  std::vector<double>& mp = S.mp;
  std::vector<double>& ics = S.ics;
  std::vector<double>& pfv = S.pfv;
  const DataSummary& summary = S.summary;
  const auto names = model.param_names();
  const size_t np = model.num_params();
  const size_t npf = P.pf.size();
  auto unpack = [&](const Eigen::VectorXd& th, std::vector<double>* m, std::vector<double>* ic,
                    std::vector<double>* pv) { P.unpack(th, mp, ics, pfv, m, ic, pv); };

  FitResult R;
  R.model = spec;
  R.names = names;
  R.shooting = how;
  R.segment_s = multiple || P.cont ? opt.segment_s : 0.0;
  // The one bounded Levenberg-Marquardt (least_squares.hpp) over the free
  // parameters and, with single shooting, each file's initial state.
  LeastSquaresProblem lsq;
  lsq.lower = Eigen::VectorXd::Constant(P.ntheta(), -INFINITY);
  lsq.upper = Eigen::VectorXd::Constant(P.ntheta(), INFINITY);
  for (size_t j = 0; j < P.free.size(); ++j) {
    lsq.lower(j) = P.lower[P.free[j]];
    lsq.upper(j) = P.upper[P.free[j]];
  }
  for (size_t f = 0; f < P.files.size(); ++f)
    for (size_t k = 0; k < npf; ++k) {
      lsq.lower(P.th_pf(f, k)) = P.lower[P.pf[k]];
      lsq.upper(P.th_pf(f, k)) = P.upper[P.pf[k]];
    }
  std::vector<FileFit> per_file;
  bool at_start = true;  // the start values are evaluated as given; trials must be valid
  lsq.evaluate = [&](const Eigen::VectorXd& th, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    std::vector<double> m, ic, pv;
    unpack(th, &m, &ic, &pv);
    std::vector<double> mm = m;
    P.norrbin.to_model(mm.data());
    if (!at_start && !resolvable(model, summary.sample_s, mm)) return false;
    at_start = false;
    return evaluate(P, m, ic, pv, r, J, J ? &per_file : nullptr, multiple);
  };
  LeastSquaresOptions lo = lm_options(opt, spec);
  // The simulation's own resolution: the cost at the solver's tolerance
  // against a tenth of it. A whole-run simulation's global error can inflate
  // the cost by a percent (4 x 5,000 samples at rtol 1e-5: 193 of 20,727),
  // and a Gauss-Newton step that promises less than that is chasing it.
  lo.resolution = [&](const Eigen::VectorXd& th, double cost) {
    std::vector<double> m, ic, pv;
    unpack(th, &m, &ic, &pv);
    const double keep = P.opt.solver_rtol;
    P.opt.solver_rtol = keep / 10.0;
    Eigen::VectorXd r;
    const bool ok = evaluate(P, m, ic, pv, &r, nullptr, nullptr, multiple);
    P.opt.solver_rtol = keep;
    return ok && std::isfinite(r.squaredNorm()) ? std::abs(cost - 0.5 * r.squaredNorm()) : 0.0;
  };
  const LeastSquaresResult L = levenberg_marquardt(lsq, P.pack(mp, ics, pfv), lo);
  if (!L.started) {
    R.termination = "the simulation diverged at the start values";
    R.converged = false;
    R.params = mp;
    P.norrbin.to_model(R.params.data());
    R.simulations = P.simulations;
    R.stderr_.assign(np, 0.0);
    R.fitted_z.assign(np, NAN);
    R.fixed = P.is_fixed;
    R.at_bound.assign(np, false);
    return R;
  }
  unpack(L.x, &mp, &ics, &pfv);
  if (per_file.size() != P.files.size()) {  // nothing free: the Jacobian was never asked for
    Eigen::VectorXd r0;
    if (!evaluate(P, mp, ics, pfv, &r0, nullptr, &per_file, multiple)) per_file.clear();
  }
  estimate_into(P, L, pfv, per_file, &mp, &R);
  whole_run_and_prediction(P, mp, ics, pfv, multiple, per_file, &R);
  R.simulations = P.simulations;
  return R;
}

/// A single-shooting fit that must not stand: not converged, a marginal or
/// vanishing model, a whole-run simulation that diverged, or a course-unstable
/// linear part with nothing to bound it (its open-loop simulation grows
/// without limit). An unstable ship whose yaw equation has a stabilising
/// cubic (T < 0 with p < 0: Norrbin's n1 < 0, n3 > 0, a spiral loop) stands.
bool collapsed(const FitResult& r) {
  if (!r.converged) return true;
  const Model model = Model::parse(r.model);
  const double T = r.params[*model.find_role(ParamRole::kTimeConstant)];
  const double K = r.params[*model.find_role(ParamRole::kGain)];
  // (a time constant beyond 500 s is a collapse of T r' + r = K delta, but in
  // Norrbin's coordinates a nearly marginal ship, u = 1/T near 0, is a result)
  if ((std::abs(T) > 500.0 && !r.norrbin) || std::abs(K) < 1e-4 || !std::isfinite(r.sim_rms_heading_deg)) return true;
  if (T >= 0.0) return false;
  const YawCoefficients c = model.coefficients(r.params.data(), Signals{}, ModelContext{});
  return !(c.p < 0.0);
}

}  // namespace

const char* to_string(Shooting s) {
  switch (s) {
    case Shooting::kAuto: return "auto";
    case Shooting::kSingle: return "single";
    case Shooting::kMultiple: return "multiple";
    case Shooting::kContinuity: return "continuity";
  }
  return "?";
}

double FitResult::param(const std::string& full_name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == full_name) return params[i];
  throw std::invalid_argument("fit result has no parameter " + full_name);
}

std::string FitResult::report() const {
  std::ostringstream o;
  o.precision(5);
  o << "fit of " << model << " (" << to_string(shooting == Shooting::kContinuity ? Shooting::kMultiple : shooting)
    << " shooting";
  if (shooting == Shooting::kMultiple) o << ", " << segment_s << " s segments re-initialised from the measured state";
  if (shooting == Shooting::kContinuity)
    o << " with continuity: " << segment_s << " s segments, each its own estimated state, joined by penalties";
  o << ")\n";
  for (size_t i = 0; i < names.size(); ++i) {
    o << "  " << names[i] << " = " << params[i];
    if (fixed[i]) o << " (fixed)";
    else o << " +- " << stderr_[i];
    if (at_bound[i]) o << " (at its bound)";
    o << "\n";
  }
  if (const std::string n = describe(norrbin_form(*this)); !n.empty())
    o << "  " << n << (norrbin ? " (estimated as 1/T, K/T, p/T)" : "") << "\n";
  o << "  RMS heading " << rms_heading_deg << " deg (whole-run simulation " << sim_rms_heading_deg
    << " deg, short-horizon prediction " << pred_rms_heading_deg << " deg)\n";
  for (const auto& f : files)
    o << "    " << f.file << ": " << f.rms_heading_deg << " deg over " << f.samples << " samples\n";
  o << "  " << (converged ? "converged" : "NOT converged") << " after " << iterations << " iterations, "
    << simulations << " simulations: " << termination << "\n";
  return o.str();
}

FitResult fit_model(const std::vector<TimeSeries>& files, const std::string& spec, const FitOptions& o) {
  if (files.empty()) throw std::invalid_argument("fit needs at least one file");
  if (o.shooting == Shooting::kMultiple || o.shooting == Shooting::kContinuity)
    return solve(files, spec, o, nullptr, o.shooting);
  FitResult single = solve(files, spec, o, nullptr, Shooting::kSingle);
  if (o.shooting == Shooting::kSingle || !collapsed(single)) return single;
  // multiple shooting joined by continuity penalties: finite where a whole
  // run drifts away, and at its optimum the whole run's own (nearly)
  const std::string why = " (single shooting " +
                          (single.converged ? std::string("converged to an unstable or collapsed model")
                                            : "failed: " + single.termination);
  FitResult cont = solve(files, spec, o, nullptr, Shooting::kContinuity);
  if (!collapsed(cont)) {
    cont.termination += why + ", so multiple shooting with continuity)";
    return cont;
  }
  FitResult multi = solve(files, spec, o, nullptr, Shooting::kMultiple);
  multi.termination += why + ", so multiple shooting)";
  return multi;
}

FitResult evaluate_model(const std::vector<TimeSeries>& files, const std::string& spec,
                         const std::vector<double>& params, const FitOptions& o) {
  // (the criterion given; auto evaluates a whole run: single shooting)
  const Shooting how = o.shooting == Shooting::kAuto ? Shooting::kSingle : o.shooting;
  FitResult best = solve(files, spec, o, &params, how);
  if (o.per_file.empty()) return best;
  // A per-file parameter of a new file (a wave's phase) may have local
  // minima: start it also from its effect's further starts and the values
  // given in per_file_starts; keep the best.
  const Model model = Model::parse(spec);
  std::vector<std::vector<double>> alts;
  const DataSummary summary = summarise_data(files);
  for (const auto& b : model.blocks()) {
    if (!b.effect) continue;
    for (const auto& ms : b.effect->more_starts(summary))
      for (size_t j = 0; j < ms.size() && j < b.params.size(); ++j) {
        const std::string full = b.name + "." + b.params[j].name;
        if (std::find(o.per_file.begin(), o.per_file.end(), full) == o.per_file.end()) continue;
        std::vector<double> p = params;
        p[b.offset + j] = ms[j];
        alts.push_back(p);
      }
  }
  for (const auto& [name, v] : o.per_file_starts) {
    auto idx = model.find_param(name);
    if (!idx) continue;
    std::vector<double> p = params;
    p[*idx] = v;
    alts.push_back(p);
  }
  for (const auto& p : alts) {
    FitResult r = solve(files, spec, o, &p, how);
    if (std::isfinite(r.cost) && (!std::isfinite(best.cost) || r.cost < best.cost)) best = std::move(r);
  }
  return best;
}

}  // namespace nomoto
