#include "nomoto/core/units.hpp"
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
    ParamInfo p{"rate_degps", "deg/s", 1e-3, 1e4, 2.32, "maximum rudder rate"};
    p.role = ParamRole::kRudderRate;
    p.scale = 1.0;  // no null value: a rate limit vanishes only at infinite rate
    return {p};
  }
  void start(const DataSummary& /*d*/, double* p) const override { p[0] = 2.0; }
  /// Far from the true rate the limit is never (or always) active and the
  /// error surface is flat: start also slow and fast.
  std::vector<std::vector<double>> more_starts(const DataSummary& /*d*/) const override {
    return {{0.7}, {5.0}};
  }
  std::string untestable(const DataSummary& d) const override {
    if (d.rudder_measured)
      return "the rudder angle is measured (rudder_deg): the gear's rate limit is already in the input";
    if (!d.rudder_commanded) return "no rudder_cmd_deg column: no command for a gear to follow";
    return {};
  }
  double rudder_rate_limit_radps(const double* p) const override {
    return deg_to_rad(p[0]);
  }
};
NOMOTO_REGISTER_EFFECT(RudderRateLimit)
}  // namespace nomoto
