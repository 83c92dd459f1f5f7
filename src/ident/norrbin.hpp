#pragma once
// Norrbin's coordinates of the fit, private to src/ident/ (the reported
// Norrbin form, NorrbinForm, is in nomoto/ident/fit.hpp).

#include <cmath>

namespace nomoto::ident_detail {

/// Norrbin's coordinates of a model with a cubic yaw term: the fit estimates
///   u = 1/T,  v = K/T,  w = p/T      (nomoto2: T1 in place of T)
/// in place of K, T, p, so that r' = v (delta + b) - u r - w r^3 passes
/// smoothly through the marginal ship u = 0 (T = +-infinity), where the
/// sign of the linear damping (Norrbin's n1 = sign u) is the data's: a
/// course-unstable ship is u < 0 with w < 0 (n3 > 0). K, T, p are reported.
struct Norrbin {
  int iK = -1, iT = -1, ip = -1;  // indices in the model's parameters; iK < 0: not used
  bool on() const { return iK >= 0; }
  /// u of at least 1e-12 1/s in size (T of at most 1e12 s): K, T, p stay finite.
  static double guard(double u) { return std::abs(u) < 1e-12 ? std::copysign(1e-12, u == 0.0 ? 1.0 : u) : u; }
  void to_internal(double* m) const {
    if (!on()) return;
    const double T = m[iT];
    m[iK] /= T, m[ip] /= T, m[iT] = 1.0 / T;
  }
  void to_model(double* m) const {
    if (!on()) return;
    const double u = guard(m[iT]);
    m[iK] /= u, m[ip] /= u, m[iT] = 1.0 / u;
  }
};

}  // namespace nomoto::ident_detail
