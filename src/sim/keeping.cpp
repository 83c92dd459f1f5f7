#include "nomoto/sim/keeping.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nomoto {

KeepMetrics keeping_metrics(const std::vector<double>& t, const std::vector<double>& psi,
                            const std::vector<double>& rudder, double setpoint_deg, double rate_degps,
                            double skip_s) {
  if (t.size() != psi.size() || t.size() != rudder.size())
    throw std::invalid_argument("keeping metrics: the time, heading and rudder columns differ in length");
  size_t i0 = 0;
  while (i0 < t.size() && t[i0] < skip_s - 1e-9) ++i0;
  if (t.size() - i0 < 2)
    throw std::invalid_argument("keeping metrics: fewer than two ticks after the settling time of " +
                                std::to_string(skip_s) + " s");
  KeepMetrics m;
  const size_t n = t.size() - i0;
  double se = 0, sr = 0, travel = 0, limited_time = 0;
  int dir = 0;
  long reversals = 0;
  for (size_t i = i0; i < t.size(); ++i) {
    const double e = psi[i] - setpoint_deg;
    se += e * e;
    sr += rudder[i] * rudder[i];
    m.max_heading_deg = std::max(m.max_heading_deg, std::abs(e));
    if (i == i0) continue;
    const double d = rudder[i] - rudder[i - 1], dt = t[i] - t[i - 1];
    travel += std::abs(d);
    if (std::abs(d) >= 0.999 * rate_degps * dt) limited_time += dt;
    if (std::abs(d) > 1e-9) {
      const int s = d > 0 ? 1 : -1;
      if (dir != 0 && s != dir) ++reversals;
      dir = s;
    }
  }
  const double span = t.back() - t[i0];
  m.rms_heading_deg = std::sqrt(se / n);
  m.rms_rudder_deg = std::sqrt(sr / n);
  m.reversals_per_min = reversals / span * 60.0;
  m.rudder_travel_deg_per_h = travel / span * 3600.0;
  m.rate_limited_frac = limited_time / span;
  return m;
}

KeepMetrics keep_run(const Ship& ship, Law& law, const LoopOptions& o, double skip_s) {
  const LoopResult r = run_law(ship, law, o);
  const double course = std::isfinite(o.setpoint_deg) ? o.setpoint_deg : o.heading0_deg;  // (LoopOptions' default)
  return keeping_metrics(r.series.t_s, r.true_heading_deg, r.series.rudder_deg, course,
                         effective_gear(ship).rate_degps, skip_s);
}

KeepMetrics mean_metrics(const std::vector<KeepMetrics>& runs) {
  KeepMetrics m;
  if (runs.empty()) return m;
  for (const auto& r : runs) {
    m.rms_heading_deg += r.rms_heading_deg;
    m.max_heading_deg += r.max_heading_deg;
    m.rms_rudder_deg += r.rms_rudder_deg;
    m.reversals_per_min += r.reversals_per_min;
    m.rudder_travel_deg_per_h += r.rudder_travel_deg_per_h;
    m.rate_limited_frac += r.rate_limited_frac;
  }
  const double k = 1.0 / runs.size();
  m.rms_heading_deg *= k, m.max_heading_deg *= k, m.rms_rudder_deg *= k;
  m.reversals_per_min *= k, m.rudder_travel_deg_per_h *= k, m.rate_limited_frac *= k;
  return m;
}

}  // namespace nomoto
