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

namespace nomoto {
namespace {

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

/// Line fit x = a + b t over samples; returns (a, b).
std::pair<double, double> line_fit(const std::vector<double>& t, const std::vector<double>& x) {
  const size_t n = t.size();
  double st = 0, sx = 0, stt = 0, stx = 0;
  for (size_t i = 0; i < n; ++i) st += t[i], sx += x[i], stt += t[i] * t[i], stx += t[i] * x[i];
  const double b = (n * stx - st * sx) / (n * stt - st * st);
  return {(sx - b * st) / n, b};
}

struct Extracted {
  ZigzagTimes times;
  double s0 = 1.0;  // side of the first helm
};

/// Extremes, zero crossings and headings at reversal from theta(t) [rad]; the
/// extreme time is the zero of the yaw rate `r` where recorded (a line fitted
/// over +-1.5 s), else of a local quadratic of theta.
void heading_events(const std::vector<double>& t, const std::vector<double>& th, ZigzagTimes* z, double s0,
                    const std::vector<double>* r = nullptr) {
  z->extremes_t.clear();
  z->extremes_deg.clear();
  z->zeros_t.clear();
  z->at_reversal_deg.clear();
  const auto& rev = z->reversals;
  double side = s0;  // the direction the ship swings in before reversal j
  for (size_t j = 0; j < rev.size(); ++j) {
    z->at_reversal_deg.push_back(interp(t, th, rev[j]) * kDeg);
    const double end = j + 1 < rev.size() ? rev[j + 1] : t.back();
    // extreme in the old direction between reversal j and the next
    size_t best = 0;
    double bv = -1e300;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] < rev[j] || t[i] > end) continue;
      if (side * th[i] > bv) bv = side * th[i], best = i;
    }
    if (bv == -1e300 || best == 0 || best + 1 >= t.size() || t[best] >= end - 1e-9) break;
    // refine with a local quadratic over +-1.5 s
    const double dt = t[1] - t[0];
    const int w = std::max(2, static_cast<int>(std::lround(1.5 / dt)));
    const size_t a = best > static_cast<size_t>(w) ? best - w : 0, b = std::min(t.size() - 1, best + w);
    Eigen::MatrixXd A(b - a + 1, 3);
    Eigen::VectorXd y(b - a + 1);
    for (size_t i = a; i <= b; ++i) {
      const double s = t[i] - t[best];
      A(i - a, 0) = 1;
      A(i - a, 1) = s;
      A(i - a, 2) = s * s;
      y(i - a) = th[i];
    }
    const Eigen::Vector3d c = A.colPivHouseholderQr().solve(y);
    double s_ext = c(2) != 0 ? -c(1) / (2 * c(2)) : 0.0;
    if (r) {  // the root of a local quadratic of the yaw rate nearest the heading's extreme
      Eigen::VectorXd yr(b - a + 1);
      for (size_t i = a; i <= b; ++i) yr(i - a) = (*r)[i];
      const Eigen::Vector3d q = A.colPivHouseholderQr().solve(yr);
      double s = s_ext;
      for (int it = 0; it < 20; ++it) {
        const double f = q(0) + q(1) * s + q(2) * s * s, df = q(1) + 2 * q(2) * s;
        if (df == 0) break;
        s -= f / df;
      }
      if (std::isfinite(s) && std::abs(s) < 1.5) s_ext = s;
    }
    if (std::abs(s_ext) > 1.5) s_ext = 0.0;
    z->extremes_t.push_back(t[best] + s_ext);
    z->extremes_deg.push_back((c(0) + c(1) * s_ext + c(2) * s_ext * s_ext) * kDeg);
    // zero crossing after the extreme, before the next reversal
    for (size_t i = best; i + 1 < t.size() && t[i + 1] <= end; ++i) {
      if ((th[i] > 0) != (th[i + 1] > 0)) {
        z->zeros_t.push_back(t[i] + (0 - th[i]) / (th[i + 1] - th[i]) * (t[i + 1] - t[i]));
        break;
      }
    }
    side = -side;
  }
}

Extracted extract(const TimeSeries& ts, double* start, double* delta0_rad, double* heading0_deg,
                  std::vector<double>* t_rel, std::vector<double>* theta, std::vector<double>* rate) {
  const std::string name = ts.source.empty() ? "series" : ts.source;
  if (!ts.has_rudder())
    throw std::invalid_argument(name + ": the zigzag analysis needs the measured rudder (rudder_deg) for t1");
  const auto& d = ts.rudder_deg;
  const auto& t = ts.t_s;
  double dmax = 0;
  for (double v : d) dmax = std::max(dmax, std::abs(v));
  std::vector<double> plateau;
  for (double v : d)
    if (std::abs(v) > 0.8 * dmax) plateau.push_back(std::abs(v));
  if (plateau.empty() || dmax < 0.5) throw std::invalid_argument(name + ": no helm in the rudder record");
  const double d0 = median(plateau);
  *delta0_rad = d0 * kRad;
  // A zigzag holds its rudder at +-delta0 between the reversal ramps. A sine
  // (or any smooth helm) only touches its peak: within 3 % of +-delta0 it
  // spends 2 acos(0.97)/pi = 16 % of the time, a zigzag well over a third
  // even with a slow gear (a 20/20 zigzag at 2.32 deg/s spends about 40 %).
  {
    size_t from = 0;
    while (from < d.size() && std::abs(d[from]) < 0.1 * d0) ++from;  // from the start of helm
    size_t held = 0, n = 0;
    for (size_t i = from; i < d.size(); ++i, ++n) held += std::abs(std::abs(d[i]) - d0) <= 0.03 * d0;
    if (n > 0 && held < 0.25 * n)
      throw std::invalid_argument(name + ": not a zigzag: the rudder is held at +-" + std::to_string(d0).substr(0, 6) +
                                  " deg for only " + std::to_string(100 * held / n) +
                                  " % of the time after the start of helm (a zigzag holds it between its "
                                  "reversals); for sinusoidal steering use nomoto freq");
  }
  // start of helm: the first rise (samples between 10 % and 80 % of delta0), extrapolated to 0
  size_t i0 = 0;
  while (i0 < d.size() && std::abs(d[i0]) < 0.1 * d0) ++i0;
  if (i0 >= d.size()) throw std::invalid_argument(name + ": no helm");
  Extracted ex;
  ex.s0 = d[i0] > 0 ? 1.0 : -1.0;
  std::vector<double> rt, rd;
  for (size_t i = i0; i < d.size() && std::abs(d[i]) < 0.8 * d0; ++i) rt.push_back(t[i]), rd.push_back(d[i]);
  double t_start = t[i0];
  if (rt.size() >= 2) {
    const auto [a, b] = line_fit(rt, rd);
    t_start = -a / b;
  }
  *start = t_start;
  // reversals: midships crossings after the first plateau, with the ramp line around each
  std::vector<double> t1s;
  for (size_t i = i0 + 1; i + 1 < d.size(); ++i) {
    if ((d[i] > 0) == (d[i + 1] > 0) || d[i + 1] == 0) continue;
    std::vector<double> lt, ld;
    size_t a = i, b = i + 1;
    while (a > 0 && std::abs(d[a - 1]) < 0.8 * d0 && (d[a - 1] > 0) == (d[i] > 0)) --a;
    while (b + 1 < d.size() && std::abs(d[b + 1]) < 0.8 * d0 && (d[b + 1] > 0) == (d[i + 1] > 0)) ++b;
    for (size_t k = a; k <= b; ++k) lt.push_back(t[k]), ld.push_back(d[k]);
    if (lt.size() < 2) continue;
    const auto [c0, c1] = line_fit(lt, ld);
    const double t_mid = -c0 / c1, t1 = d0 / std::abs(c1);
    ex.times.reversals.push_back(t_mid - t1 - t_start);
    t1s.push_back(t1);
    i = b;
  }
  if (ex.times.reversals.size() < 2)
    throw std::invalid_argument(name + ": fewer than two rudder reversals: not a zigzag");
  double t1 = 0;
  for (double v : t1s) t1 += v;
  ex.times.t1 = t1 / t1s.size();
  // heading deviation from the course at the start of helm
  const auto psi = unwrap_deg(ts.heading_deg);
  *heading0_deg = interp(t, psi, t_start);
  t_rel->clear();
  theta->clear();
  for (size_t i = 0; i < t.size(); ++i) {
    t_rel->push_back(t[i] - t_start);
    theta->push_back((psi[i] - *heading0_deg) * kRad);
  }
  rate->clear();
  for (double v : ts.yaw_rate_degps) rate->push_back(v * kRad);
  heading_events(*t_rel, *theta, &ex.times, ex.s0, rate->empty() ? nullptr : rate);
  return ex;
}

/// The lines (10)-(15) for given events; fills K_te, T_te, means.
void solve_lines(const ZigzagTimes& z, double s0, double delta0, std::vector<ZigzagLine>* lines, double* K_te,
                 double* T_te, double* K_mean, double* T_mean) {
  lines->clear();
  const auto kinks = helm_kinks(z.t1, z.reversals, s0);
  std::vector<double> T_e, K_e, T_all, K_all;
  const size_t ne = std::min(z.extremes_t.size(), std::min<size_t>(3, z.reversals.size()));
  for (size_t j = 0; j < ne; ++j) {
    const double te = z.extremes_t[j], tr = z.reversals[j];
    const bool branch10 = te >= tr + 2 * z.t1;
    const double T = root_near(
        [&](double T) {
          double r, th;
          unit_response(T, kinks, te, &r, &th);
          return r;
        },
        std::max(te - tr, 1.0));
    lines->push_back({(branch10 ? "10." : "11.") + std::to_string(j + 1), T, NAN});
    if (std::isfinite(T)) {
      T_e.push_back(T);
      double r, th;
      unit_response(T, kinks, te, &r, &th);
      const double K = z.extremes_deg[j] * kRad / (delta0 * th);
      lines->push_back({(branch10 ? "12." : "13.") + std::to_string(j + 1), T, K});
      if (std::isfinite(K)) K_e.push_back(K);
    }
  }
  const size_t no = std::min(z.zeros_t.size(), std::min<size_t>(3, z.reversals.size()));
  for (size_t j = 0; j < no; ++j) {
    const double to = z.zeros_t[j];
    const double T = root_near(
        [&](double T) {
          double r, th;
          unit_response(T, kinks, to, &r, &th);
          return th;
        },
        std::max(z.extremes_t.size() > j ? z.extremes_t[j] - z.reversals[j] : 10.0, 1.0));
    lines->push_back({"14." + std::to_string(j + 1), T, NAN});
    if (std::isfinite(T)) T_all.push_back(T);
  }
  const double T_ref = !T_e.empty() ? T_e[0] : (!T_all.empty() ? T_all[0] : NAN);
  for (size_t j = 0; j < std::min<size_t>(3, z.reversals.size()); ++j) {
    const double T = j < T_all.size() ? T_all[j] : T_ref;
    if (!std::isfinite(T)) break;
    double r, th;
    unit_response(T, kinks, z.reversals[j], &r, &th);
    const double K = z.at_reversal_deg[j] * kRad / (delta0 * th);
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

/// 0.5 (theta6/(t6 - t'o) + theta4/(t4 - to)) [rad/s], signed (+: the first helm's side).
double swing_rate(const ZigzagTimes& z) {
  if (z.reversals.size() < 3 || z.zeros_t.size() < 2) return NAN;
  const double a4 = z.at_reversal_deg[1] * kRad / (z.reversals[1] - z.zeros_t[0]);
  const double a6 = z.at_reversal_deg[2] * kRad / (z.reversals[2] - z.zeros_t[1]);
  return 0.5 * (a6 + a4);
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
  double start, delta0, h0;
  std::vector<double> t, th, rate;
  Extracted ex = extract(ts, &start, &delta0, &h0, &t, &th, &rate);
  const std::vector<double>* rp = rate.empty() ? nullptr : &rate;
  R.start_s = start;
  R.heading0_deg = h0;
  R.delta0_deg = delta0 * kDeg;
  R.times = ex.times;
  R.psi_star_deg = std::abs(R.times.at_reversal_deg[0]);
  R.modified = R.psi_star_deg < 0.8 * R.delta0_deg;
  solve_lines(R.times, ex.s0, delta0, &R.lines, &R.K_te, &R.T_te, &R.K_mean, &R.T_mean);
  for (size_t j = 0; j < R.times.extremes_t.size(); ++j) {
    R.overshoots_deg.push_back(std::abs(R.times.extremes_deg[j]) - R.psi_star_deg);
    R.overshoot_times_s.push_back(R.times.extremes_t[j] - R.times.reversals[j]);
  }
  // residual helm: the measured swing asymmetry beyond what the unbiased model itself shows
  const double measured = swing_rate(R.times);
  if (std::isfinite(measured) && std::isfinite(R.K_te) && std::isfinite(R.T_te)) {
    std::vector<double> th_model(t.size());
    for (size_t i = 0; i < t.size(); ++i) {
      double r;
      zigzag_response(R.K_te, R.T_te, ex.s0 * delta0, R.times.t1, R.times.reversals, t[i], &r, &th_model[i]);
    }
    ZigzagTimes zm = R.times;
    heading_events(t, th_model, &zm, ex.s0);
    const double model_rate = swing_rate(zm);
    const double hidden = measured - (std::isfinite(model_rate) ? model_rate : 0.0);
    R.residual_rate_degps = ex.s0 * hidden * kDeg;
    R.residual_detected = std::abs(hidden) > std::max(0.002 * kRad, 0.01 * std::abs(R.K_te) * delta0);
    // remove the hidden turning and analyse again
    std::vector<double> th_c(t.size());
    std::vector<double> r_c = rate;
    for (size_t i = 0; i < t.size(); ++i) {
      th_c[i] = th[i] - hidden * std::max(t[i], 0.0);
      if (rp && t[i] > 0) r_c[i] -= hidden;
    }
    ZigzagTimes zc = R.times;
    heading_events(t, th_c, &zc, ex.s0, rp ? &r_c : nullptr);
    double Km, Tm;
    solve_lines(zc, ex.s0, delta0, &R.corrected_lines, &R.K_corrected, &R.T_corrected, &Km, &Tm);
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
