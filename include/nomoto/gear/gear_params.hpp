#pragma once
#include <string>

namespace nomoto {

/// Steering-gear parameters (Nomoto 1957 Fig. 1, appendix): degrees at the edge.
struct GearParams {
  double max_deg = 35.0;      ///< saturation: |delta| <= max_deg
  double rate_degps = 2.32;   ///< rate limit (35 to -30 deg in 28 s); 1000 ~ ideal relay
  double lag_s = 0.0;         ///< first-order servo lag time constant (0: none)
  double deadzone_deg = 0.0;  ///< dead zone / backlash: no motion while |cmd - delta| <= it

  /// Empty when valid, else "gear.<field> = <value>: must be ...".
  std::string check() const;
};

}  // namespace nomoto
