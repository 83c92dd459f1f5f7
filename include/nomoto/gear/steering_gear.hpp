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
#include "nomoto/gear/rudder_source.hpp"

namespace nomoto {

enum GearFlag : std::uint32_t {
  kGearSaturated = 1u,      ///< the command was clipped to max_deg, or the rudder is at it
  kGearRateLimited = 2u,    ///< the rudder is moving at its full rate
  kGearCommandClipped = 4u, ///< the command in force asked for more than max_deg (implies kGearSaturated)
};

/// The closed-form rudder motion under one held command. Angles in rad, t in s.
struct GearSegment {
  double t0 = 0.0;
  double delta0 = 0.0;
  double target = 0.0;
  double rate = 0.0;  ///< rate limit [rad/s]
  double lag = 0.0;   ///< lag time constant [s]
  double t_break = kNoBreakpoint;  ///< end of the full-rate part

  static GearSegment make(double t0, double delta0, double target, double rate, double lag);
  double angle(double t) const;
  double rate_at(double t) const;
  bool at_full_rate(double t) const { return t < t_break && target != delta0; }
  /// The next instant after t where the motion has a kink (arrival, start of
  /// the exponential), or +inf.
  double next_breakpoint(double t) const { return t < t_break ? t_break : kNoBreakpoint; }
};

/// A gear segment as the ship's rudder source.
class SegmentSource final : public RudderSource {
 public:
  SegmentSource() = default;
  explicit SegmentSource(const GearSegment& s) : seg_(s) {}
  double angle(double t) const override { return seg_.angle(t); }
  double next_breakpoint(double t) const override { return seg_.next_breakpoint(t); }
  GearSegment seg_;
};

/// What a gear reports of its rudder at time t (the RUDDER_STATE contract):
/// enough to extrapolate the motion exactly until the next report.
struct RudderReport {
  double t = 0.0;          ///< [s]
  double angle = 0.0;      ///< [rad]
  double rate = 0.0;       ///< [rad/s]
  double commanded = 0.0;  ///< the command after clipping to +-max [rad]
  double target = 0.0;     ///< where the rudder moves to: commanded less the dead zone [rad]
  std::uint32_t flags = 0; ///< GearFlag bits at t
};

/// The gear's rate limit in the smooth form a fit can differentiate with
/// respect to the rate (the rudder then is a state of the fitted ODE, driven
/// by the recorded command):
///   delta' = R tanh((cmd - delta) / (R tau))
/// Far from the command (|cmd - delta| >> R tau) it moves at the full rate R,
/// like SteeringGear; within R tau of it the corner of the rate limit is
/// rounded into a first-order approach with time constant tau. As tau -> 0 it
/// is SteeringGear's motion without lag or dead zone (tested). Angles in rad,
/// R in rad/s.
inline constexpr double kSmoothGearTau = 0.1;  ///< [s]
double smooth_rate_limited_rate(double cmd, double delta, double rate, double tau = kSmoothGearTau);

/// One discrete step of h seconds of a gear at rudder y towards command cmd
/// (within its travel): no motion while |cmd - y| <= backlash, else towards
/// cmd -+ backlash, by at most rate h (rate INFINITY: at once). The stepped
/// gear of the describing function's chain and of the fit's start for a
/// rate limit; SteeringGear moves in closed form between commands. Angles in
/// rad, rate in rad/s.
double gear_step(double y, double cmd, double backlash, double rate, double h);

class SteeringGear {
 public:
  explicit SteeringGear(const GearParams& params, double delta0_rad = 0.0, double t0 = 0.0);

  /// A new command [rad] held from time t (>= the previous command's time).
  /// A command beyond +-max_deg is an order to go hard over: it is clipped and
  /// flagged (kGearCommandClipped); only a non-finite command is refused
  /// (std::invalid_argument). Returns false when the rudder's motion stays
  /// the same (the command in force, or a new one with the same target, e.g.
  /// inside the dead zone of a resting rudder).
  bool command(double t, double cmd_rad);
  /// The report of the rudder at t, for RUDDER_STATE.
  RudderReport report(double t) const;
  /// Makes this gear a replica of a reported one: from r.t on, the rudder
  /// moves from r.angle towards r.target with this gear's rate limit and lag
  /// (the motion under a held command is autonomous, so this continues the
  /// reporting gear's motion exactly when both share the parameters). Returns
  /// false, changing nothing, when the report predicts the motion already in
  /// force (same target, same angle at r.t to 1e-12 rad).
  bool follow(const RudderReport& r);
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
  bool clipped_ = false;
};

}  // namespace nomoto
