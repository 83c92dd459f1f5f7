#include "nomoto/ident/recording_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Dense>

#include "nomoto/core/stats.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/zigzag.hpp"

namespace nomoto {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

/// The relay's amplitude if the command sits at c +- a for at least 80 % of
/// the samples and takes both sides of its centre c (which may be off zero:
/// a neutral rudder held against a residual helm); NaN otherwise.
double relay_amplitude(const std::vector<double>& cmd) {
  if (cmd.size() < 50) return NAN;
  const auto [lo, hi] = std::minmax_element(cmd.begin(), cmd.end());
  const double a = 0.5 * (*hi - *lo), m = 0.5 * (*hi + *lo);
  if (!(a >= 2.0)) return NAN;
  size_t at = 0, pos = 0, neg = 0;
  for (double c : cmd) {
    if (std::abs(std::abs(c - m) - a) <= 0.02 * a) ++at;
    if (c - m > 0.5 * a) ++pos;
    if (c - m < -0.5 * a) ++neg;
  }
  return at >= 0.8 * static_cast<double>(cmd.size()) && pos > 0 && neg > 0 ? a : NAN;
}

/// The zigzag analysis read the manoeuvre it claims: two reversals or more,
/// inside the record, with headings at them of alternating sign and like
/// size. Only then may its psi* judge the heading's units.
bool extraction_holds(const ZigzagResult& z, const TimeSeries& ts) {
  const auto& rev = z.times.reversals;
  const auto& at = z.times.at_reversal_deg;
  if (rev.size() < 2 || at.size() < 2 || !std::isfinite(z.start_s)) return false;
  const double span = ts.t_s.back() - z.start_s;
  for (double r : rev)
    if (!(r > 0.0 && r < span)) return false;
  const size_t n = std::min<size_t>(3, at.size());
  double lo = 1e300, hi = 0.0;
  for (size_t j = 0; j < n; ++j) {
    if (!std::isfinite(at[j]) || at[j] == 0.0) return false;
    if (j > 0 && (at[j] > 0) == (at[j - 1] > 0)) return false;
    lo = std::min(lo, std::abs(at[j]));
    hi = std::max(hi, std::abs(at[j]));
  }
  return hi <= 3.0 * lo;
}

/// psi* of a relay from its command's switches: the median over pairs of
/// switches in a row of half the heading's change between them (no course
/// of reference needed); NaN with fewer than three switches.
double relay_psi_star(const std::vector<double>& psi, const std::vector<double>& cmd) {
  const auto [lo, hi] = std::minmax_element(cmd.begin(), cmd.end());
  const double m = 0.5 * (*hi + *lo);
  std::vector<double> at;  // heading at each switch (the first sample on the new side)
  for (size_t i = 1; i < cmd.size(); ++i)
    if ((cmd[i] > m) != (cmd[i - 1] > m)) at.push_back(psi[i]);
  if (at.size() < 3) return NAN;
  std::vector<double> half;
  for (size_t k = 1; k < at.size(); ++k) half.push_back(0.5 * std::abs(at[k] - at[k - 1]));
  return median(std::move(half));
}

/// The median time step.
double median_step(const std::vector<double>& t) {
  std::vector<double> d;
  for (size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  return median(std::move(d));  // (NaN for one sample)
}

/// b within a factor 1.6 of `expected`.
bool near_ratio(double b, double expected) { return b > expected / 1.6 && b < expected * 1.6; }

/// The rudder's effect on the heading, by sign: the first-order equation
/// T r' + r = K (delta + b) integrated twice from the first sample,
///   int(psi - psi0) = -T (psi - psi0) + T r0 t + K iint(delta) + K b t^2/2,
/// fitted by least squares; K/T is the yaw acceleration a rudder angle gives,
/// positive for every ship whose rudder and heading share a sign convention
/// (a course-unstable ship has K and T both negative). Returns K/T where K and
/// T are each more than 10 standard errors from 0, NaN where the record cannot
/// tell (too little rudder or turning, or an ill-determined fit).
double rudder_effect_sign_fit(const std::vector<double>& t, const std::vector<double>& psi, const std::vector<double>& d,
                              bool with_bias) {
  const size_t n = t.size();
  if (n < 50) return NAN;
  const auto [dlo, dhi] = std::minmax_element(d.begin(), d.end());
  const auto [plo, phi] = std::minmax_element(psi.begin(), psi.end());
  if (*dhi - *dlo < 2.0 || *phi - *plo < 5.0) return NAN;
  // only a helm to both sides (a zigzag, a sine run): a one-sided helm (a
  // turning circle, a pull-out) holds one rudder long enough for a speed loss
  // or a nonlinear damping to pass for a sign, which a reversal does not
  if (!(*dhi >= 2.0 && *dlo <= -2.0)) return NAN;
  const int cols = with_bias ? 4 : 3;
  Eigen::MatrixXd X(n, cols);
  Eigen::VectorXd y(n);
  double i_psi = 0, i_d = 0, ii_d = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double h = t[i] - t[i - 1];
      i_psi += 0.5 * h * (psi[i] + psi[i - 1] - 2 * psi[0]);
      const double i_d_prev = i_d;
      i_d += 0.5 * h * (d[i] + d[i - 1]);
      ii_d += 0.5 * h * (i_d + i_d_prev);
    }
    const double s = t[i] - t[0];
    X(static_cast<Eigen::Index>(i), 0) = -(psi[i] - psi[0]);
    X(static_cast<Eigen::Index>(i), 1) = s;
    X(static_cast<Eigen::Index>(i), 2) = ii_d;
    if (with_bias) X(static_cast<Eigen::Index>(i), 3) = 0.5 * s * s;
    y(static_cast<Eigen::Index>(i)) = i_psi;
  }
  // scale the columns for the solve
  Eigen::VectorXd scale(cols);
  for (int k = 0; k < cols; ++k) {
    scale(k) = X.col(k).norm();
    if (!(scale(k) > 0)) return NAN;
    X.col(k) /= scale(k);
  }
  const Eigen::MatrixXd XtX = X.transpose() * X;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(XtX);
  if (ldlt.info() != Eigen::Success) return NAN;
  const Eigen::VectorXd c = ldlt.solve(X.transpose() * y);
  const double s2 = (y - X * c).squaredNorm() / static_cast<double>(n - cols);
  const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(cols, cols)) * s2;
  const double T = c(0) / scale(0), K = c(2) / scale(2);
  const double seT = std::sqrt(cov(0, 0)) / scale(0), seK = std::sqrt(cov(2, 2)) / scale(2);
  if (!(std::abs(T) > 10 * seT) || !(std::abs(K) > 10 * seK)) return NAN;
  return K / T;
}

/// K/T < 0 only where the fit with a residual helm and the fit without one
/// both say so (in a steady turn the rudder's double integral and the helm's
/// t^2/2 are nearly one column, and a speed loss there can push the first
/// alone across zero); NaN where either cannot tell.
double rudder_effect_sign(const std::vector<double>& t, const std::vector<double>& psi, const std::vector<double>& d) {
  const double a = rudder_effect_sign_fit(t, psi, d, true), b = rudder_effect_sign_fit(t, psi, d, false);
  if (!std::isfinite(a) || !std::isfinite(b)) return NAN;
  return (a < 0) == (b < 0) ? (std::abs(a) < std::abs(b) ? a : b) : NAN;
}

}  // namespace

void check_recording_units(const TimeSeries& ts) {
  const std::string name = ts.source.empty() ? "the recording" : ts.source;
  if (ts.size() < 3) return;
  if (ts.has_yaw_rate()) {
    // the heading's change against the integrated yaw rate, stride by stride:
    // slope b of d(psi) = b * integral(r) dt (b = 1 when both are right)
    const auto psi = unwrap_deg(ts.heading_deg);
    double sxy = 0, sxx = 0, travel = 0, travel_psi = 0, turned = 0;
    size_t a = 0;
    for (size_t i = 1; i < ts.size(); ++i) {
      const double r0 = ts.yaw_rate_degps[i - 1], r1 = ts.yaw_rate_degps[i];
      if (!std::isfinite(r0) || !std::isfinite(r1) || !std::isfinite(psi[i]) || !std::isfinite(psi[a])) return;
      turned += 0.5 * (r0 + r1) * (ts.t_s[i] - ts.t_s[i - 1]);
      if (ts.t_s[i] - ts.t_s[a] >= 10.0 || i + 1 == ts.size()) {
        const double dpsi = psi[i] - psi[a];
        sxy += dpsi * turned;
        sxx += turned * turned;
        travel += std::abs(turned);
        travel_psi += std::abs(dpsi);
        turned = 0;
        a = i;
      }
    }
    // judged where either turns at least 10 deg in all (one of them may be 57 times too small)
    if (std::max(travel, travel_psi) > 10.0 && sxx > 0) {
      const double b = sxy / sxx;
      // what the ratio says: heading in radians 1/57.3, time in milliseconds
      // 1/1000 (the yaw rate is integrated over a time 1000 times too long),
      // a yaw rate in rad/s 57.3; anything else far from 1 is two columns
      // that disagree, said as such
      const double step = median_step(ts.t_s);
      if (b > 0 && b < 0.1 && near_ratio(b, 1e-3))
        throw std::invalid_argument(
            name + ": column t_s looks like milliseconds: the heading changes " + num(b) +
            " times the yaw rate integrated over it (1/1000 if t_s counts milliseconds), and its step is " +
            num(step) + " (a 10 Hz record in seconds steps by 0.1); t_s must be seconds");
      if (b > 0 && b < 0.1 && near_ratio(b, 1.0 / 57.29578))
        throw std::invalid_argument(
            name + ": column heading_deg changes " + num(b) + " times the integrated yaw_rate_degps (over " +
            num(travel) + " deg of turning): heading_deg looks like radians (1/57.3); it must be degrees");
      if (b > 10.0 && near_ratio(b, 57.29578))
        throw std::invalid_argument(
            name + ": column yaw_rate_degps integrates to 1/" + num(b) + " of the heading's change (over " +
            num(travel_psi) + " deg of heading change): yaw_rate_degps looks like rad/s; it must be deg/s");
      if (std::abs(b) < 0.1 || std::abs(b) > 10.0)
        throw std::invalid_argument(
            name + ": columns heading_deg and yaw_rate_degps disagree: the heading changes " + num(b) +
            " times the yaw rate integrated over t_s (1 when both are right; not the 1/57.3 of radians, the "
            "57.3 of rad/s nor the 1/1000 of milliseconds): check each column's unit and t_s's (time step " +
            num(step) + ")");
      if (b < -0.5)
        throw std::invalid_argument(
            name + ": columns heading_deg and yaw_rate_degps have opposite signs (the heading changes " + num(b) +
            " times the integrated yaw rate): one of them is positive to port; both must be positive to starboard");
    }
  }
  // the rudder's sign against the heading's (where the rudder drives the model)
  {
    const bool cmd = !ts.has_rudder() && ts.rudder_cmd_complete();
    const auto& d = cmd ? ts.rudder_cmd_deg : ts.rudder_deg;
    if (d.size() == ts.size()) {
      const double kt = rudder_effect_sign(ts.t_s, unwrap_deg(ts.heading_deg), d);
      if (kt < 0)
        throw std::invalid_argument(
            name + ": column " + (cmd ? "rudder_cmd_deg" : "rudder_deg") +
            " turns the ship the wrong way: the heading answers it as a ship with K/T = " + num(kt) +
            " 1/s^2 (the first-order equation fitted to the whole record), and K/T is positive for every "
            "ship, stable or not, whose rudder and heading share a sign: the rudder looks positive to port; "
            "positive rudder must turn the heading positive (to starboard)");
    }
  }
  // a relay zigzag whose reversals come at headings far below any psi* run:
  // psi*/delta* of a zigzag steered in degrees is 1/35 or more (1 deg of
  // heading on 35 deg of rudder); in radians a 10/10 zigzag shows 1/57
  const auto& cmd = ts.rudder_cmd_complete() || !ts.has_rudder() ? ts.rudder_cmd_deg : ts.rudder_deg;
  const double amp = ts.has_rudder_cmd() || ts.has_rudder() ? relay_amplitude(cmd) : NAN;
  if (std::isfinite(amp)) {
    double psi_star = NAN, delta0 = amp;
    if (ts.rudder_cmd_complete()) {
      // the relay's own switches: half the heading's change between two in a row
      psi_star = relay_psi_star(unwrap_deg(ts.heading_deg), ts.rudder_cmd_deg);
    } else {
      ZigzagResult z;
      try {
        z = analyse_zigzag(ts);
      } catch (const std::exception&) {
        return;  // not a zigzag the analysis can read: nothing to judge
      }
      if (!extraction_holds(z, ts)) return;  // it did not read this manoeuvre: no judgement from it
      psi_star = z.psi_star_deg, delta0 = z.delta0_deg;
    }
    if (std::isfinite(psi_star) && std::isfinite(delta0) && delta0 >= 2.0 && std::abs(psi_star) < 0.022 * delta0)
      throw std::invalid_argument(
          name + ": a zigzag of " + num(delta0) + " deg of rudder reversed at headings of " + num(psi_star) +
          " deg (psi*/delta* = " + num(psi_star / delta0) +
          "; a zigzag steered in degrees reverses at 1/35 of its rudder or more): column heading_deg looks like "
          "radians; it must be degrees");
  }
}

}  // namespace nomoto
