#include "nomoto/model/responses.hpp"

#include <cmath>
#include <stdexcept>

namespace nomoto {

double equivalent_first_order_T(const Indices& s) { return s.T1 + s.T2 - s.T3; }

std::complex<double> yaw_rate_response(const Indices& s, double omega) {
  const std::complex<double> jw(0.0, omega);
  return s.K * (1.0 + jw * s.T3) / ((1.0 + jw * s.T1) * (1.0 + jw * s.T2));
}

void ramp_step_response(const Indices& s, double delta0, double t1, double t, double* r, double* theta) {
  if (s.T1 == s.T2) throw std::invalid_argument("ramp_step_response needs T1 != T2");
  const double K = s.K, T1 = s.T1, T2 = s.T2, T3 = s.T3, T = T1 + T2 - T3;
  const double a = K * delta0 / (t1 * (T1 - T2));
  if (t <= t1) {
    *r = K * delta0 / t1 * (t - T) +
         a * (T1 * (T1 - T3) * std::exp(-t / T1) - T2 * (T2 - T3) * std::exp(-t / T2));
    *theta = K * delta0 / t1 * (t * t / 2.0 - T * t) +
             a * (T1 * T1 * (T1 - T3) * (1.0 - std::exp(-t / T1)) -
                  T2 * T2 * (T2 - T3) * (1.0 - std::exp(-t / T2)));
    return;
  }
  const double e1 = (std::exp(t1 / T1) - 1.0) * std::exp(-t / T1);
  const double e2 = (std::exp(t1 / T2) - 1.0) * std::exp(-t / T2);
  *r = K * delta0 - a * (T1 * (T1 - T3) * e1 - T2 * (T2 - T3) * e2);
  *theta = K * delta0 * t - K * delta0 * (T + t1 / 2.0) +
           a * (T1 * T1 * (T1 - T3) * e1 - T2 * T2 * (T2 - T3) * e2);
}

}  // namespace nomoto
