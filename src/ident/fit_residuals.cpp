// The fit's residuals and Jacobian over all files (fit_residuals.hpp): each
// file by the exact discretisation where the model is linear in its state
// (linear_fit.hpp), else simulated by CVODES with its sensitivities.
#include "fit_residuals.hpp"

#include <algorithm>
#include <cmath>

#include "fit_ode.hpp"
#include "linear_fit.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/sim/integrator.hpp"

namespace nomoto::ident_detail {
namespace {

/// A sensor delay tau: the measurement at t is the state at t - tau, which
/// for a linear ship is the response to the rudder delayed by tau (the
/// initial state is the one at t0 - tau, estimated like any other). The
/// delayed rudder is the recorded one interpolated at t - tau, so d/dtau is
/// minus its slope there (the CVODES path does the same in shifted time).
template <int N>
std::vector<linear_fit::Dual<N>> delayed_input(const Prepared& d, const linear_fit::Dual<N>& tau) {
  using D = linear_fit::Dual<N>;
  const size_t n = d.t.size();
  std::vector<D> udel(n);
  for (size_t i = 0; i < n; ++i) {
    const double s = (d.t[i] - d.t[0] - tau.v) / d.h;
    if (s <= 0.0) {
      udel[i] = D(d.delta[0]);
      continue;
    }
    size_t k = static_cast<size_t>(s);
    if (k + 1 >= n) {
      udel[i] = D(d.delta[n - 1]);
      continue;
    }
    const double slope = (d.delta[k + 1] - d.delta[k]) / d.h;
    D u(d.delta[k] + (s - static_cast<double>(k)) * (d.delta[k + 1] - d.delta[k]));
    for (int j = 0; j < N; ++j) u.d[j] = -slope * tau.d[j];
    udel[i] = u;
  }
  return udel;
}

/// One file by the exact discretisation (linear_fit.hpp): residuals, and with
/// `jac` their derivatives by dual numbers. Same layout as the CVODES path.
template <int N>
bool one_linear(const Problem& P, size_t f, const std::vector<double>& mp_shared, const std::vector<double>& ics,
                const std::vector<double>& pfv, bool multiple, bool jac, std::vector<double>* rv,
                SparseRows* jrows, FileFit* ff) {
  using D = linear_fit::Dual<N>;
  const Prepared& d = P.files[f];
  const size_t nfree = P.nfree_model();
  const bool ic_free = !multiple && P.ic;
  const std::vector<double> mp = P.file_params(mp_shared, pfv, f);
  // each model parameter and each initial-state value as a dual number seeded
  // with its component s (theta index theta_of[s]): shared, initial state, per file
  std::vector<size_t> theta_of;
  const size_t pf0 = nfree + (ic_free ? P.n_ic : 0);  // component of the first per-file parameter
  auto param = [&](int idx) -> D {
    if (idx < 0) return D(0.0);
    if (jac) {
      for (size_t j = 0; j < nfree; ++j)
        if (static_cast<int>(P.free[j]) == idx) return D::var(mp[idx], static_cast<int>(j));
      for (size_t k = 0; k < P.pf.size(); ++k)
        if (static_cast<int>(P.pf[k]) == idx) return D::var(mp[idx], static_cast<int>(pf0 + k));
    }
    return D(mp[idx]);
  };
  if (jac) {
    for (size_t j = 0; j < nfree; ++j) theta_of.push_back(j);
    if (ic_free)
      for (size_t j = 0; j < P.n_ic; ++j) theta_of.push_back(P.th_ic(f, j));
    for (size_t k = 0; k < P.pf.size(); ++k) theta_of.push_back(P.th_pf(f, k));
  }
  auto ic = [&](size_t j) -> D {
    const double v = ics[P.ic_at(f, j)];
    return jac && ic_free ? D::var(v, static_cast<int>(nfree + j)) : D(v);
  };
  linear_fit::Coefficients<D> c;
  c.second = P.iT2 >= 0;
  c.K = param(P.iK);
  c.T1 = param(P.iT1);
  c.T2 = param(P.iT2);
  c.T3 = param(P.iT3);
  c.bias = param(P.ibias) * D(kRad);
  const auto st = linear_fit::discretise(c, d.h);
  const std::vector<D> udel = P.idelay >= 0 ? delayed_input(d, param(P.idelay)) : std::vector<D>{};
  const auto segs = shooting_segments(d, multiple, P.opt.segment_s);
  rv->reserve(d.t.size() * (d.has_r ? 2 : 1));
  if (jac) jrows->reserve(d.t.size() * (d.has_r ? 2 : 1), theta_of.size());
  double ss_psi = 0, ss_r = 0;
  size_t count = 0;
  bool ok = true;
  for (const auto& [a, b] : segs) {
    D x[3];
    D rdot0;
    if (!multiple) {
      x[0] = D(d.psi[0]) + ic(0);
      x[1] = ic(1);
      rdot0 = P.n_ic > 2 ? ic(2) : D(0.0);
    } else {
      x[0] = D(d.psi_s[a]);
      x[1] = D(d.r_s[a]);
      rdot0 = D(d.rdot_s[a]);
    }
    const D u_a = udel.empty() ? D(d.delta[a]) : udel[a];
    if (c.second) x[2] = rdot0 - c.K * c.T3 * (u_a + c.bias) / (c.T1 * c.T2);
    if (a == 0 && !multiple) {
      ff->psi0_deg = x[0].v * kDeg;
      ff->r0_degps = x[1].v * kDeg;
      ff->rdot0_degps2 = rdot0.v * kDeg;
    }
    auto out = [&](size_t i, const D* y) {
      if (!std::isfinite(y[0].v) || std::abs(y[1].v) > kImplausibleYawRateRadps) ok = false;
      const double e_psi = y[0].v - d.psi[i];
      ff->model_heading_deg.push_back(y[0].v * kDeg);
      rv->push_back(e_psi / d.sig_psi);
      ss_psi += e_psi * e_psi;
      if (d.has_r) {
        const double e_r = y[1].v - d.r[i];
        rv->push_back(e_r / d.sig_r);
        ss_r += e_r * e_r;
      }
      ++count;
      if (jac) {  // the heading's row, then the yaw rate's
        for (size_t s = 0; s < theta_of.size(); ++s) jrows->add(theta_of[s], y[0].d[s] / d.sig_psi);
        jrows->end_row();
        if (d.has_r) {
          for (size_t s = 0; s < theta_of.size(); ++s) jrows->add(theta_of[s], y[1].d[s] / d.sig_r);
          jrows->end_row();
        }
      }
    };
    if (udel.empty()) linear_fit::run(st, c.bias, d.delta, a, b, x, out);
    else linear_fit::run(st, c.bias, udel, a, b, x, out);
    if (!ok) return false;
  }
  ff->samples = count;
  ff->rms_heading_deg = std::sqrt(ss_psi / count) * kDeg;
  if (d.has_r) ff->rms_yaw_rate_degps = std::sqrt(ss_r / count) * kDeg;
  return true;
}

/// What one file gives the evaluation: its residuals, its Jacobian's rows,
/// its fit summary.
struct FileOut {
  std::vector<double> rv;
  SparseRows jrows;  // the Jacobian's rows of this file
  FileFit ff;
  bool ok = false;
};

/// Where the delay of the measurements sits: its model index (-1: none), its
/// value, and its theta column (-1: none or held; it only shifts time: its
/// derivative is -y' there).
struct DelayAt {
  int index = -1;
  double tau = 0.0;
  int column = -1;
};

/// One file simulated by CVODES with its sensitivities where `jac`
/// (segments re-initialised from the measured state where `multiple`;
/// joined by continuity penalties where P.cont), or by the exact
/// discretisation where the model is linear. False: the simulation failed.
/// (long: the CVODES path of one file is one sequence of states shared by
/// its segments, its sensitivities and its continuity rows; cut into pieces,
/// each would take and return most of them.)
bool simulate_file(Problem& P, size_t f, const std::vector<double>& mp, const std::vector<double>& ics,
                   const std::vector<double>& pfv, bool jac, bool multiple, const DelayAt& delay, FileOut* file_out) {
  const int delay_i = delay.index;
  const double tau = delay.tau;
  const int jdelay = delay.column;
  FileOut& out = *file_out;
  auto& rv = out.rv;
  auto& jrows = out.jrows;
  const Prepared& d = P.files[f];
  if (P.linear && std::isfinite(d.h)) {
    out.ff.file = d.name;
    const size_t ns = P.nfree_model() + (!multiple && P.ic ? P.n_ic : 0) + P.pf.size();
    if (!jac) return one_linear<1>(P, f, mp, ics, pfv, multiple, false, &rv, &jrows, &out.ff);
    if (ns <= 4) return one_linear<4>(P, f, mp, ics, pfv, multiple, true, &rv, &jrows, &out.ff);
    if (ns <= 8) return one_linear<8>(P, f, mp, ics, pfv, multiple, true, &rv, &jrows, &out.ff);
    if (ns <= 12) return one_linear<12>(P, f, mp, ics, pfv, multiple, true, &rv, &jrows, &out.ff);
  }
  ModelContext ctx{d.u0};
  FitOde ode(P.model, d, ctx, mp.size() + P.n_ic);
  ode.set_norrbin(P.norrbin);
  ode.set_analytic(P.opt.analytic_sensitivities);
  const std::vector<double> mpf = P.file_params(mp, pfv, f);
  std::copy(mpf.begin(), mpf.end(), ode.p().begin());
  const size_t ic0 = mp.size();
  if (!multiple)
    for (size_t j = 0; j < P.n_ic; ++j) ode.p()[ic0 + j] = ics[P.ic_at(f, j)];
  const int n = ode.n();
  const bool cont = P.cont && !multiple;  // segments with estimated states, joined by penalties
  // sensitivities: free model params (excluding the delay, which only shifts time), then ICs
  std::vector<int> plist;
  std::vector<size_t> theta_of;  // theta index of each sensitivity
  std::vector<double> pbar;
  for (size_t j = 0; j < P.free.size(); ++j) {
    if (static_cast<int>(P.free[j]) == delay_i) continue;
    plist.push_back(static_cast<int>(P.free[j]));
    theta_of.push_back(j);
    pbar.push_back(std::max(std::abs(mp[P.free[j]]), P.scale[P.free[j]]));
  }
  const size_t ic_pos = theta_of.size();  // (the segment's states in continuity mode)
  if (!multiple && P.nseg[f] > 0)
    for (size_t j = 0; j < P.n_ic; ++j) {
      plist.push_back(static_cast<int>(ic0 + j));
      theta_of.push_back(P.th_ic(f, j));
      pbar.push_back(1.0);
    }
  for (size_t k = 0; k < P.pf.size(); ++k) {
    plist.push_back(static_cast<int>(P.pf[k]));
    theta_of.push_back(P.th_pf(f, k));
    pbar.push_back(std::max(std::abs(mpf[P.pf[k]]), P.scale[P.pf[k]]));
  }
  const int ns = static_cast<int>(plist.size());
  rv.reserve(d.t.size() * (d.has_r ? 2 : 1));
  if (jac) jrows.reserve(d.t.size() * (d.has_r ? 2 : 1), plist.size() + 1);
  IntegratorOptions io;
  io.method = IntegratorOptions::Method::kBdf;
  // tolerances from the noise: the simulation need not be more exact than 1e-4 of it
  io.rtol = P.opt.solver_rtol;
  io.atol = std::min(1e-4, P.opt.solver_rtol * 10.0) * std::min(d.sig_psi, d.has_r ? d.sig_r * 10.0 : d.sig_psi);
  io.max_steps = 50000;
  // the steps the state needs (the residuals are the state's; the
  // sensitivities only steer the fit's steps)
  io.sensitivity_error_control = P.opt.sensitivity_error_control;
  Integrator integ(ode, n, io);
  if (jac && ns > 0) integ.enable_sensitivities(ns, ode.p().data(), pbar, plist);

  const auto segs = shooting_segments(d, multiple || cont, P.opt.segment_s);
  FileFit ff;
  ff.file = d.name;
  double ss_psi = 0, ss_r = 0;
  size_t count = 0;
  std::vector<double> y(n), ydot(n), sens, yS0;
  // continuity: the previous segment's state at this segment's start, its
  // sensitivities and their theta columns; the penalty rows, appended last
  std::vector<double> y_end, S_end, crv, ydot_end(n);
  SparseRows cjrows;
  std::vector<size_t> theta_prev;
  const bool gear = P.model.find_role(ParamRole::kRudderRate).has_value();
  auto sigma_c = [&](int i) {  // 1/10 of a sample's noise: continuity weighs ten samples
    const double sr = d.has_r ? d.sig_r : d.sig_psi;
    if (i == 0 || (gear && i == n - 1)) return 0.1 * d.sig_psi;
    return 0.1 * sr;  // r [rad/s], z [rad/s^2] per second
  };
  for (size_t si = 0; si < segs.size(); ++si) {
    const auto [a, b] = segs[si];
    const double s0 = d.t[a] - tau;
    if (cont) {
      for (size_t j = 0; j < P.n_ic; ++j) {
        ode.p()[ic0 + j] = ics[P.ic_at(f, j, si)];
        if (P.nseg[f] > 0) theta_of[ic_pos + j] = P.th_ic(f, j, si);
      }
    }
    auto y0_of = [&](const double* params) {
      std::vector<double> y0(n);
      if (!multiple) {
        const double* icp = params + ic0;
        ode.initial_state(s0, (cont ? d.psi[a] : d.psi[0]) + icp[0], icp[1], P.n_ic > 2 ? icp[2] : 0.0, params,
                          y0.data());
      } else {
        ode.initial_state(s0, d.psi_s[a], d.r_s[a], d.rdot_s[a], params, y0.data());
      }
      return y0;
    };
    std::vector<double> y0 = y0_of(ode.p().data());
    if (a == 0 && !multiple) {
      ff.psi0_deg = y0[0] * kDeg;
      ff.r0_degps = y0[1] * kDeg;
      ff.rdot0_degps2 = (P.n_ic > 2 ? ode.p()[ic0 + 2] : 0.0) * kDeg;
    }
    try {
      integ.reinit(s0, y0.data());
      integ.set_stop_time(d.t.back() + 1e6);
      if (jac && ns > 0) {
        // initial sensitivities: the algebraic initial-state map, by central differences
        yS0.assign(static_cast<size_t>(ns) * n, 0.0);
        std::vector<double> pp = ode.p();
        for (int s = 0; s < ns; ++s) {
          const size_t k = plist[s];
          const double h = 1e-6 * pbar[s];
          pp[k] += h;
          const auto yp = y0_of(pp.data());
          pp[k] -= 2 * h;
          const auto ym = y0_of(pp.data());
          pp[k] += h;
          for (int i = 0; i < n; ++i) yS0[s * n + i] = (yp[i] - ym[i]) / (2 * h);
        }
        integ.set_initial_sensitivities(yS0);
      }
      if (cont && si > 0) {
        // continuity: the previous segment's end against this start
        for (int i = 0; i < n; ++i) {
          const double sc = sigma_c(i);
          crv.push_back((y_end[i] - y0[i]) / sc);
          if (!jac) continue;
          for (int s = 0; s < ns; ++s) {
            cjrows.add(theta_prev[s], S_end[s * n + i] / sc);
            cjrows.add(theta_of[s], -yS0[s * n + i] / sc);
          }
          if (jdelay >= 0) cjrows.add(jdelay, -ydot_end[i] / sc);
          cjrows.end_row();
        }
      }
      for (size_t i = a; i < b; ++i) {
        const double tout = d.t[i] - tau;
        double tret = s0;
        if (tout > s0) {
          integ.advance_on_step(tout, y.data(), &tret);
        } else {
          y = y0;
        }
        if (!std::isfinite(y[0]) || std::abs(y[1]) > kImplausibleYawRateRadps) return false;
        if (jac && jdelay >= 0) ode.rhs(tout, y.data(), ydot.data());  // (the delay's column only)
        const double e_psi = (y[0] - d.psi[i]) / d.sig_psi;
        ff.model_heading_deg.push_back(y[0] * kDeg);
        rv.push_back(e_psi);
        ss_psi += (y[0] - d.psi[i]) * (y[0] - d.psi[i]);
        const bool use_r = d.has_r;
        if (use_r) {
          rv.push_back((y[1] - d.r[i]) / d.sig_r);
          ss_r += (y[1] - d.r[i]) * (y[1] - d.r[i]);
        }
        ++count;
        if (jac) {
          if (ns > 0) {
            if (tout > s0) integ.sensitivities_on_step(&sens);
            else sens = yS0;
          }
          // the heading's row, then (with use_r) the yaw rate's
          for (int s = 0; s < ns; ++s) jrows.add(theta_of[s], sens[s * n + 0] / d.sig_psi);
          if (jdelay >= 0) jrows.add(jdelay, -ydot[0] / d.sig_psi);  // psi_meas(t) = psi(t - tau)
          jrows.end_row();
          if (use_r) {
            for (int s = 0; s < ns; ++s) jrows.add(theta_of[s], sens[s * n + 1] / d.sig_r);
            if (jdelay >= 0) jrows.add(jdelay, -ydot[1] / d.sig_r);
            jrows.end_row();
          }
        }
      }
      if (cont && si + 1 < segs.size()) {
        // on to the next segment's first sample: the state it must continue
        const double tb = d.t[b] - tau;
        double tret = tb;
        y_end.assign(n, 0.0);
        integ.advance(tb, y_end.data(), &tret);
        ode.rhs(tb, y_end.data(), ydot_end.data());
        if (jac && ns > 0) integ.sensitivities(&S_end);
        theta_prev = theta_of;
      }
    } catch (const SolverError&) {
      return false;
    }
  }
  P.extra[f] = crv.size();
  rv.insert(rv.end(), crv.begin(), crv.end());
  jrows.append(cjrows);
  ff.samples = count;
  ff.rms_heading_deg = std::sqrt(ss_psi / count) * kDeg;
  if (d.has_r) ff.rms_yaw_rate_degps = std::sqrt(ss_r / count) * kDeg;
  out.ff = ff;
    return true;
}

}  // namespace

/// Residuals (and Jacobian) of all files for model params `mp` (all) and
/// initial states `ics` (n_ic per file). Returns false if a simulation failed.
bool evaluate(Problem& P, const std::vector<double>& mp, const std::vector<double>& ics,
              const std::vector<double>& pfv, Eigen::VectorXd* res, Eigen::MatrixXd* jac,
              std::vector<FileFit>* per_file, bool multiple) {
  const size_t nth = P.ntheta();
  std::vector<double> rv;
  DelayAt delay;
  if (const auto at = P.model.find_role(ParamRole::kDelay)) {
    delay.index = static_cast<int>(*at);
    delay.tau = mp[*at];
    if (!P.is_fixed[*at])
      delay.column = static_cast<int>(std::find(P.free.begin(), P.free.end(), *at) - P.free.begin());
  }
  if (per_file) per_file->clear();
  std::vector<FileOut> outs(P.files.size());  // files are independent: simulate them on the machine's cores
  parallel_for(P.files.size(), [&](size_t f) {
    outs[f].ok = simulate_file(P, f, mp, ics, pfv, jac != nullptr, multiple, delay, &outs[f]);
  });
  P.simulations += static_cast<long>(P.files.size());
  for (const auto& o : outs)
    if (!o.ok) return false;
  std::vector<Eigen::Index> row0(outs.size() + 1, 0);  // each file's first row
  for (size_t f = 0; f < outs.size(); ++f) {
    rv.insert(rv.end(), outs[f].rv.begin(), outs[f].rv.end());
    row0[f + 1] = row0[f] + static_cast<Eigen::Index>(outs[f].rv.size());
    if (per_file) per_file->push_back(outs[f].ff);
  }
  *res = Eigen::Map<Eigen::VectorXd>(rv.data(), rv.size());
  if (jac) {
    // each file's entries straight into its rows (the storage is kept from
    // the last evaluation of the same size)
    jac->resize(nth ? row0.back() : 0, static_cast<Eigen::Index>(nth));
    if (nth) parallel_for(outs.size(), [&](size_t f) { outs[f].jrows.scatter(*jac, row0[f]); });
  }
  return true;
}

}  // namespace nomoto::ident_detail
