#include "nomoto/pilot/laws.hpp"

#include <cmath>
#include <stdexcept>

namespace nomoto {

double wrap_pi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

namespace {
/// Exact update of x' = (u - x)/tau over dt with u held.
double lowpass_step(double x, double u, double dt, double tau) {
  if (tau <= 0.0) return u;
  return u + (x - u) * std::exp(-dt / tau);
}
}  // namespace

Hysteresis::Hysteresis(double delta_star, double psi_star, double gamma, double T_D)
    : delta_star_(delta_star), psi_star_(psi_star), gamma_(gamma), T_D_(T_D) {
  if (!(delta_star > 0.0)) throw std::invalid_argument("hysteresis: delta* must be > 0");
  if (!(psi_star >= 0.0)) throw std::invalid_argument("hysteresis: psi* must be >= 0");
  if (!(gamma > 0.0 && gamma <= 1.0))
    throw std::invalid_argument("hysteresis: phase-lead gamma must be in (0, 1]");
  if (!(T_D >= 0.0)) throw std::invalid_argument("hysteresis: phase-lead T_D must be >= 0");
}

void Hysteresis::reset() {
  sign_ = +1;
  first_ = true;
  x_ = e_prev_ = e_f_ = 0.0;
}

double Hysteresis::update(const LawInput& in) {
  double e_f = in.error;
  if (has_filter()) {
    if (first_) {
      x_ = in.error;  // filter at rest on the first error
    } else {
      x_ = lowpass_step(x_, e_prev_, in.dt, gamma_ * T_D_);
    }
    e_f = in.error + (gamma_ - 1.0) * x_;
  }
  first_ = false;
  e_prev_ = in.error;
  e_f_ = e_f;
  if (sign_ > 0 && e_f >= psi_star_) sign_ = -1;
  else if (sign_ < 0 && e_f <= -psi_star_) sign_ = +1;
  return sign_ * delta_star_;
}

Deadband::Deadband(double gain, double band, double lowpass_s)
    : gain_(gain), band_(band), tau_(lowpass_s) {
  if (!(gain > 0.0)) throw std::invalid_argument("deadband: gain must be > 0");
  if (!(band >= 0.0)) throw std::invalid_argument("deadband: band must be >= 0");
  if (!(lowpass_s >= 0.0)) throw std::invalid_argument("deadband: low-pass time constant must be >= 0");
}

void Deadband::reset() {
  first_ = true;
  e_f_ = e_prev_ = 0.0;
}

double Deadband::update(const LawInput& in) {
  if (first_ || tau_ <= 0.0) e_f_ = in.error;
  else e_f_ = lowpass_step(e_f_, e_prev_, in.dt, tau_);
  first_ = false;
  e_prev_ = in.error;
  if (std::abs(e_f_) <= band_) return 0.0;
  return -gain_ * (e_f_ - std::copysign(band_, e_f_));
}

Pid::Pid(double kp, double ki, double kd) : kp_(kp), ki_(ki), kd_(kd) {
  if (!(kp >= 0.0 && ki >= 0.0 && kd >= 0.0)) throw std::invalid_argument("pid: gains must be >= 0");
}

double Pid::update(const LawInput& in) {
  const double step = in.error * in.dt;
  const bool shrinks = (integral_ > 0.0 && step < 0.0) || (integral_ < 0.0 && step > 0.0);
  if (!in.gear_at_limit || shrinks) integral_ += step;
  return -(kp_ * in.error + ki_ * integral_ + kd_ * in.yaw_rate);
}

}  // namespace nomoto
