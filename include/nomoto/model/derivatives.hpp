#pragma once
/// Hydrodynamic derivatives to steering-quality indices (Nomoto 1957 sec 1.1;
/// Fujino & Motora 1970 Table 2). Nondimensional (t' = t U/L, r' = r L/U),
/// drift angle beta = -v/U, Newton form:
///   sway: (m'+m'y) beta' + Y'rdot r'' + Y'beta beta + Y'r r' = -Y'delta delta
///   yaw : -N'betadot beta' + (I'z+J'z) r'' - N'beta beta - N'r r' = N'delta delta
/// with Y'r net of -(m'+m'x). Eliminating beta:
///   T1'T2' r''' + (T1'+T2') r'' + r' = K' delta + K' T3' delta'
/// T1'T2' and T1'+T2' are the s^2 and s coefficients of det(M s + N)/det(N).

#include <string>

namespace nomoto {

struct HydroDerivatives {
  double m_my, Y_beta, N_betadot, N_beta, Y_r, Y_rdot, N_r, Iz_Jz, Y_delta, N_delta;
};

struct NondimIndices {
  double T1, T2, T3, K;  ///< nondimensional; abs(T1) >= abs(T2)
};

/// Throws std::invalid_argument when det(N) = 0 or the time constants are
/// complex (an inherent periodic yawing, Nomoto 1957 sec 1.1).
NondimIndices indices_from_derivatives(const HydroDerivatives& d);

}  // namespace nomoto
