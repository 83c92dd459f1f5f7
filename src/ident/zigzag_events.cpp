// The events of a recorded zigzag (zigzag_detail.hpp): the helm read about
// its centre, its start, reversals and t1; the heading's extremes, zero
// crossings and values at the reversals, at which zigzag.cpp solves Nomoto's
// lines (10)-(15).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "zigzag_detail.hpp"

namespace nomoto::zigzag_detail {
namespace {

/// The helm's two plateaus may sit off the rudder's zero (a neutral rudder
/// the helmsman or autopilot holds against a residual helm): the helm is read
/// about its centre c, halfway between the plateaus, with delta0 half their
/// distance; c = 0 where the rudder does not go well to both sides. Returns c
/// and takes it off `d`.
double helm_centre(std::vector<double>* rudder) {
  std::vector<double>& d = *rudder;
  if (d.empty()) return 0.0;
  const auto [lo_it, hi_it] = std::minmax_element(d.begin(), d.end());
  const double lo = *lo_it, hi = *hi_it, range = hi - lo;
  std::vector<double> up, down;
  for (double v : d) {
    if (v >= hi - 0.1 * range) up.push_back(v);
    if (v <= lo + 0.1 * range) down.push_back(v);
  }
  double c0 = 0.0;
  if (range > 1.0 && !up.empty() && !down.empty()) {
    const double dh = median(up), dl = median(down), half = 0.5 * (dh - dl);
    if (dh >= 0.3 * half && dl <= -0.3 * half) c0 = 0.5 * (dh + dl);
  }
  for (double& v : d) v -= c0;
  return c0;
}

}  // namespace

/// Line fit x = a + b t over samples; returns (a, b).
std::pair<double, double> line_fit(const std::vector<double>& t, const std::vector<double>& x) {
  const size_t n = t.size();
  double st = 0, sx = 0, stt = 0, stx = 0;
  for (size_t i = 0; i < n; ++i) st += t[i], sx += x[i], stt += t[i] * t[i], stx += t[i] * x[i];
  const double b = (n * stx - st * sx) / (n * stt - st * st);
  return {(sx - b * st) / n, b};
}


void heading_events(const std::vector<double>& t, const std::vector<double>& th, ZigzagTimes* z, double s0,
                    const std::vector<double>* r) {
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
    // zero crossing after the extreme, before the next reversal; NaN where the
    // heading does not cross its initial course there, so that zeros_t[j]
    // always belongs to reversal j
    double zero = NAN;
    for (size_t i = best; i + 1 < t.size() && t[i + 1] <= end; ++i) {
      if ((th[i] > 0) != (th[i + 1] > 0)) {
        zero = t[i] + (0 - th[i]) / (th[i + 1] - th[i]) * (t[i + 1] - t[i]);
        break;
      }
    }
    z->zeros_t.push_back(zero);
    side = -side;
  }
}

Extracted extract(const TimeSeries& ts, double* start, double* delta0_rad, double* center_deg, double* heading0_deg,
                  std::vector<double>* t_rel, std::vector<double>* theta, std::vector<double>* rate) {
  const std::string name = ts.source.empty() ? "series" : ts.source;
  if (!ts.has_rudder())
    throw std::invalid_argument(name + ": the zigzag analysis needs the measured rudder (rudder_deg) for t1");
  const auto& t = ts.t_s;
  std::vector<double> d = ts.rudder_deg;
  *center_deg = helm_centre(&d);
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
  // start of helm: the first rise away from the rudder the record starts with
  // (samples between 10 % and 80 % of delta0 from it), extrapolated to the
  // helm's centre
  const double d_init = d.empty() ? 0.0 : d.front();
  size_t i0 = 0;
  while (i0 < d.size() && std::abs(d[i0] - d_init) < 0.1 * d0) ++i0;
  if (i0 >= d.size()) throw std::invalid_argument(name + ": no helm");
  Extracted ex;
  ex.s0 = d[i0] > d_init ? 1.0 : -1.0;
  std::vector<double> rt, rd;
  for (size_t i = i0; i < d.size() && ex.s0 * d[i] < 0.8 * d0; ++i) rt.push_back(t[i]), rd.push_back(d[i]);
  double t_start = t[i0];
  if (rt.size() >= 2) {
    const auto [a, b] = line_fit(rt, rd);
    if (b != 0 && std::isfinite(-a / b)) t_start = -a / b;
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
    const auto [c0r, c1] = line_fit(lt, ld);
    const double t_mid = -c0r / c1, t1 = d0 / std::abs(c1);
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

}  // namespace nomoto::zigzag_detail
