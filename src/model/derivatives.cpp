#include "nomoto/model/derivatives.hpp"

#include <cmath>
#include <map>
#include <stdexcept>


namespace nomoto {

NondimIndices indices_from_derivatives(const HydroDerivatives& d) {
  // det(M s + N) = a2 s^2 + a1 s + a0
  const double a2 = d.m_my * d.Iz_Jz + d.Y_rdot * d.N_betadot;
  const double a1 = -d.m_my * d.N_r + d.Y_beta * d.Iz_Jz + d.Y_rdot * d.N_beta + d.Y_r * d.N_betadot;
  const double a0 = -d.Y_beta * d.N_r + d.Y_r * d.N_beta;
  if (a0 == 0.0) throw std::invalid_argument("derivatives give det(N) = 0: no finite K'");
  const double c1 = -d.Y_delta, c2 = d.N_delta;
  const double b0 = d.N_beta * c1 + d.Y_beta * c2;   // numerator of r/delta
  const double b1 = d.N_betadot * c1 + d.m_my * c2;
  const double S = a1 / a0, P = a2 / a0;             // T1 + T2, T1 T2
  const double disc = S * S - 4.0 * P;
  if (disc < 0.0)
    throw std::invalid_argument("derivatives give complex time constants (an inherent periodic yawing)");
  const double q = std::sqrt(disc);
  double Ta = 0.5 * (S + q), Tb = 0.5 * (S - q);
  if (std::abs(Tb) > std::abs(Ta)) std::swap(Ta, Tb);
  NondimIndices out;
  out.T1 = Ta;
  out.T2 = Tb;
  out.K = b0 / a0;
  out.T3 = b0 != 0.0 ? b1 / b0 : 0.0;
  return out;
}

}  // namespace nomoto
