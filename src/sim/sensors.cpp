#include "nomoto/sim/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nomoto {

Sensors::Sensors(double delay_s, std::shared_ptr<const Disturbance> noise) : delay_(delay_s), noise_(std::move(noise)) {
  if (!(delay_s >= 0.0 && std::isfinite(delay_s))) throw std::invalid_argument("sensor delay must be >= 0 s");
}

ShipState Sensors::measure(const ShipState& truth) {
  const long k = tick_++;
  ShipState m = truth;
  if (!history_.empty() && truth.t < history_.back().t)
    throw std::invalid_argument("sensors: measurements must come in time order");
  history_.push_back(truth);  // (kept without a delay too: set_delay may give one later)
  if (delay_ > 0.0) {
    m = at(truth.t - delay_);
    m.t = truth.t;
  }
  if (noise_) {  // the sensors' own noise: what the autopilot sees
    m.psi += noise_->heading_noise(k);
    m.r += noise_->yaw_rate_noise(k);
  }
  return m;
}

void Sensors::set_delay(double delay_s) {
  if (!(delay_s >= 0.0 && std::isfinite(delay_s))) throw std::invalid_argument("sensor delay must be >= 0 s");
  delay_ = delay_s;
}

ShipState Sensors::at(double t) const {
  const auto& h = history_;
  if (t <= h.front().t) return h.front();
  auto it = std::lower_bound(h.begin(), h.end(), t, [](const ShipState& s, double v) { return s.t < v; });
  if (it == h.end()) return h.back();
  const ShipState& b = *it;
  const ShipState& a = *(it - 1);
  const double dt = b.t - a.t, s = (t - a.t) / dt;
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  ShipState out;
  out.t = t;
  out.psi = h00 * a.psi + h10 * dt * a.r + h01 * b.psi + h11 * dt * b.r;
  out.r = h00 * a.r + h10 * dt * a.rdot + h01 * b.r + h11 * dt * b.rdot;
  return out;
}

void add_instrument_noise(TimeSeries& ts, const InstrumentNoise& n, std::mt19937& gen) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (size_t i = 0; i < ts.size(); ++i) {
    if (n.heading_deg > 0) ts.heading_deg[i] += n.heading_deg * g(gen);
    if (n.yaw_rate_degps > 0 && ts.has_yaw_rate()) ts.yaw_rate_degps[i] += n.yaw_rate_degps * g(gen);
    if (n.compass) ts.heading_deg[i] = std::fmod(std::fmod(ts.heading_deg[i], 360.0) + 360.0, 360.0);
  }
}

}  // namespace nomoto
