#pragma once
/// The rudder angle as a known function of time: what the ship's right-hand
/// side reads. It sits below both the autopilot side (pilot/: helm programmes)
/// and the integrator (sim/: ShipSimulator), so neither includes the other.

#include <limits>

namespace nomoto {

/// "No kink or discontinuity ahead": the one sentinel for a breakpoint that
/// never comes (a held rudder, the end of a programme).
inline constexpr double kNoBreakpoint = std::numeric_limits<double>::infinity();

/// The rudder angle [rad] as a function of time [s], continuous between events.
class RudderSource {
 public:
  virtual ~RudderSource() = default;
  virtual double angle(double t) const = 0;
  /// Next kink or discontinuity strictly after t, or kNoBreakpoint.
  virtual double next_breakpoint(double t) const = 0;
};

}  // namespace nomoto
