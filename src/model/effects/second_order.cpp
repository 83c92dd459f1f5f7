#include "nomoto/model/effect.hpp"

namespace nomoto {
/// Turns nomoto1 into nomoto2 (Nomoto 1957 sec 1.1):
///   T1 T2 r'' + (T1 + T2) r' + r = K delta + K T3 delta'.
/// It has no parameters of its own: T1, T2, T3 are reported under `nomoto2`.
class SecondOrder final : public Effect {
 public:
  std::string name() const override { return "second_order"; }
  std::string physics() const override {
    return "second-order yaw dynamics from sway-yaw coupling: T1, T2, T3 "
           "(Nomoto 1957 sec 1.1); parameters reported under nomoto2";
  }
  std::vector<ParamInfo> params() const override { return {}; }
  bool makes_second_order() const override { return true; }
  size_t added_parameters() const override { return 2; }  // T2 and T3
  std::vector<std::pair<std::string, std::string>> look_alikes() const override {
    return {{"sensor_delay",
             "nomoto2 with T3 close to -T2 is the Pade form of a pure delay tau = 2 T2"}};
  }
};
NOMOTO_REGISTER_EFFECT(SecondOrder)
}  // namespace nomoto
