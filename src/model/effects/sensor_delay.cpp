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
    ParamInfo p{"delay_s", "s", 0.0, 60.0, 0.0, "measurement delay"};
    p.role = ParamRole::kDelay;
    p.scale = 1.0;
    p.null_value = 0.0;
    return {p};
  }
  void start(const DataSummary& /*d*/, double* p) const override { p[0] = 0.2; }
  /// A delay's error surface has local minima a sampling period apart near
  /// zero and far out: start also at 1 s and 3 s.
  std::vector<std::vector<double>> more_starts(const DataSummary& /*d*/) const override {
    return {{1.0}, {3.0}};
  }
  std::vector<std::pair<std::string, std::string>> look_alikes() const override {
    return {{"second_order",
             "a short pure delay tau is the first-order Pade form of nomoto2 with T3 = -T2 = -tau/2"}};
  }
  double sensor_delay_s(const double* p) const override { return p[0]; }
};
NOMOTO_REGISTER_EFFECT(SensorDelay)
}  // namespace nomoto
