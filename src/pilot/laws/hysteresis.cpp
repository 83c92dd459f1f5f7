// Relay with hysteresis: Kempf's zigzag and Fujino's modified zigzag, with
// the optional phase-lead filter of Fujino & Motora eq. 9.
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nomoto/core/units.hpp"
#include "nomoto/pilot/law_registry.hpp"
#include "nomoto/pilot/laws.hpp"

namespace nomoto {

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

std::complex<double> Hysteresis::linear_part(double omega) const {
  const std::complex<double> s(0.0, omega);
  return T_D_ > 0 ? gamma_ * (1.0 + T_D_ * s) / (1.0 + gamma_ * T_D_ * s) : std::complex<double>(1.0);
}

NOMOTO_REGISTER_LAW(hysteresis, {
    "hysteresis", "relay +-delta* switched at +-psi* (Kempf zigzag; psi* < delta*: Fujino's modified zigzag)",
    {{"delta", 10.0, "hysteresis: relay rudder delta* [deg]"},
     {"psi", NAN, "hysteresis: switching heading psi* [deg] (default delta*: Kempf's zigzag)"},
     {"gamma", 1.0, "hysteresis: phase-lead gamma in (0,1] (Fujino eq. 9)"},
     {"td", 0.0, "hysteresis: phase-lead T_D [s] (0: no filter)"}},
    [](const LawParams& p) -> std::unique_ptr<Law> {
      const double psi = std::isfinite(p.get("psi")) ? p.get("psi") : p.get("delta");
      return std::make_unique<Hysteresis>(p.get("delta") * kRad, psi * kRad, p.get("gamma"), p.get("td"));
    },
    [](const LawParams& p) {
      const double delta = p.get("delta"), psi = std::isfinite(p.get("psi")) ? p.get("psi") : delta;
      std::ostringstream o;
      o << "hysteresis: delta* = " << delta << " deg, psi* = " << psi << " deg ("
        << (psi == delta ? "Kempf zigzag" : "modified zigzag") << ")";
      if (p.get("td") > 0 && p.get("gamma") != 1.0)
        o << ", phase lead gamma = " << p.get("gamma") << ", T_D = " << p.get("td") << " s";
      return o.str();
    }});

}  // namespace nomoto
