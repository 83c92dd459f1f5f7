#include "nomoto/core/units.hpp"
#include "nomoto/pilot/programme.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace nomoto {
namespace {

double next_of(double t, std::initializer_list<double> points) {
  for (double p : points)
    if (p > t) return p;
  return kNoBreakpoint;
}
}  // namespace

StepProgramme::StepProgramme(double delta0, double t1) : delta0_(delta0), t1_(t1) {
  if (!(t1 >= 0.0)) throw std::invalid_argument("step programme: ramp time t1 must be >= 0");
}
double StepProgramme::angle(double t) const {
  if (t <= 0.0) return 0.0;
  if (t >= t1_) return delta0_;
  return delta0_ * t / t1_;
}
double StepProgramme::next_breakpoint(double t) const { return next_of(t, {0.0, t1_}); }

TrapezoidProgramme::TrapezoidProgramme(double delta0, double t1, double t2)
    : delta0_(delta0), t1_(t1), t2_(t2) {
  if (!(t1 > 0.0)) throw std::invalid_argument("trapezoid programme: ramp time t1 must be > 0");
  if (!(t2 >= t1)) throw std::invalid_argument("trapezoid programme: t2 must be >= t1");
}
double TrapezoidProgramme::angle(double t) const {
  auto ramp = [&](double s) { return s <= 0 ? 0.0 : (s >= t1_ ? 1.0 : s / t1_); };
  return delta0_ * (ramp(t) - ramp(t - t2_));
}
double TrapezoidProgramme::next_breakpoint(double t) const {
  return next_of(t, {0.0, t1_, t2_, t2_ + t1_});
}

SineProgramme::SineProgramme(double delta0, double period) : delta0_(delta0) {
  if (!(period > 0.0)) throw std::invalid_argument("sine programme: period must be > 0");
  omega_ = 2.0 * M_PI / period;
}
double SineProgramme::angle(double t) const { return t <= 0.0 ? 0.0 : delta0_ * std::sin(omega_ * t); }
double SineProgramme::peak_rate() const { return std::abs(delta0_) * omega_; }

CosineImpulseProgramme::CosineImpulseProgramme(double delta0, double t1) : delta0_(delta0), t1_(t1) {
  if (!(t1 > 0.0)) throw std::invalid_argument("cosine programme: width t1 must be > 0");
}
double CosineImpulseProgramme::angle(double t) const {
  if (t <= 0.0 || t >= t1_) return 0.0;
  return delta0_ * std::cos(M_PI * (t - 0.5 * t1_) / t1_);
}
double CosineImpulseProgramme::next_breakpoint(double t) const { return next_of(t, {0.0, t1_}); }

void check_programme(const Programme& p, const GearParams& gear) {
  const double deg = kDeg;
  std::ostringstream o;
  if (p.peak_angle() * deg > gear.max_deg * (1 + 1e-9)) {
    o << p.name() << " programme: peak rudder " << p.peak_angle() * deg
      << " deg exceeds the gear's max_deg = " << gear.max_deg << " deg";
    throw std::invalid_argument(o.str());
  }
  if (p.peak_rate() * deg > gear.rate_degps * (1 + 1e-9)) {
    o << p.name() << " programme: peak rudder rate " << p.peak_rate() * deg
      << " deg/s exceeds the gear's rate_degps = " << gear.rate_degps
      << " deg/s (slow the programme or give a faster gear)";
    throw std::invalid_argument(o.str());
  }
}

}  // namespace nomoto
