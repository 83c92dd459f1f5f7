#include "nomoto/model/effect.hpp"

namespace nomoto {
/// Pure transport delay on the heading and yaw-rate measurements:
///   psi_meas(t) = psi(t - delay_s), r_meas(t) = r(t - delay_s).   delay_s [s].
class SensorDelay final : public Effect {
 public:
  std::string name() const override { return "sensor_delay"; }
  std::string physics() const override {
    return "transport delay of the compass / rate-gyro signal (filtering, bus latency)";
  }
  std::vector<ParamInfo> params() const override {
    return {{"delay_s", "s", 0.0, 60.0, 0.0, "measurement delay"}};
  }
  double sensor_delay_s(const double* p) const override { return p[0]; }
};
NOMOTO_REGISTER_EFFECT(SensorDelay)
}  // namespace nomoto
