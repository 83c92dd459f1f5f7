#include "nomoto/core/units.hpp"
#include "nomoto/gear/steering_gear.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nomoto {

double smooth_rate_limited_rate(double cmd, double delta, double rate, double tau) {
  return rate * std::tanh((cmd - delta) / (rate * tau));
}

double gear_step(double y, double cmd, double backlash, double rate, double h) {
  double target = y;  // backlash: no motion while |cmd - y| <= it
  if (cmd - y > backlash) target = cmd - backlash;
  else if (cmd - y < -backlash) target = cmd + backlash;
  const double lim = std::isfinite(rate) ? rate * h : INFINITY;
  return y + std::clamp(target - y, -lim, lim);
}

GearSegment GearSegment::make(double t0, double delta0, double target, double rate, double lag) {
  GearSegment s;
  s.t0 = t0;
  s.delta0 = delta0;
  s.target = target;
  s.rate = rate;
  s.lag = lag;
  const double e0 = std::abs(target - delta0);
  if (e0 == 0.0) {
    s.t_break = t0;
  } else if (lag > 0.0) {
    // full rate while |target - delta| > rate lag, then exponential
    s.t_break = e0 > rate * lag ? t0 + (e0 - rate * lag) / rate : t0;
  } else {
    s.t_break = t0 + e0 / rate;
  }
  return s;
}

double GearSegment::angle(double t) const {
  const double dir = target > delta0 ? 1.0 : (target < delta0 ? -1.0 : 0.0);
  if (dir == 0.0) return target;
  if (t <= t_break) return delta0 + dir * rate * (std::max(t, t0) - t0);
  if (lag <= 0.0) return target;
  const double at_break = delta0 + dir * rate * (t_break - t0);
  return target + (at_break - target) * std::exp(-(t - t_break) / lag);
}

double GearSegment::rate_at(double t) const {
  const double dir = target > delta0 ? 1.0 : (target < delta0 ? -1.0 : 0.0);
  if (dir == 0.0) return 0.0;
  if (t < t_break) return dir * rate;
  if (lag <= 0.0) return 0.0;
  return (target - angle(t)) / lag;
}

SteeringGear::SteeringGear(const GearParams& params, double delta0_rad, double t0)
    : params_(params),
      max_rad_(deg_to_rad(params.max_deg)),
      rate_radps_(deg_to_rad(params.rate_degps)),
      deadzone_rad_(deg_to_rad(params.deadzone_deg)) {
  reset(t0, delta0_rad);
}

void SteeringGear::reset(double t, double delta_rad) {
  const double d = std::clamp(delta_rad, -max_rad_, max_rad_);
  seg_ = GearSegment::make(t, d, d, rate_radps_, params_.lag_s);
  commanded_ = requested_ = d;
  clipped_ = false;
}

bool SteeringGear::command(double t, double cmd_rad) {
  if (!std::isfinite(cmd_rad)) throw std::invalid_argument("steering gear: non-finite rudder command");
  if (cmd_rad == requested_) return false;
  requested_ = cmd_rad;
  commanded_ = std::clamp(cmd_rad, -max_rad_, max_rad_);
  clipped_ = commanded_ != requested_;
  const double d = seg_.angle(t);
  const double e = commanded_ - d;
  double target = d;
  if (std::abs(e) > deadzone_rad_) target = commanded_ - std::copysign(deadzone_rad_, e);
  // The motion under a held command is autonomous: the same target means the
  // same motion (a new command inside the dead zone of a resting rudder).
  if (target == seg_.target) return false;
  seg_ = GearSegment::make(t, d, target, rate_radps_, params_.lag_s);
  return true;
}

RudderReport SteeringGear::report(double t) const {
  RudderReport r;
  r.t = t;
  r.angle = seg_.angle(t);
  r.rate = seg_.rate_at(t);
  r.commanded = commanded_;
  r.target = seg_.target;
  r.flags = flags(t);
  return r;
}

bool SteeringGear::follow(const RudderReport& r) {
  clipped_ = (r.flags & kGearCommandClipped) != 0;
  commanded_ = r.commanded;
  requested_ = r.commanded;  // what was asked beyond the limit is only known as the clipped flag
  if (r.target == seg_.target && std::abs(seg_.angle(r.t) - r.angle) <= 1e-12) return false;
  // With a lag the segment's rate is the limit (the rate at r.t follows from
  // the angle); without one, a moving rudder reports the rate it moves at.
  const double rate = params_.lag_s > 0.0 || r.rate == 0.0 ? rate_radps_ : std::abs(r.rate);
  seg_ = GearSegment::make(r.t, r.angle, r.target, rate, params_.lag_s);
  return true;
}

std::uint32_t SteeringGear::flags(double t) const {
  std::uint32_t f = clipped_ ? kGearCommandClipped : 0u;
  if (clipped_ || std::abs(seg_.angle(t)) >= max_rad_ * (1.0 - 1e-9)) f |= kGearSaturated;
  if (seg_.at_full_rate(t)) f |= kGearRateLimited;
  return f;
}

}  // namespace nomoto
