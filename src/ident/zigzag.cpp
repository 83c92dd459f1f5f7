#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/zigzag.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "nomoto/ident/fit.hpp"
#include "zigzag_detail.hpp"

namespace nomoto {
namespace {

using zigzag_detail::Extracted;
using zigzag_detail::extract;
using zigzag_detail::heading_events;
using zigzag_detail::line_fit;

/// Slope changes of the zigzag helm per unit delta0: (time, change).
std::vector<std::pair<double, double>> helm_kinks(double t1, const std::vector<double>& reversals, double s0) {
  const double a = 1.0 / t1;
  std::vector<std::pair<double, double>> k = {{0.0, s0 * a}, {t1, -s0 * a}};
  double side = s0;
  for (double tr : reversals) {
    k.push_back({tr, -side * a});
    k.push_back({tr + 2 * t1, side * a});
    side = -side;
  }
  return k;
}

/// sum c_k R(t - tau_k) and sum c_k Theta(t - tau_k) for T (per unit K delta0).
void unit_response(double T, const std::vector<std::pair<double, double>>& kinks, double t, double* r, double* th) {
  double rr = 0, tt = 0;
  for (const auto& [tau, c] : kinks) {
    const double s = t - tau;
    if (s <= 0) continue;
    const double e = -std::expm1(-s / T);  // 1 - e^{-s/T}
    rr += c * (s - T * e);
    tt += c * (s * s / 2 - T * s + T * T * e);
  }
  *r = rr;
  *th = tt;
}

/// Root of f(T) on (0.3 s, 3000 s) nearest `guess` (NaN if none).
double root_near(const std::function<double(double)>& f, double guess) {
  std::vector<double> Ts;
  for (double T = 0.3; T < 3000; T *= 1.03) Ts.push_back(T);
  double best = NAN;
  double fa = f(Ts[0]);
  for (size_t i = 1; i < Ts.size(); ++i) {
    const double fb = f(Ts[i]);
    if (std::isfinite(fa) && std::isfinite(fb) && fa * fb <= 0) {
      double a = Ts[i - 1], b = Ts[i], ya = fa;
      for (int it = 0; it < 100; ++it) {
        const double m = 0.5 * (a + b), ym = f(m);
        if ((ya <= 0) == (ym <= 0)) a = m, ya = ym;
        else b = m;
      }
      const double root = 0.5 * (a + b);
      if (!std::isfinite(best) || std::abs(std::log(root / guess)) < std::abs(std::log(best / guess))) best = root;
    }
    fa = fb;
  }
  return best;
}

/// What drives the ship besides the zigzag's helm, for the lines: a residual
/// helm b [rad] (the ship responds to delta + b) and the yaw rate r0 [rad/s]
/// at the start of helm; for a first-order ship starting there,
///   r(s)     = K delta0 R_u(s) + K b (1 - e^{-s/T})       + r0 e^{-s/T}
///   theta(s) = K delta0 Th_u(s) + K b (s - T (1 - e^{-s/T})) + r0 T (1 - e^{-s/T}).
/// With b = r0 = 0 these are Nomoto's lines as printed (corrected for the OCR).
struct Drive {
  double b = 0.0, r0 = 0.0;
  double K = NAN;  ///< the current estimate, for the T lines where r0 is not 0
};

/// r(t) and theta(t) as a K-proportional part and a free part.
void drive_response(double T, const std::vector<std::pair<double, double>>& kinks, double delta0, const Drive& d,
                    double t, double* r_k, double* th_k, double* r_f, double* th_f) {
  double ru, thu;
  unit_response(T, kinks, t, &ru, &thu);
  const double e = t > 0 ? -std::expm1(-t / T) : 0.0;
  const double s = std::max(t, 0.0);
  *r_k = delta0 * ru + d.b * e;
  *th_k = delta0 * thu + d.b * (s - T * e);
  *r_f = d.r0 * (1.0 - e);
  *th_f = d.r0 * T * e;
}

/// The lines (10)-(15) for given events; fills K_te, T_te, means. Events that
/// are missing (NaN) give no line.
void solve_lines(const ZigzagTimes& z, double s0, double delta0, const Drive& drive, std::vector<ZigzagLine>* lines,
                 double* K_te, double* T_te, double* K_mean, double* T_mean) {
  lines->clear();
  const auto kinks = helm_kinks(z.t1, z.reversals, s0);
  const bool free_part = drive.r0 != 0.0 && std::isfinite(drive.K);
  auto r_at = [&](double T, double t) {
    double rk, thk, rf, thf;
    drive_response(T, kinks, delta0, drive, t, &rk, &thk, &rf, &thf);
    return free_part ? drive.K * rk + rf : rk;
  };
  auto th_at = [&](double T, double t) {
    double rk, thk, rf, thf;
    drive_response(T, kinks, delta0, drive, t, &rk, &thk, &rf, &thf);
    return free_part ? drive.K * thk + thf : thk;
  };
  auto K_from = [&](double T, double t, double theta) {
    double rk, thk, rf, thf;
    drive_response(T, kinks, delta0, drive, t, &rk, &thk, &rf, &thf);
    return (theta - thf) / thk;
  };
  std::vector<double> T_e, K_e, T_all, K_all;
  const size_t ne = std::min(z.extremes_t.size(), std::min<size_t>(3, z.reversals.size()));
  for (size_t j = 0; j < ne; ++j) {
    const double te = z.extremes_t[j], tr = z.reversals[j];
    const bool branch10 = te >= tr + 2 * z.t1;
    const double T = root_near([&](double T) { return r_at(T, te); }, std::max(te - tr, 1.0));
    lines->push_back({(branch10 ? "10." : "11.") + std::to_string(j + 1), T, NAN});
    if (std::isfinite(T)) {
      T_e.push_back(T);
      const double K = K_from(T, te, z.extremes_deg[j] * kRad);
      lines->push_back({(branch10 ? "12." : "13.") + std::to_string(j + 1), T, K});
      if (std::isfinite(K)) K_e.push_back(K);
    }
  }
  const size_t no = std::min(z.zeros_t.size(), std::min<size_t>(3, z.reversals.size()));
  std::vector<double> T14(no, NAN);
  for (size_t j = 0; j < no; ++j) {
    const double to = z.zeros_t[j];
    if (!std::isfinite(to)) continue;
    const double T = root_near([&](double T) { return th_at(T, to); },
                               std::max(z.extremes_t.size() > j ? z.extremes_t[j] - z.reversals[j] : 10.0, 1.0));
    lines->push_back({"14." + std::to_string(j + 1), T, NAN});
    T14[j] = T;
    if (std::isfinite(T)) T_all.push_back(T);
  }
  const double T_ref = !T_e.empty() ? T_e[0] : (!T_all.empty() ? T_all[0] : NAN);
  for (size_t j = 0; j < std::min<size_t>(3, z.reversals.size()); ++j) {
    const double T = j < T14.size() && std::isfinite(T14[j]) ? T14[j] : T_ref;
    if (!std::isfinite(T)) break;
    const double K = K_from(T, z.reversals[j], z.at_reversal_deg[j] * kRad);
    lines->push_back({"15." + std::to_string(j + 1), T, K});
    if (std::isfinite(K)) K_all.push_back(K);
  }
  auto mean = [](const std::vector<double>& v) -> double {
    if (v.empty()) return NAN;
    double s = 0;
    for (double x : v) s += x;
    return s / v.size();
  };
  *T_te = mean(T_e);
  *K_te = mean(K_e);
  std::vector<double> Ta = T_e, Ka = K_e;
  Ta.insert(Ta.end(), T_all.begin(), T_all.end());
  Ka.insert(Ka.end(), K_all.begin(), K_all.end());
  *T_mean = mean(Ta);
  *K_mean = mean(Ka);
}

/// Integral of x over [a, b] (trapezoids on the samples, interpolated ends).
double integral(const std::vector<double>& t, const std::vector<double>& x, double a, double b) {
  double s = 0.0, tp = a, xp = interp(t, x, a);
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] <= a || t[i] >= b) continue;
    s += 0.5 * (xp + x[i]) * (t[i] - tp);
    tp = t[i], xp = x[i];
  }
  return s + 0.5 * (xp + interp(t, x, b)) * (b - tp);
}

/// The yaw rate at t [rad/s]: the yaw-rate column where recorded, else the
/// slope of a line through the heading over +-2 s.
double rate_at(const std::vector<double>& t, const std::vector<double>& th, const std::vector<double>* r, double tq) {
  if (r) return interp(t, *r, tq);
  std::vector<double> lt, lx;
  for (size_t i = 0; i < t.size(); ++i)
    if (std::abs(t[i] - tq) <= 2.0) lt.push_back(t[i]), lx.push_back(th[i]);
  return lt.size() >= 3 ? line_fit(lt, lx).second : NAN;
}

/// The residual helm [rad] from every full cycle of the helm (reversal j to
/// reversal j + 2): the first-order equation T r' + r = K (delta + b)
/// integrated over the cycle,
///   T (r_end - r_start) + (theta_end - theta_start) = K (integral of delta + b dt),
/// solved for b. Exact for a first-order ship; the cycle being closed (the
/// same phase of the helm at both ends), nearly so for a second-order one. The
/// mean over the cycles; NaN with fewer than three reversals.
double cycle_bias(const std::vector<double>& t, const std::vector<double>& th, const std::vector<double>* r,
                  const std::vector<double>& delta, const std::vector<double>& reversals, double K, double T) {
  if (reversals.size() < 3 || !std::isfinite(K) || !std::isfinite(T) || K == 0.0) return NAN;
  double sum = 0.0;
  int n = 0;
  for (size_t j = 0; j + 2 < reversals.size(); ++j) {
    const double a = reversals[j], b = reversals[j + 2];
    if (!(b > a) || b > t.back()) break;
    const double dr = rate_at(t, th, r, b) - rate_at(t, th, r, a);
    const double dth = interp(t, th, b) - interp(t, th, a);
    const double v = (T * dr + dth) / (K * (b - a)) - integral(t, delta, a, b) / (b - a);
    if (std::isfinite(v)) sum += v, ++n;
  }
  return n > 0 ? sum / n : NAN;
}

}  // namespace

void zigzag_response(double K, double T, double delta0, double t1, const std::vector<double>& reversals, double t,
                     double* r, double* theta) {
  const auto kinks = helm_kinks(t1, reversals, 1.0);
  unit_response(T, kinks, t, r, theta);
  *r *= K * delta0;
  *theta *= K * delta0;
}

ZigzagResult analyse_zigzag(const TimeSeries& ts) {
  ZigzagResult R;
  double start, delta0, center, h0;
  std::vector<double> t, th, rate;
  Extracted ex = extract(ts, &start, &delta0, &center, &h0, &t, &th, &rate);
  R.rudder_center_deg = center;
  const std::vector<double>* rp = rate.empty() ? nullptr : &rate;
  R.start_s = start;
  R.heading0_deg = h0;
  R.delta0_deg = delta0 * kDeg;
  R.times = ex.times;
  R.psi_star_deg = std::abs(R.times.at_reversal_deg[0]);
  R.modified = R.psi_star_deg < 0.8 * R.delta0_deg;
  solve_lines(R.times, ex.s0, delta0, Drive{}, &R.lines, &R.K_te, &R.T_te, &R.K_mean, &R.T_mean);
  for (size_t j = 0; j < R.times.extremes_t.size(); ++j) {
    R.overshoots_deg.push_back(std::abs(R.times.extremes_deg[j]) - R.psi_star_deg);
    R.overshoot_times_s.push_back(R.times.extremes_t[j] - R.times.reversals[j]);
  }
  // residual helm (sec 2.4): Nomoto's hidden turning, a constant rate K b, taken
  // as what it is, a rudder offset b the ship answers like the helm. b comes
  // from each full cycle of the measured helm (cycle_bias), the lines are
  // solved again with b in the response (the events are the measured ones),
  // and the two are iterated from the uncorrected K, T.
  std::vector<double> delta(t.size());
  for (size_t i = 0; i < t.size(); ++i) delta[i] = ts.rudder_deg[i] * kRad;
  Drive drive;
  // the yaw rate at the start of helm: the recording's first seconds are its
  // approach, so where the helm starts within 2 s of the first sample the
  // ship is taken as on its straight approach course (r0 = 0)
  if (t.front() < -2.0) drive.r0 = rate_at(t, th, rp, 0.0);
  if (!std::isfinite(drive.r0)) drive.r0 = 0.0;
  double Kc = R.K_te, Tc = R.T_te, b = NAN;
  for (int it = 0; it < 8 && std::isfinite(Kc) && std::isfinite(Tc); ++it) {
    b = cycle_bias(t, th, rp, delta, R.times.reversals, Kc, Tc);
    if (!std::isfinite(b)) break;
    drive.b = b + center * kRad;  // the lines' helm is symmetric about the centre
    drive.K = Kc;
    double Km, Tm, Kn, Tn;
    solve_lines(R.times, ex.s0, delta0, drive, &R.corrected_lines, &Kn, &Tn, &Km, &Tm);
    if (!std::isfinite(Kn) || !std::isfinite(Tn)) break;
    const bool settled = std::abs(Kn - Kc) <= 1e-6 * std::abs(Kc) && std::abs(Tn - Tc) <= 1e-6 * std::abs(Tc);
    Kc = Kn, Tc = Tn;
    if (settled) break;
  }
  if (std::isfinite(b)) {
    R.residual_helm_deg = b * kDeg;
    R.K_corrected = Kc;
    R.T_corrected = Tc;
    const double hidden = Kc * b;  // rad/s, + to starboard
    R.residual_rate_degps = hidden * kDeg;
    R.residual_detected = std::isfinite(hidden) &&
                          std::abs(hidden) > std::max(0.002 * kRad, 0.01 * std::abs(Kc) * delta0);
    if (R.residual_detected && std::isfinite(R.K_te) && std::isfinite(R.T_te) &&
        (Kc * R.K_te <= 0 || std::abs(std::log(std::abs(Tc / R.T_te))) > std::log(2.0))) {
      char w[512];
      std::snprintf(w, sizeof w,
                    "the residual-helm correction changes %s (uncorrected K = %.5g 1/s, T = %.5g s; corrected K = "
                    "%.5g 1/s, T = %.5g s): the helm of %.3g deg dominates the uncorrected lines, and the corrected "
                    "values rest on its estimate; check them with nomoto fit",
                    Kc * R.K_te <= 0 ? "K's sign" : "T by more than 2x", R.K_te, R.T_te, Kc, Tc, b * kDeg);
      R.correction_warning = w;
    }
  }
  R.K = R.residual_detected && std::isfinite(R.K_corrected) ? R.K_corrected : R.K_te;
  R.T = R.residual_detected && std::isfinite(R.T_corrected) ? R.T_corrected : R.T_te;
  return R;
}

std::string ZigzagResult::report() const {
  std::ostringstream o;
  o.precision(5);
  o << (modified ? "modified zigzag" : "Kempf zigzag") << " (delta* = " << delta0_deg << " deg, psi* = " << psi_star_deg
    << " deg: the heading at the first reversal), t1 = " << times.t1 << " s, reversals at";
  for (double v : times.reversals) o << " " << v;
  o << " s (from the start of helm)\n";
  for (const auto& l : lines) {
    o << "  eq. (" << l.eq << "): ";
    if (std::isfinite(l.K)) o << "K = " << l.K << " 1/s (T = " << l.T << " s)\n";
    else o << "T = " << l.T << " s\n";
  }
  const char* k = modified ? "K*" : "K";
  const char* tt = modified ? "T*" : "T";
  o << "  from t_e: " << k << " = " << K_te << " 1/s, " << tt << " = " << T_te << " s; mean of every line: " << k
    << " = " << K_mean << ", " << tt << " = " << T_mean << "\n";
  o << "  overshoots:";
  for (size_t i = 0; i < overshoots_deg.size(); ++i)
    o << " " << overshoots_deg[i] << " deg (" << overshoot_times_s[i] << " s after reversal)";
  o << "\n  residual helm: hidden turning " << residual_rate_degps << " deg/s"
    << (residual_detected ? " (detected): corrected " : " (not significant); corrected ") << k << " = "
    << K_corrected << ", " << tt << " = " << T_corrected << "\n";
  if (!correction_warning.empty()) o << "  warning: " << correction_warning << "\n";
  o << "  recommended: " << k << " = " << K << " 1/s, " << tt << " = " << T << " s\n";
  return o.str();
}

RelayRunSummary summarize_relay_run(const TimeSeries& ts, const std::vector<double>& switches, double psi_star_deg,
                                    double heading0_deg) {
  RelayRunSummary s;
  for (size_t i = 0; i < switches.size(); ++i) {
    const double t0 = switches[i], t1 = i + 1 < switches.size() ? switches[i + 1] : ts.t_s.back();
    double best = 0.0, tbest = t0;
    for (size_t k = 0; k < ts.size(); ++k) {
      if (ts.t_s[k] < t0 || ts.t_s[k] > t1) continue;
      const double e = ts.heading_deg[k] - heading0_deg;
      if (std::abs(e) > std::abs(best)) best = e, tbest = ts.t_s[k];
    }
    s.extreme_t_s.push_back(tbest);
    s.extreme_deg.push_back(best);
    s.overshoot_deg.push_back(std::abs(best) - psi_star_deg);
  }
  if (switches.size() >= 3) s.period_s = switches[switches.size() - 1] - switches[switches.size() - 3];
  return s;
}

}  // namespace nomoto
