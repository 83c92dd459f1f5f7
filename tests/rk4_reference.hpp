#pragma once
/// A second, independent implementation of the closed loop for tests and the
/// benchmark: classical fixed-step RK4 on the original variables
///   nomoto2 + cubic: T1 T2 r'' + (T1 + T2) r' + r + p r^3 = K (delta + b) + K T3 delta'
/// written as psi' = r, r' = w, w' = (K(d+b) + K T3 d' - r - p r^3 - (T1+T2) w)/(T1 T2),
/// with the rudder rate d' taken from the gear (known in closed form), sampled
/// relay law at the ticks, and h = dt / substeps (split at the gear's kinks).

#include <cmath>
#include <vector>

#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/pilot/laws.hpp"

namespace nomoto::test {

/// One classical RK4 step of y' = f(t, y) with N states, from t over h;
/// k4 is evaluated at t4 (t + h, or just before it where the input kinks there).
template <int N, class F>
void rk4_step(const F& f, double t, double h, double* y, double t4) {
  double k1[N], k2[N], k3[N], k4[N], tmp[N];
  f(t, y, k1);
  for (int i = 0; i < N; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
  f(t + 0.5 * h, tmp, k2);
  for (int i = 0; i < N; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
  f(t + 0.5 * h, tmp, k3);
  for (int i = 0; i < N; ++i) tmp[i] = y[i] + h * k3[i];
  f(t4, tmp, k4);
  for (int i = 0; i < N; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

struct Rk4Ship {
  double K, T1, T2, T3, p, bias_rad;
  bool second_order;
};

inline std::vector<double> rk4_zigzag_heading(const Rk4Ship& s, const GearParams& gp, Law& law, double dt,
                                              double duration, int substeps, double psi0 = 0.0) {
  SteeringGear gear(gp);
  const long n = std::lround(duration / dt) + 1;
  std::vector<double> out;
  out.reserve(n);
  double y[3] = {psi0, 0.0, 0.0};  // psi, r, r' (any law: the error is psi - 0)
  auto f = [&](double t, const double* x, double* dx) {
    const double d = gear.angle(t) + s.bias_rad, dd = gear.rate(t);
    dx[0] = x[1];
    if (s.second_order) {
      dx[1] = x[2];
      dx[2] = (s.K * d + s.K * s.T3 * dd - x[1] - s.p * x[1] * x[1] * x[1] - (s.T1 + s.T2) * x[2]) / (s.T1 * s.T2);
    } else {
      dx[1] = (s.K * d - x[1] - s.p * x[1] * x[1] * x[1]) / s.T1;
      dx[2] = 0.0;
    }
  };
  double prev = NAN;
  for (long k = 0; k < n; ++k) {
    const double t = k * dt;
    out.push_back(y[0]);
    LawInput in;
    in.error = wrap_pi(y[0]);
    in.yaw_rate = y[1];
    in.dt = k == 0 ? 0.0 : dt;
    in.gear_at_limit = gear.at_limit(t);
    const double cmd = law.update(in);
    if (cmd != prev) {
      gear.command(t, cmd);
      prev = cmd;
    }
    // substeps of h, split at the gear's kink so that each RK4 step sees a smooth input
    const double h = dt / substeps;
    for (int j = 0; j < substeps; ++j) {
      double ta = t + j * h;
      const double tend = t + (j + 1) * h;
      while (ta < tend) {
        const double kink = gear.segment().next_breakpoint(ta);
        const double tb = (kink > ta && kink < tend) ? kink : tend;
        // (k4 with the rudder rate just before the kink, not after it)
        rk4_step<3>(f, ta, tb - ta, y, std::nextafter(tb, ta));
        ta = tb;
      }
    }
  }
  return out;
}

}  // namespace nomoto::test
