#include "nomoto/model/effect.hpp"
#include "speed_scaling.hpp"

#include <cmath>

namespace nomoto {
/// Speed dependence with the rudder in the propeller's race. At constant
/// propeller revolutions the race keeps its speed when the ship slows, so the
/// rudder's inflow dynamic pressure falls less than U^2:
///   U_R^2 = (1 - a) U^2 + a U0^2      (a: the race's share at approach speed)
/// The hull's indices scale as in speed_dependence (T ~ U0/U, p ~ (U0/U)^2)
/// and the rudder gain with its inflow: K ~ U_R^2 / (U U0).
/// At a = 0 this is speed_dependence.
class PropellerRace final : public Effect {
 public:
  std::string name() const override { return "propeller_race"; }
  std::string physics() const override {
    return "the rudder sits in the propeller race, which keeps its speed at constant rpm when the ship "
           "slows: rudder inflow U_R^2 = (1-a) U^2 + a U0^2, so K ~ U_R^2/(U U0) while T ~ U0/U, p ~ (U0/U)^2";
  }
  std::vector<ParamInfo> params() const override {
    ParamInfo a{"a", "1", 0.0, 1.0, 0.2, "the propeller race's share of the rudder's inflow dynamic pressure at approach speed"};
    a.scale = 0.2;
    a.null_value = 0.0;
    return {a};
  }
  bool needs_speed() const override { return true; }
  std::vector<std::string> generalises() const override { return {"speed_dependence"}; }
  std::string untestable(const DataSummary& d) const override {
    if (!d.speed) return "no speed_mps column in every file";
    if (d.speed_loss < 0.1) return "the speed falls by less than 10 %: the race and the hull scale alike";
    return {};
  }
  void scale(YawCoefficients& c, const Signals& s, const ModelContext& ctx, const double* p) const override {
    const double u = s.speed_mps, u0 = ctx.approach_speed_mps;
    if (!(u > 0.0) || !(u0 > 0.0)) return;
    const double k = u / u0;
    c.K *= ((1.0 - p[0]) * k * k + p[0]) / k;
    effects::scale_hull_with_speed(c, k);
  }
};
NOMOTO_REGISTER_EFFECT(PropellerRace)
}  // namespace nomoto
