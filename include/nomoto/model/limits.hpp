#pragma once
/// Physical bounds used as guards, named once for every caller.

#include "nomoto/core/units.hpp"
#include <cmath>

namespace nomoto {

/// A simulated ship whose yaw rate exceeds this has diverged (a course-unstable
/// ship left uncontrolled, or a solver failure): 60 deg/s, far beyond any ship
/// under helm. Used by the simulator's divergence guard.
inline constexpr double kDivergedYawRateRadps = deg_to_rad(60.0);

/// No measurement or fitted trajectory of a ship has a yaw rate beyond this
/// (2 rad/s, about 115 deg/s): a message carrying more is rejected, a fit
/// trial reaching it is a diverged trial.
inline constexpr double kImplausibleYawRateRadps = 2.0;

}  // namespace nomoto
