#include "nomoto/pilot/laws.hpp"

#include <cmath>

namespace nomoto {

double wrap_pi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

double lowpass_step(double x, double u, double dt, double tau) {
  if (tau <= 0.0) return u;
  return u + (x - u) * std::exp(-dt / tau);
}

}  // namespace nomoto
