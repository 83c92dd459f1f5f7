#include "nomoto/core/units.hpp"
#include "nomoto/model/effect.hpp"

#include <cmath>

namespace nomoto {
/// A rudder whose lift is not linear in its angle. Fujii's rudder normal
/// force grows as sin(delta), and a rudder stalls past 25-35 deg of angle of
/// attack (later in a propeller race); a low-aspect-ratio rudder's cross-flow
/// lift grows faster than linearly instead. To third order in delta [rad]:
///   delta_eff = delta (1 - c delta^2 / 6)      c [1/rad^2]
/// c = 1 is sin(delta); c > 1 a lift that bends over sooner (stall); c < 0 a
/// lift steepening with the angle. c = 0 is the linear rudder. The bound
/// c <= 3 keeps delta_eff rising up to 47 deg.
class NonlinearRudder final : public Effect {
 public:
  std::string name() const override { return "nonlinear_rudder"; }
  std::string physics() const override {
    return "the rudder's lift is not linear in its angle (normal force ~ sin delta, stall at large angles; "
           "cross-flow lift of a low-aspect-ratio rudder): delta_eff = delta (1 - c delta^2/6), c = 1 is sin delta";
  }
  std::vector<ParamInfo> params() const override {
    ParamInfo c{"c", "1/rad^2", -3.0, 3.0, 0.0, "cubic bend of the rudder's lift: 1 is sin(delta), above 1 stall"};
    c.scale = 0.5;
    c.null_value = 0.0;
    return {c};
  }
  std::string untestable(const DataSummary& d) const override {
    // below 25 deg sin(delta) is within 3 % of delta and a rudder does not stall:
    // what bends a turn there is the hull's damping (cubic_yaw), not the rudder's lift
    if (d.max_abs_rudder_rad < deg_to_rad(25.0))
      return "the rudder never exceeds 25 deg: its lift is linear there within 3 % and it does not stall";
    return {};
  }
  std::vector<std::pair<std::string, std::string>> look_alikes() const override {
    return {{"cubic_yaw",
             "in steady turns both bend the spiral curve (r against delta); only transients tell the rudder's "
             "lift from the hull's damping"}};
  }
  bool has_rudder_map() const override { return true; }
  double rudder_map(double delta, const double* p) const override {
    return delta * (1.0 - p[0] * delta * delta / 6.0);
  }
};
NOMOTO_REGISTER_EFFECT(NonlinearRudder)
}  // namespace nomoto
