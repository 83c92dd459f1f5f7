#include "nomoto/core/format.hpp"
#include "nomoto/gear/gear_params.hpp"

#include <cmath>
#include <sstream>

namespace nomoto {
std::string GearParams::check() const {
  auto bad = [](const std::string& f, double v, const std::string& unit, const std::string& rule) {
    return "gear." + f + " = " + fmt(v) + " " + unit + ": must be " + rule;
  };
  if (!(std::isfinite(max_deg) && max_deg > 0.0 && max_deg <= 90.0))
    return bad("max_deg", max_deg, "deg", "in (0, 90]");
  if (!(std::isfinite(rate_degps) && rate_degps > 0.0 && rate_degps <= 1e4))
    return bad("rate_degps", rate_degps, "deg/s", "in (0, 10000] (1000 stands for an ideal relay)");
  if (!(std::isfinite(lag_s) && lag_s >= 0.0 && lag_s <= 100.0))
    return bad("lag_s", lag_s, "s", "in [0, 100] (0: no lag)");
  if (!(std::isfinite(deadzone_deg) && deadzone_deg >= 0.0 && deadzone_deg < max_deg))
    return bad("deadzone_deg", deadzone_deg, "deg", "in [0, max_deg)");
  return {};
}

}  // namespace nomoto
