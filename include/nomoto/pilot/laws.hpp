#pragma once
/// Autopilot (helmsman) laws: one small class each, never reading a clock,
/// each defined and registered by name in its own file (src/pilot/laws/;
/// see law_registry.hpp).
/// The caller wraps the heading error once (to +-pi) and passes it with the
/// yaw rate, the time since the previous call and the gear's limit flag.
/// Angles in rad, rates in rad/s, times in s; positive rudder turns the
/// heading positive, so every law steers against a positive error.

#include <complex>
#include <limits>
#include <memory>
#include <optional>
#include <string>

namespace nomoto {

struct LawInput {
  double error = 0.0;         ///< heading - setpoint, wrapped to +-pi [rad]
  double yaw_rate = 0.0;      ///< measured [rad/s]
  bool gear_at_limit = false; ///< the gear is saturated or at full rate
  double dt = 0.0;            ///< since the previous call [s] (0 at the first)
};

/// A relay's switching surface, for a simulator that switches it at the
/// exact crossing (CVODE's root finding; sim's Switching::kContinuous): the
/// rudder is sign * delta*, switched where the (filtered) heading error
/// reaches -sign * psi*... as Hysteresis::update does at its ticks.
struct RelaySurface {
  double delta_star = 0.0, psi_star = 0.0;  ///< [rad]
  bool filter = false;                      ///< the phase-lead filter of Fujino & Motora eq. 9
  double gamma = 1.0, T_D = 0.0;
};

class Law {
 public:
  virtual ~Law() = default;
  virtual std::string name() const = 0;
  /// The rudder command [rad] for this input.
  virtual double update(const LawInput& in) = 0;
  virtual void reset() = 0;
  virtual std::unique_ptr<Law> clone() const = 0;

  // ---- what the loop's analysis needs of a law (analysis/stability.hpp) ----
  // A law that is a linear part H(s) ahead of a static nonlinear element,
  // x = -H(s) e and delta = element(x), says so here; every other law is
  // refused by the describing-function analysis with its name.
  /// A fresh law that is the element alone: its update() with error = -x
  /// gives the element's output for input x (nullptr: no such split).
  virtual std::unique_ptr<Law> element() const { return nullptr; }
  /// H(j omega) of the split.
  virtual std::complex<double> linear_part(double /*omega*/) const { return 1.0; }
  /// The element's input amplitude below which it gives no helm [rad].
  virtual double element_threshold() const { return 0.0; }
  /// A relay a simulator may switch at the exact crossing; nullopt: none.
  virtual std::optional<RelaySurface> relay_surface() const { return std::nullopt; }
};

/// Relay with hysteresis (Kempf 1932; Fujino & Motora 1970 sec 1): the rudder
/// is +-delta*, switched when the (filtered) heading error crosses +-psi*:
/// at +delta* it goes to -delta* when e_f >= +psi*, at -delta* back to +delta*
/// when e_f <= -psi*. It starts at +delta*. psi* = delta* is Kempf's zigzag,
/// psi* < delta* Fujino's modified zigzag. Optional phase-lead filter on the
/// fed-back heading (Fujino & Motora eq. 9):
///   G_D(s) = gamma (1 + T_D s) / (1 + gamma T_D s),  0 < gamma < 1,
/// realised as e_f = e + (gamma - 1) x,  x' = (e - x) / (gamma T_D), discretised
/// exactly for a held input.
class Hysteresis final : public Law {
 public:
  Hysteresis(double delta_star, double psi_star, double gamma = 1.0, double T_D = 0.0);
  std::string name() const override { return "hysteresis"; }
  double update(const LawInput& in) override;
  void reset() override;
  std::unique_ptr<Law> clone() const override { return std::make_unique<Hysteresis>(*this); }

  double delta_star() const { return delta_star_; }
  double psi_star() const { return psi_star_; }
  bool has_filter() const { return T_D_ > 0.0 && gamma_ != 1.0; }
  double gamma() const { return gamma_; }
  double T_D() const { return T_D_; }
  int sign() const { return sign_; }
  double filtered_error() const { return e_f_; }

  /// The relay alone (no filter); H the phase lead; below psi* no switching.
  std::unique_ptr<Law> element() const override { return std::make_unique<Hysteresis>(delta_star_, psi_star_); }
  std::complex<double> linear_part(double omega) const override;
  double element_threshold() const override { return psi_star_; }
  std::optional<RelaySurface> relay_surface() const override {
    return RelaySurface{delta_star_, psi_star_, has_filter(), gamma_, T_D_};
  }

 private:
  double delta_star_, psi_star_, gamma_, T_D_;
  int sign_ = +1;
  bool first_ = true;
  double x_ = 0.0, e_prev_ = 0.0, e_f_ = 0.0;
};

/// Dead-band law for weather adjustment (Nomoto 1957 appendix, after Motora):
/// no helm while |e_f| <= band, else delta = -gain (e_f - band sign(e_f)),
/// with an optional first-order low-pass ahead of it, e_f' = (e - e_f)/tau.
class Deadband final : public Law {
 public:
  Deadband(double gain, double band, double lowpass_s = 0.0);
  std::string name() const override { return "deadband"; }
  double update(const LawInput& in) override;
  void reset() override;
  std::unique_ptr<Law> clone() const override { return std::make_unique<Deadband>(*this); }
  /// The band alone (no low-pass); H the low-pass 1 / (1 + tau s).
  std::unique_ptr<Law> element() const override { return std::make_unique<Deadband>(gain_, band_); }
  std::complex<double> linear_part(double omega) const override { return 1.0 / std::complex<double>(1.0, tau_ * omega); }
  double element_threshold() const override { return band_; }

 private:
  double gain_, band_, tau_;
  bool first_ = true;
  double e_f_ = 0.0, e_prev_ = 0.0;
};

/// PID course keeping with the derivative on the measured yaw rate:
///   delta = -(kp e + ki integral(e) + kd r)     kp [-], ki [1/s], kd [s]
/// Anti-windup (ArduPilot AC_PID): while the gear reports a limit, the
/// integral may only shrink.
class Pid final : public Law {
 public:
  Pid(double kp, double ki, double kd);
  std::string name() const override { return "pid"; }
  double update(const LawInput& in) override;
  void reset() override { integral_ = 0.0; }
  std::unique_ptr<Law> clone() const override { return std::make_unique<Pid>(*this); }
  double integral() const { return integral_; }
  /// All linear: the element passes x on (a unit proportional law), H is
  /// kp + ki / s + kd s (the yaw rate is the heading's derivative).
  std::unique_ptr<Law> element() const override { return std::make_unique<Pid>(1.0, 0.0, 0.0); }
  std::complex<double> linear_part(double omega) const override {
    const std::complex<double> s(0.0, omega);
    return kp_ + ki_ / s + kd_ * s;
  }

 private:
  double kp_, ki_, kd_;
  double integral_ = 0.0;
};

/// Wraps an angle to (-pi, pi].
double wrap_pi(double a);

/// Exact update of the low-pass x' = (u - x)/tau over dt with u held (tau <= 0: x = u).
double lowpass_step(double x, double u, double dt, double tau);

}  // namespace nomoto
