#pragma once
/// Open-loop helm programmes (Nomoto 1957 sec 1.3, 2.2, 2.3): the rudder angle
/// as a function of time [rad], t from the start of helm.
///   step:       ramp at the gear's rate to delta0 (in t1), then held
///   trapezoid:  ramp to delta0 in t1, hold up to t2, back to 0 at the same rate
///               (theta(inf) = K delta0 t2, the integral character)
///   sine:       delta0 sin(2 pi t / period)    (delta0 the peak)
///   cosine:     delta0 cos(pi (t - t1/2) / t1) for 0 <= t <= t1, else 0 (eq. 7)

#include <cmath>
#include <memory>
#include <string>

#include "nomoto/gear/gear_params.hpp"
#include "nomoto/gear/rudder_source.hpp"

namespace nomoto {

class Programme : public RudderSource {
 public:
  virtual std::string name() const = 0;
  /// The helm order at t [rad] (the plateau of a ramp, the rudder of a sine).
  virtual double command(double t) const = 0;
  virtual double peak_angle() const = 0;  ///< [rad]
  virtual double peak_rate() const = 0;   ///< [rad/s]
};

class StepProgramme final : public Programme {
 public:
  StepProgramme(double delta0, double t1);
  std::string name() const override { return "step"; }
  double angle(double t) const override;
  double next_breakpoint(double t) const override;
  double command(double t) const override { return t >= 0 ? delta0_ : 0.0; }
  double peak_angle() const override { return std::abs(delta0_); }
  double peak_rate() const override { return delta0_ == 0.0 ? 0.0 : (t1_ > 0 ? std::abs(delta0_) / t1_ : 1e300); }

 private:
  double delta0_, t1_;
};

class TrapezoidProgramme final : public Programme {
 public:
  TrapezoidProgramme(double delta0, double t1, double t2);
  std::string name() const override { return "trapezoid"; }
  double angle(double t) const override;
  double next_breakpoint(double t) const override;
  double command(double t) const override { return (t >= 0 && t < t2_) ? delta0_ : 0.0; }
  double peak_angle() const override { return std::abs(delta0_); }
  double peak_rate() const override { return std::abs(delta0_) / t1_; }

 private:
  double delta0_, t1_, t2_;
};

class SineProgramme final : public Programme {
 public:
  SineProgramme(double delta0, double period);
  std::string name() const override { return "sine"; }
  double angle(double t) const override;
  double next_breakpoint(double /*t*/) const override { return kNoBreakpoint; }
  double command(double t) const override { return angle(t); }
  double peak_angle() const override { return std::abs(delta0_); }
  double peak_rate() const override;

 private:
  double delta0_, omega_;
};

class CosineImpulseProgramme final : public Programme {
 public:
  CosineImpulseProgramme(double delta0, double t1);
  std::string name() const override { return "cosine"; }
  double angle(double t) const override;
  double next_breakpoint(double t) const override;
  double command(double t) const override { return angle(t); }
  double peak_angle() const override { return std::abs(delta0_); }
  double peak_rate() const override { return std::abs(delta0_) * M_PI / t1_; }

 private:
  double delta0_, t1_;
};

/// Throws std::invalid_argument if the programme asks more angle or rate
/// than the gear has (naming both).
void check_programme(const Programme& p, const GearParams& gear);

}  // namespace nomoto
