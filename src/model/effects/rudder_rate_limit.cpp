#include "nomoto/model/effect.hpp"

#include <cmath>

namespace nomoto {
/// Steering-gear travel-rate limit, for data that record only the commanded
/// rudder: the ship responds to the command passed through a gear moving at
/// most rate_degps [deg/s]. Without it commands pass through an ideal gear.
/// In a simulation the ship's steering gear already limits the rate; there the
/// effect's rate is used as the gear's rate.
class RudderRateLimit final : public Effect {
 public:
  std::string name() const override { return "rudder_rate_limit"; }
  std::string physics() const override {
    return "steering-gear rate limit between the commanded and the actual rudder "
           "(for data recording only rudder_cmd_deg)";
  }
  std::vector<ParamInfo> params() const override {
    return {{"rate_degps", "deg/s", 1e-3, 1e4, 2.32, "maximum rudder rate"}};
  }
  double rudder_rate_limit_radps(const double* p) const override {
    return p[0] * M_PI / 180.0;
  }
};
NOMOTO_REGISTER_EFFECT(RudderRateLimit)
}  // namespace nomoto
