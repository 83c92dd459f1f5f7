#include "nomoto/core/units.hpp"
#include "nomoto/model/effect.hpp"

#include <algorithm>
#include <cmath>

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
    ParamInfo p{"p", "s^2", -1e9, 1e9, 0.0, "cubic yaw coefficient, r in rad/s"};
    p.role = ParamRole::kCubic;
    p.null_value = 0.0;
    return {p};
  }
  /// From the Norrbin regression (its sign decided by the data), else 0.
  void start(const DataSummary& d, double* p) const override {
    p[0] = std::isfinite(d.p0_cubic) ? d.p0_cubic : 0.0;
  }
  /// K and T of the same regression: an unstable ship (n1 < 0) starts with
  /// K, T < 0 and p < 0 (a spiral loop), never across the T = 0 singularity.
  void base_start(const DataSummary& d, double* K, double* T) const override {
    if (std::isfinite(d.K0_cubic) && std::isfinite(d.T0_cubic)) *K = d.K0_cubic, *T = d.T0_cubic;
  }
  /// The fit's step: p r^2 of order 1 at the largest yaw rate recorded.
  void fit_scales(const DataSummary& d, double* s) const override {
    const double r = std::max(d.max_abs_yaw_rate_radps, 1e-3);
    s[0] = 1.0 / (r * r);
  }
  std::string untestable(const DataSummary& d) const override {
    // p r^3 against r: below 0.05 deg/s the cubic term cannot be told from the linear one
    if (d.max_abs_yaw_rate_radps < deg_to_rad(0.05))
      return "the yaw rate never exceeds 0.05 deg/s: the cubic term is not excited";
    return {};
  }
  void contribute(YawCoefficients& c, const double* p) const override { c.p += p[0]; }
};
NOMOTO_REGISTER_EFFECT(CubicYaw)
}  // namespace nomoto
