#include "nomoto/pilot/law_spec.hpp"

#include <sstream>
#include <stdexcept>

namespace nomoto {

std::unique_ptr<Law> LawSpec::make() const {
  const double rad = M_PI / 180.0;
  if (law == "hysteresis") return std::make_unique<Hysteresis>(delta_deg * rad, psi_star_deg() * rad, gamma, td_s);
  if (law == "pid") return std::make_unique<Pid>(kp, ki, kd);
  if (law == "deadband") return std::make_unique<Deadband>(gain, band_deg * rad, lowpass_s);
  throw std::invalid_argument("unknown law '" + law + "'; known: hysteresis, deadband, pid");
}

std::string LawSpec::describe() const {
  std::ostringstream o;
  if (law == "hysteresis") {
    o << "hysteresis: delta* = " << delta_deg << " deg, psi* = " << psi_star_deg() << " deg ("
      << (psi_star_deg() == delta_deg ? "Kempf zigzag" : "modified zigzag") << ")";
    if (td_s > 0 && gamma != 1.0) o << ", phase lead gamma = " << gamma << ", T_D = " << td_s << " s";
  } else if (law == "pid") {
    o << "pid: kp = " << kp << ", ki = " << ki << " 1/s, kd = " << kd << " s";
  } else {
    o << "deadband: band " << band_deg << " deg, gain " << gain << ", low-pass " << lowpass_s << " s";
  }
  return o.str();
}

}  // namespace nomoto
