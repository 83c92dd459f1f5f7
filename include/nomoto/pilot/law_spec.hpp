#pragma once
/// A law described by its name and parameters (degrees at the edge), as the
/// CLI and the autopilot process take it; make_law() builds it.

#include <cmath>
#include <memory>
#include <string>

#include "nomoto/pilot/laws.hpp"

namespace nomoto {

struct LawSpec {
  std::string law = "hysteresis";  ///< hysteresis | deadband | pid
  double delta_deg = 10.0;         ///< hysteresis delta*
  double psi_deg = NAN;            ///< hysteresis psi* (NaN: = delta*, Kempf)
  double gamma = 1.0, td_s = 0.0;  ///< phase-lead filter (Fujino eq. 9)
  double kp = 1.0, ki = 0.0, kd = 10.0;  ///< pid
  double band_deg = 1.0, gain = 1.0, lowpass_s = 0.0;  ///< deadband

  double psi_star_deg() const { return std::isfinite(psi_deg) ? psi_deg : delta_deg; }
  /// Throws std::invalid_argument for an unknown law or bad parameters.
  std::unique_ptr<Law> make() const;
  std::string describe() const;
};

}  // namespace nomoto
