#include "nomoto/pilot/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nomoto {

Autopilot::Autopilot(std::unique_ptr<Law> law, double max_rudder_rad, double setpoint_rad)
    : law_(std::move(law)), max_rad_(max_rudder_rad), setpoint_(setpoint_rad) {
  if (!law_) throw std::invalid_argument("autopilot: no law");
  if (!(max_rudder_rad > 0.0 && std::isfinite(max_rudder_rad)))
    throw std::invalid_argument("autopilot: the gear's max rudder must be > 0");
  law_->reset();
}

void Autopilot::reset() {
  law_->reset();
  last_t_ = std::numeric_limits<double>::quiet_NaN();
  error_ = command_ = 0.0;
  clamped_ = false;
}

double Autopilot::step(double t, double heading, double yaw_rate, bool gear_at_limit) {
  if (!std::isfinite(setpoint_)) setpoint_ = heading;
  LawInput in;
  in.error = wrap_pi(heading - setpoint_);
  in.yaw_rate = yaw_rate;
  in.gear_at_limit = gear_at_limit || clamped_;
  in.dt = std::isfinite(last_t_) && t >= last_t_ ? t - last_t_ : 0.0;
  const double raw = law_->update(in);
  if (!std::isfinite(raw)) throw std::runtime_error("law " + law_->name() + " gave a non-finite command");
  last_t_ = t;
  error_ = in.error;
  command_ = std::clamp(raw, -max_rad_, max_rad_);
  clamped_ = command_ != raw;
  return command_;
}

}  // namespace nomoto
