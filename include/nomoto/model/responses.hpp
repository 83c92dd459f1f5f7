#pragma once
/// Closed-form responses of the linear Nomoto model (Nomoto 1957 sec 1.3),
/// used as references for the simulation. K [1/s], T1, T2, T3 [s], rad.

#include <complex>

namespace nomoto {

struct Indices {
  double K = 0.0, T1 = 0.0, T2 = 0.0, T3 = 0.0;
};

/// The first-order T matching the ultimate phase (Fig. 2 caption, identical
/// to ((T1 - T3) T1 - (T2 - T3) T2) / (T1 - T2)): T = T1 + T2 - T3.
double equivalent_first_order_T(const Indices& s);

/// Yaw-rate frequency response Y(jw) = r/delta = K (1 + jw T3) / ((1 + jw T1)(1 + jw T2))
/// (eq. 5); its modulus is A(w) and its argument (with the quadrant, i.e.
/// atan2; docs/paper-corrections.md) phi(w).
std::complex<double> yaw_rate_response(const Indices& s, double omega);

/// Response to the ramp-step helm: delta rises uniformly to delta0 in t1, then
/// held (sec 1.3). For t > t1 uses the corrected factor (e^{+t1/Ti} - 1)
/// (docs/paper-corrections.md). Requires T1 != T2. Writes r(t) [rad/s] and theta(t) [rad].
void ramp_step_response(const Indices& s, double delta0, double t1, double t, double* r, double* theta);

}  // namespace nomoto
