#include "nomoto/model/effect.hpp"

namespace nomoto {
/// Course-stability nonlinearity (Fujino & Motora 1970 eq. 11, Norrbin):
///   ... + r + p r^3 = K delta ...      p [s^2], r [rad/s].
/// p > 0 stiffens the yaw damping of a stable ship at large rates; with K < 0,
/// T1 < 0 (an unstable ship) p < 0 closes the spiral loop.
class CubicYaw final : public Effect {
 public:
  std::string name() const override { return "cubic_yaw"; }
  std::string physics() const override {
    return "cubic yaw damping + p r^3: course-stability nonlinearity, spiral-loop "
           "shape (Fujino & Motora 1970 eq. 11, Norrbin)";
  }
  std::vector<ParamInfo> params() const override {
    return {{"p", "s^2", -1e9, 1e9, 0.0, "cubic yaw coefficient, r in rad/s"}};
  }
  void contribute(YawCoefficients& c, const double* p) const override { c.p += p[0]; }
};
NOMOTO_REGISTER_EFFECT(CubicYaw)
}  // namespace nomoto
