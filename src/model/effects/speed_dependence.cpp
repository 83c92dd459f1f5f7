#include "nomoto/model/effect.hpp"
#include "speed_scaling.hpp"

#include <cmath>

namespace nomoto {
/// Indices scale with the measured speed U against the approach speed U0
/// (Nomoto 1957 sec 1.1: K' = K L/U and T' = T U/L are speed-invariant):
///   K ~ U/U0;  T, T1, T2, T3 ~ U0/U;  p ~ (U0/U)^2.  No parameter of its own.
class SpeedDependence final : public Effect {
 public:
  std::string name() const override { return "speed_dependence"; }
  std::string physics() const override {
    return "indices scale with speed (speed loss in turns): K ~ U/U0, T ~ U0/U, "
           "p ~ (U0/U)^2 (nondimensional indices constant, Nomoto 1957 sec 1.1)";
  }
  std::vector<ParamInfo> params() const override { return {}; }
  bool needs_speed() const override { return true; }
  std::string untestable(const DataSummary& d) const override {
    if (!d.speed) return "no speed_mps column in every file";
    if (d.speed_loss < 0.02) return "the speed changes by less than 2 %: nothing to scale with";
    return {};
  }
  void scale(YawCoefficients& c, const Signals& s, const ModelContext& ctx,
             const double* /*p*/) const override {
    const double u = s.speed_mps, u0 = ctx.approach_speed_mps;
    if (!(u > 0.0) || !(u0 > 0.0)) return;  // no speed: indices as given
    const double k = u / u0;
    c.K *= k;
    effects::scale_hull_with_speed(c, k);
  }
};
NOMOTO_REGISTER_EFFECT(SpeedDependence)
}  // namespace nomoto
