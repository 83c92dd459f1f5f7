#include "nomoto/ident/recording_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/zigzag.hpp"

namespace nomoto {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

/// The relay's amplitude if the command sits at +-a for at least 80 % of
/// the samples and takes both signs; NaN otherwise.
double relay_amplitude(const std::vector<double>& cmd) {
  if (cmd.size() < 50) return NAN;
  double a = 0;
  for (double c : cmd) a = std::max(a, std::abs(c));
  if (!(a >= 2.0)) return NAN;
  size_t at = 0, pos = 0, neg = 0;
  for (double c : cmd) {
    if (std::abs(std::abs(c) - a) <= 0.02 * a) ++at;
    if (c > 0.5 * a) ++pos;
    if (c < -0.5 * a) ++neg;
  }
  return at >= 0.8 * static_cast<double>(cmd.size()) && pos > 0 && neg > 0 ? a : NAN;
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
      if (std::abs(b) < 0.1)
        throw std::invalid_argument(
            name + ": column heading_deg changes " + num(b) + " times the integrated yaw_rate_degps (over " +
            num(travel) + " deg of turning): heading_deg looks like radians (1/57.3); it must be degrees");
      if (std::abs(b) > 10.0)
        throw std::invalid_argument(
            name + ": column yaw_rate_degps integrates to 1/" + num(b) + " of the heading's change (over " +
            num(travel_psi) + " deg of heading change): yaw_rate_degps looks like rad/s; it must be deg/s");
      if (b < -0.5)
        throw std::invalid_argument(
            name + ": columns heading_deg and yaw_rate_degps have opposite signs (the heading changes " + num(b) +
            " times the integrated yaw rate): one of them is positive to port; both must be positive to starboard");
    }
  }
  // a relay zigzag whose reversals come at headings far below any psi* run
  const auto& cmd = ts.rudder_cmd_complete() || !ts.has_rudder() ? ts.rudder_cmd_deg : ts.rudder_deg;
  const double amp = ts.has_rudder_cmd() || ts.has_rudder() ? relay_amplitude(cmd) : NAN;
  if (std::isfinite(amp)) {
    double psi_star = NAN, delta0 = NAN;
    try {
      const ZigzagResult z = analyse_zigzag(ts);
      psi_star = z.psi_star_deg;
      delta0 = z.delta0_deg;
    } catch (const std::exception&) {
      return;  // not a zigzag the analysis can read: nothing to judge
    }
    if (std::isfinite(psi_star) && std::isfinite(delta0) && delta0 >= 2.0 && std::abs(psi_star) < 0.05 * delta0)
      throw std::invalid_argument(
          name + ": a zigzag of " + num(delta0) + " deg of rudder reversed at headings of " + num(psi_star) +
          " deg (psi*/delta* = " + num(psi_star / delta0) +
          "; no zigzag is steered below 0.05): column heading_deg looks like radians; it must be degrees");
  }
}

}  // namespace nomoto
