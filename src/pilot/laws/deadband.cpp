// Dead band for weather adjustment (Nomoto 1957 appendix, after Motora),
// with an optional low-pass ahead of it.
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nomoto/core/units.hpp"
#include "nomoto/pilot/law_registry.hpp"
#include "nomoto/pilot/laws.hpp"

namespace nomoto {
namespace {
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

NOMOTO_REGISTER_LAW(deadband, {
    "deadband", "no helm inside a weather band, proportional outside, optional low-pass ahead",
    {{"band", 1.0, "deadband: weather band [deg]"},
     {"gain", 1.0, "deadband: gain outside the band [deg/deg]"},
     {"lowpass", 0.0, "deadband: low-pass time constant ahead of it [s]"}},
    [](const LawParams& p) -> std::unique_ptr<Law> {
      return std::make_unique<Deadband>(p.get("gain"), p.get("band") * kRad, p.get("lowpass"));
    },
    [](const LawParams& p) {
      std::ostringstream o;
      o << "deadband: band " << p.get("band") << " deg, gain " << p.get("gain") << ", low-pass " << p.get("lowpass")
        << " s";
      return o.str();
    }});

}  // namespace nomoto
