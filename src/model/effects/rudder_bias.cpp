#include "nomoto/core/units.hpp"
#include "nomoto/model/effect.hpp"

#include <cmath>

namespace nomoto {
/// Residual helm (Nomoto 1957 sec 2.4): the ship responds to delta + bias.
/// A ship that needs -b of helm to hold a straight course has bias = +b.
/// Stands for a neutral-rudder error, propeller asymmetry or a steady
/// wind/current yaw moment.  bias_deg [deg].
class RudderBias final : public Effect {
 public:
  std::string name() const override { return "rudder_bias"; }
  std::string physics() const override {
    return "residual helm: the ship responds to delta + bias (neutral-rudder error, "
           "propeller asymmetry, steady wind/current moment; Nomoto 1957 sec 2.4)";
  }
  std::vector<ParamInfo> params() const override {
    ParamInfo b{"bias_deg", "deg", -35.0, 35.0, 0.0, "rudder offset the ship responds to"};
    b.role = ParamRole::kRudderBias;
    b.scale = 1.0;
    b.null_value = 0.0;
    b.per_file = true;  // runs in different wind or current: each its own neutral rudder
    return {b};
  }
  void start(const DataSummary& d, double* p) const override { p[0] = d.bias0_deg; }
  void contribute(YawCoefficients& c, const double* p) const override {
    c.bias_rad += deg_to_rad(p[0]);
  }
};
NOMOTO_REGISTER_EFFECT(RudderBias)
}  // namespace nomoto
