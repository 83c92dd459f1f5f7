#include "nomoto/core/units.hpp"
#include "nomoto/ident/frequency.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/least_squares.hpp"

namespace nomoto {
namespace {
using cd = std::complex<double>;

const std::vector<double>& rudder_of(const TimeSeries& ts, const std::string& name) {
  if (ts.has_rudder()) return ts.rudder_deg;
  if (ts.has_rudder_cmd()) return ts.rudder_cmd_deg;
  throw std::invalid_argument(name + ": no rudder_deg or rudder_cmd_deg column");
}

/// The fundamental X of x ~ c0 [+ c1 t] + Re(X e^{jwt}) over [a, b], by least
/// squares fitted jointly with the offset (and trend: a slow drift of the
/// heading from residual helm must not leak into the harmonic).
cd fundamental(const std::vector<double>& t, const std::vector<double>& x, double a, double b, double w,
               bool trend) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] >= a - 1e-9 && t[i] <= b + 1e-9) idx.push_back(i);
  const int nc = trend ? 4 : 3;
  Eigen::MatrixXd A(idx.size(), nc);
  Eigen::VectorXd y(idx.size());
  const double tm = 0.5 * (a + b);
  for (size_t k = 0; k < idx.size(); ++k) {
    const double tt = t[idx[k]];
    A(k, 0) = std::cos(w * tt);
    A(k, 1) = std::sin(w * tt);
    A(k, 2) = 1.0;
    if (trend) A(k, 3) = tt - tm;
    y(k) = x[idx[k]];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(y);
  return cd(c(0), -c(1));  // a cos + b sin = Re((a - jb) e^{jwt})
}

}  // namespace

FrequencyPoint harmonic_response(const TimeSeries& ts, int periods) {
  const std::string name = ts.source.empty() ? "series" : ts.source;
  const auto& d = rudder_of(ts, name);
  const auto& t = ts.t_s;
  double dmax = 0, mean = 0;
  for (double v : d) dmax = std::max(dmax, std::abs(v)), mean += v;
  mean /= d.size();
  // upward crossings of the rudder through its mean
  std::vector<double> up;
  for (size_t i = 0; i + 1 < d.size(); ++i)
    if (d[i] - mean < 0 && d[i + 1] - mean >= 0)
      up.push_back(t[i] + (mean - d[i]) / (d[i + 1] - d[i]) * (t[i + 1] - t[i]));
  if (up.size() < 3) throw std::invalid_argument(name + ": fewer than two periods of periodic rudder");
  const int avail = static_cast<int>(up.size()) - 1;
  // the last whole periods, at most half the record (the first half holds the transient)
  int m = periods > 0 ? std::min(periods, avail) : std::max(1, std::min(avail / 2, 6));
  const double a = up[up.size() - 1 - m], b = up.back();
  const double w = 2 * M_PI * m / (b - a);
  std::vector<double> psi = unwrap_deg(ts.heading_deg), dd(d.begin(), d.end());
  for (auto& v : psi) v *= kRad;
  for (auto& v : dd) v *= kRad;
  const cd D = fundamental(t, dd, a, b, w, false);
  const cd P = fundamental(t, psi, a, b, w, true);
  FrequencyPoint pt;
  pt.omega = w;
  pt.H = cd(0, w) * P / D;  // Fujino eq. (8): H = jw G
  size_t at_max = 0;
  for (double v : d)
    if (std::abs(v) > 0.9 * dmax) ++at_max;
  pt.source = at_max > d.size() / 2 ? "limit_cycle" : "sine";
  pt.file = name;
  return pt;
}

std::vector<FrequencyPoint> impulse_response(const TimeSeries& ts, std::vector<double> omegas) {
  const std::string name = ts.source.empty() ? "series" : ts.source;
  const auto& d = rudder_of(ts, name);
  const auto& t = ts.t_s;
  double dmax = 0;
  for (double v : d) dmax = std::max(dmax, std::abs(v));
  size_t ia = 0, ib = d.size() - 1;
  while (ia < d.size() && std::abs(d[ia]) < 0.01 * dmax) ++ia;
  while (ib > ia && std::abs(d[ib]) < 0.01 * dmax) --ib;
  if (ia == 0) ia = 1;
  const double a = t[ia - 1], width = t[std::min(ib + 1, d.size() - 1)] - a;
  if (!(width > 0) || ib + 10 >= d.size()) throw std::invalid_argument(name + ": no rudder impulse followed by a decay");
  // yaw rate: measured or from the heading
  std::vector<double> r;
  if (ts.has_yaw_rate()) {
    for (double v : ts.yaw_rate_degps) r.push_back(v * kRad);
  } else {
    const auto psi = unwrap_deg(ts.heading_deg);
    r.resize(t.size());
    for (size_t i = 0; i < t.size(); ++i) {
      const size_t i0 = i > 0 ? i - 1 : i, i1 = i + 1 < t.size() ? i + 1 : i;
      r[i] = (psi[i1] - psi[i0]) * kRad / (t[i1] - t[i0]);
    }
  }
  // the exponential tail: log-linear fit of |r| after the peak, where it is still well above the noise
  size_t ip = ib;
  for (size_t i = ib; i < r.size(); ++i)
    if (std::abs(r[i]) > std::abs(r[ip])) ip = i;
  const double rp = std::abs(r[ip]);
  size_t ie = ip;
  while (ie + 1 < r.size() && std::abs(r[ie + 1]) > 0.05 * rp && (r[ie + 1] > 0) == (r[ip] > 0)) ++ie;
  const size_t is = ip + (ie - ip) / 3;  // t_b: the asymptote starts here
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double n = static_cast<double>(ie - is + 1);
  for (size_t i = is; i <= ie; ++i) {
    const double y = std::log(std::abs(r[i]));
    st += t[i], sy += y, stt += t[i] * t[i], sty += t[i] * y;
  }
  const double slope = (n * sty - st * sy) / (n * stt - st * st);
  const double icpt = (sy - slope * st) / n;
  if (!(slope < 0) || ie <= is + 5) throw std::invalid_argument(name + ": the yaw rate does not decay exponentially after the impulse");
  const double tb = t[is], T1 = -1.0 / slope, C = std::copysign(std::exp(icpt + slope * tb), r[ip]);
  if (omegas.empty())
    for (int k = 0; k < 8; ++k) omegas.push_back(0.2 / T1 * std::pow(10.0 * T1 / width, k / 7.0));
  std::vector<FrequencyPoint> out;
  for (double w : omegas) {
    cd D = 0, R = 0;
    for (size_t i = ia - 1; i + 1 < t.size() && t[i] < t[ib + 1] + 1e-9; ++i) {
      const double h = t[i + 1] - t[i];
      D += 0.5 * h * (d[i] * kRad * std::exp(cd(0, -w * (t[i] - a))) + d[i + 1] * kRad * std::exp(cd(0, -w * (t[i + 1] - a))));
    }
    for (size_t i = ia - 1; i < is; ++i) {
      const double h = t[i + 1] - t[i];
      R += 0.5 * h * (r[i] * std::exp(cd(0, -w * (t[i] - a))) + r[i + 1] * std::exp(cd(0, -w * (t[i + 1] - a))));
    }
    R += C * std::exp(cd(0, -w * (tb - a))) / cd(1.0 / T1, w);  // Nomoto eq. (9): the tail in closed form
    FrequencyPoint p;
    p.omega = w;
    p.H = R / D;
    p.source = "impulse";
    p.file = name;
    out.push_back(p);
  }
  return out;
}

Indices fit_transfer_function(const std::vector<FrequencyPoint>& pts) {
  if (pts.size() < 3) throw std::invalid_argument("fit of K, T1, T2, T3 needs at least 3 frequency points (4 spread from 1/T1 to 1/T2 recommended)");
  // Levy: H (1 + jw a1 - w^2 a2) = K + jw b  ->  linear in [a1, a2, K, b]
  Eigen::MatrixXd A(2 * pts.size(), 4);
  Eigen::VectorXd y(2 * pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const double w = pts[i].omega, wt = 1.0 / std::abs(pts[i].H);
    const cd H = pts[i].H;
    const cd c_a1 = cd(0, w) * H, c_a2 = -w * w * H, c_K = -1.0, c_b = cd(0, -w);
    const cd rhs = -H;
    A.row(2 * i) << wt * c_a1.real(), wt * c_a2.real(), wt * c_K.real(), wt * c_b.real();
    A.row(2 * i + 1) << wt * c_a1.imag(), wt * c_a2.imag(), wt * c_K.imag(), wt * c_b.imag();
    y(2 * i) = wt * rhs.real();
    y(2 * i + 1) = wt * rhs.imag();
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(y);
  Indices s;
  s.K = x(2);
  const double a1 = x(0), a2 = x(1);
  const double disc = a1 * a1 - 4 * a2;
  if (disc >= 0) {
    s.T1 = 0.5 * (a1 + std::copysign(std::sqrt(disc), a1));
    s.T2 = a2 / s.T1;
  } else {
    s.T1 = a1;
    s.T2 = 0.01 * std::abs(a1);
  }
  if (std::abs(s.T2) > std::abs(s.T1)) std::swap(s.T1, s.T2);
  s.T3 = s.K != 0 ? x(3) / s.K : 0.0;
  // Gauss-Newton on the relative complex error
  auto residual = [&](const Eigen::Vector4d& q) {
    Eigen::VectorXd r(2 * pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      const cd e = (yaw_rate_response({q(0), q(1), q(2), q(3)}, pts[i].omega) - pts[i].H) / std::abs(pts[i].H);
      r(2 * i) = e.real();
      r(2 * i + 1) = e.imag();
    }
    return r;
  };
  // refined by the one bounded Levenberg-Marquardt, forward-difference Jacobian
  LeastSquaresProblem lsq;
  lsq.evaluate = [&](const Eigen::VectorXd& q, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    *r = residual(q);
    if (!r->allFinite()) return false;
    if (J) {
      J->resize(r->size(), 4);
      for (int j = 0; j < 4; ++j) {
        Eigen::Vector4d qp = q;
        const double h = 1e-7 * std::max(std::abs(q(j)), 1e-3);
        qp(j) += h;
        J->col(j) = (residual(qp) - *r) / h;
      }
    }
    return true;
  };
  LeastSquaresOptions lo;
  lo.max_iterations = 200;
  lo.max_trials = 100;  // until lambda passes max_lambda
  lo.gradient_tol = 0.0;
  lo.decrease_abs = 1e-30;
  lo.decrease_rel = 1e-14;
  lo.step_rel = 0.0;
  const Eigen::Vector4d q = levenberg_marquardt(lsq, Eigen::Vector4d(s.K, s.T1, s.T2, s.T3), lo).x;
  s = {q(0), q(1), q(2), q(3)};
  if (std::abs(s.T2) > std::abs(s.T1)) std::swap(s.T1, s.T2);
  return s;
}

std::complex<double> relay_describing_function(double A, double psi_star, double delta_star) {
  const double phi = std::asin(std::min(1.0, psi_star / A));
  return 4.0 * delta_star / (M_PI * A) * std::exp(cd(0, -phi));
}

namespace {
/// 1 + N(A) G(jw; A), with the cubic term linearised by its describing function.
cd characteristic(const Indices& s, double p, double psi_star, double delta_star, double A, double w) {
  const cd jw(0, w);
  const double c = 1.0 + 0.75 * p * w * w * A * A;  // r + p r^3 -> (1 + 3/4 p (wA)^2) r
  const cd G = s.K * (1.0 + jw * s.T3) / (jw * (s.T1 * s.T2 * jw * jw + (s.T1 + s.T2) * jw + c));
  return 1.0 + relay_describing_function(A, psi_star, delta_star) * G;
}
}  // namespace

std::vector<DfRoot> describing_function_roots(const Indices& s, double p, double psi_star, double delta_star) {
  std::vector<DfRoot> roots;
  auto F = [&](double A, double w) { return characteristic(s, p, psi_star, delta_star, A, w); };
  const double Tmax = std::max({std::abs(s.T1), std::abs(s.T2), 1e-3});
  if (!(psi_star >= 0.0 && std::isfinite(psi_star)))
    throw std::invalid_argument("describing function: psi* must be >= 0 (got " + std::to_string(psi_star) + ")");
  if (!(delta_star > 0.0 && std::isfinite(delta_star)))
    throw std::invalid_argument("describing function: delta* must be > 0 (got " + std::to_string(delta_star) + ")");
  // a bounded grid of starts (a pure relay, psi* = 0, starts at 1e-4 rad)
  for (double A0 = std::max(psi_star * 1.05, 1e-4); A0 < 20.0; A0 *= 1.25) {
    for (double w0 = 0.01 / Tmax; w0 < 100.0 / std::max(std::abs(s.T2), 1e-2 * Tmax); w0 *= 1.3) {
      double A = A0, w = w0;
      bool ok = false;
      for (int it = 0; it < 60; ++it) {
        const cd f = F(A, w);
        if (std::abs(f) < 1e-13) {
          ok = true;
          break;
        }
        const double hA = 1e-7 * A, hw = 1e-7 * w;
        const cd fA = (F(A + hA, w) - f) / hA, fw = (F(A, w + hw) - f) / hw;
        Eigen::Matrix2d J;
        J << fA.real(), fw.real(), fA.imag(), fw.imag();
        const Eigen::Vector2d step = J.fullPivLu().solve(Eigen::Vector2d(-f.real(), -f.imag()));
        double An = A + step(0), wn = w + step(1);
        if (!(An > psi_star) || !(wn > 0) || !std::isfinite(An) || !std::isfinite(wn)) break;
        A = An;
        w = wn;
      }
      if (!ok && std::abs(F(A, w)) > 1e-9) continue;
      bool dup = false;
      for (const auto& r : roots) dup = dup || (std::abs(r.amplitude - A) < 1e-6 * A && std::abs(r.omega - w) < 1e-6 * w);
      if (dup) continue;
      // Loeb: stable if dU/dA dV/dw - dU/dw dV/dA > 0, F = U + jV
      const double hA = 1e-6 * A, hw = 1e-6 * w;
      const cd fA = (F(A + hA, w) - F(A - hA, w)) / (2 * hA), fw = (F(A, w + hw) - F(A, w - hw)) / (2 * hw);
      const double loeb = fA.real() * fw.imag() - fw.real() * fA.imag();
      roots.push_back({A, w, loeb > 0});
    }
  }
  std::sort(roots.begin(), roots.end(), [](const DfRoot& a, const DfRoot& b) { return a.amplitude < b.amplitude; });
  return roots;
}

double critical_ratio(const Indices& s) {
  if (s.K > 0 && s.T1 > 0 && s.T2 >= 0) return std::numeric_limits<double>::infinity();
  const double Tmax = std::max({std::abs(s.T1), std::abs(s.T2), 1e-3});
  double best = std::numeric_limits<double>::infinity();
  for (double w = 1e-3 / Tmax; w < 1e3 / Tmax; w *= 1.001) {
    const cd G = yaw_rate_response(s, w) / cd(0, w);
    best = std::min(best, G.imag());
  }
  if (!(best < 0)) return 0.0;
  return -4.0 * best / M_PI;
}

FrequencyRoute detect_route(const TimeSeries& ts) {
  const auto& d = ts.has_rudder() ? ts.rudder_deg : ts.rudder_cmd_deg;
  double dmax = 0;
  for (double v : d) dmax = std::max(dmax, std::abs(v));
  size_t active = 0;
  for (double v : d) active += std::abs(v) > 0.01 * dmax;
  return active < d.size() / 5 ? FrequencyRoute::kImpulse : FrequencyRoute::kHarmonic;
}

std::vector<FrequencyPoint> frequency_points(const TimeSeries& ts, FrequencyRoute route) {
  if (route == FrequencyRoute::kAuto) route = detect_route(ts);
  if (route == FrequencyRoute::kImpulse) return impulse_response(ts);
  return {harmonic_response(ts)};
}

}  // namespace nomoto
