#pragma once
/// Disturbances of a ship in a seaway, each expressed as an equivalent rudder
/// angle added to delta (a yaw moment divided by the rudder's effectiveness:
/// K (delta + d) drives the yaw equation), and the noise of the heading and
/// yaw-rate sensors. Nomoto 1957's appendix: "auto-piloting in a sea way".
///
/// - waves: a narrow-band process with the spectrum of the second-order wave
///   filter h(s) = K_w s / (s^2 + 2 zeta omega s + omega^2) (the linear wave
///   model of marine guidance, peak of its spectrum exactly at the encounter
///   frequency omega, no mean), scaled to the RMS asked;
/// - wind or current: a steady angle plus gusts with the spectrum of a
///   first-order Gauss-Markov process of the RMS and time constant asked;
/// - sensor noise: white, per control tick, on the measured heading and yaw rate.
///
/// Waves and gusts are each a sum of 128 sinusoids of equal amplitude, at
/// frequencies drawn one in each slice of equal energy of the spectrum (up
/// to 10 omega for the waves, 50 / tau for the gusts, 98.7 % of the
/// variance; the amplitudes give the whole RMS asked), with seeded phases:
/// as ship simulators commonly draw a sea. Such a path is smooth, so that
/// the ship's right-hand side has no kink for the integrator to stop at. It
/// is drawn on a grid of h (each component's phasor rotated a step at a
/// time) and read as the cubic Hermite interpolant of the values and slopes
/// there. Seeded: the same SeaState gives the same sample path, whatever the
/// duration asked and whichever order the integrator evaluates times in (the
/// path is drawn forward from t = 0 as far as it is read).

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace nomoto {

struct SeaState {
  double wave_rms_deg = 0.0;       ///< RMS of the wave-induced equivalent rudder [deg]
  double wave_omega_radps = 0.6;   ///< peak (encounter) frequency [rad/s]
  double wave_zeta = 0.1;          ///< damping ratio of the wave filter (narrow band: small)
  double steady_deg = 0.0;         ///< steady wind / current [deg of rudder]
  double gust_rms_deg = 0.0;       ///< gusts: RMS [deg]
  double gust_tau_s = 30.0;        ///< gusts: time constant [s]
  double heading_noise_deg = 0.0;  ///< sensor noise (what the autopilot sees), RMS [deg]
  double yaw_rate_noise_degps = 0.0;  ///< RMS [deg/s]
  uint64_t seed = 1;

  bool moves() const { return wave_rms_deg > 0.0 || steady_deg != 0.0 || gust_rms_deg > 0.0; }
  bool noisy() const { return heading_noise_deg > 0.0 || yaw_rate_noise_degps > 0.0; }
  bool any() const { return moves() || noisy(); }
  /// "" or what is out of range, naming the field.
  std::string check() const;
  /// One line, e.g. "waves 2 deg RMS at 0.6 rad/s (zeta 0.1), seed 1".
  std::string describe() const;
};

/// Applies "key=value,key=value" to the fields of one group: "sea" (rms_deg,
/// omega, zeta, seed), "wind" (steady_deg, gust_rms_deg, gust_tau_s) or
/// "sensor_noise" (heading_deg, yaw_rate_degps). Throws std::invalid_argument
/// naming the option, the key and the keys allowed.
void apply_sea_spec(SeaState& s, const std::string& group, const std::string& spec);
/// One field of a group by its key (a ship file's `[sea] rms_deg = 2`), checked the same way.
void set_sea_field(SeaState& s, const std::string& group, const std::string& key, double value);

/// The sample path of a SeaState. All angles in radians.
class Disturbance {
 public:
  /// h: the grid of the waves' and gusts' Hermite interpolant [s].
  explicit Disturbance(const SeaState& s, double h = 0.1);
  double total(double t) const { return wave(t) + wind(t); }
  double wave(double t) const;
  double wind(double t) const;  ///< steady + gusts
  /// The sensor noise of the measurement at control tick k [rad], [rad/s].
  double heading_noise(long k) const;
  double yaw_rate_noise(long k) const;
  const SeaState& sea() const { return sea_; }
  double grid_s() const { return h_; }

 private:
  struct Stream;
  struct Harmonics;
  SeaState sea_;
  double h_;
  std::shared_ptr<Harmonics> wave_, gust_;
  std::shared_ptr<Stream> hnoise_, rnoise_;
};

}  // namespace nomoto
