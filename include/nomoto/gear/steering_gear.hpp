#pragma once
/// Steering gear (Nomoto 1957 Fig. 1): saturation, rate limit, optional
/// first-order servo lag and dead zone / backlash. Time-parametrised: the
/// caller passes the time, the gear never reads a clock.
///
/// Under a command held from t0 the rudder moves towards the target
///   target = cmd - sign(cmd - delta0) deadzone   (no motion if |cmd - delta0| <= deadzone)
/// as  delta' = clamp((target - delta) / lag, -rate, rate)   (lag > 0), or
///     delta' = rate sign(target - delta) until it arrives     (lag = 0).
/// Both have a closed form (linear, then exponential or constant): a segment.

#include <cstdint>
#include <limits>

#include "nomoto/gear/gear_params.hpp"

namespace nomoto {

enum GearFlag : std::uint32_t {
  kGearSaturated = 1u,    ///< the command was clipped to max_deg, or the rudder is at it
  kGearRateLimited = 2u,  ///< the rudder is moving at its full rate
};

/// The closed-form rudder motion under one held command. Angles in rad, t in s.
struct GearSegment {
  double t0 = 0.0;
  double delta0 = 0.0;
  double target = 0.0;
  double rate = 0.0;  ///< rate limit [rad/s]
  double lag = 0.0;   ///< lag time constant [s]
  double t_break = std::numeric_limits<double>::infinity();  ///< end of the full-rate part

  static GearSegment make(double t0, double delta0, double target, double rate, double lag);
  double angle(double t) const;
  double rate_at(double t) const;
  bool at_full_rate(double t) const { return t < t_break && target != delta0; }
  /// The next instant after t where the motion has a kink (arrival, start of
  /// the exponential), or +inf.
  double next_breakpoint(double t) const { return t < t_break ? t_break : std::numeric_limits<double>::infinity(); }
};

class SteeringGear {
 public:
  explicit SteeringGear(const GearParams& params, double delta0_rad = 0.0, double t0 = 0.0);

  /// A new command [rad] held from time t (>= the previous command's time).
  void command(double t, double cmd_rad);
  /// Rudder angle [rad] and rate [rad/s] at t (>= the last command's time).
  double angle(double t) const { return seg_.angle(t); }
  double rate(double t) const { return seg_.rate_at(t); }
  /// GearFlag bits at t.
  std::uint32_t flags(double t) const;
  bool at_limit(double t) const { return flags(t) != 0; }
  /// The command after clipping to +-max_deg [rad], and as requested.
  double commanded() const { return commanded_; }
  double requested() const { return requested_; }
  const GearSegment& segment() const { return seg_; }
  const GearParams& params() const { return params_; }
  /// Puts the rudder at delta [rad], at rest, at time t (a restart or a replica).
  void reset(double t, double delta_rad);

 private:
  GearParams params_;
  GearSegment seg_;
  double max_rad_, rate_radps_, deadzone_rad_;
  double commanded_ = 0.0, requested_ = 0.0;
};

}  // namespace nomoto
