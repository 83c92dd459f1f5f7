#pragma once
/// The hull's indices at speed U against the approach speed U0, k = U/U0
/// (Nomoto 1957 sec 1.1: T' = T U/L and p' = p (U/L)^2 are speed-invariant):
/// T, T1, T2, T3 ~ 1/k, p ~ 1/k^2. Shared by speed_dependence and
/// propeller_race, which differ in the rudder's gain K.
#include "nomoto/model/effect.hpp"

namespace nomoto::effects {
inline void scale_hull_with_speed(YawCoefficients& c, double k) {
  c.T1 /= k;
  c.T2 /= k;
  c.T3 /= k;
  c.p /= k * k;
}
}  // namespace nomoto::effects
