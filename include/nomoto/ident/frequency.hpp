#pragma once
/// Frequency-response routes to K, T1, T2, T3 (Nomoto 1957 sec 2.2-2.3;
/// Fujino & Motora 1970 sec 2) and the describing function of the relay
/// with hysteresis (Fujino & Motora eqs. 3-6, 14-15).
///
/// H(jw) = r/delta = K (1 + jw T3) / ((1 + jw T1)(1 + jw T2)), G(jw) = H(jw)/(jw)
/// = psi/delta; gain |H| in 1/s, w in rad/s.

#include <complex>
#include <string>
#include <vector>

#include "nomoto/core/units.hpp"
#include "nomoto/model/time_series.hpp"
#include "nomoto/model/responses.hpp"

namespace nomoto {

struct FrequencyPoint {
  double omega = 0;              ///< [rad/s]
  std::complex<double> H;        ///< r/delta [1/s]
  std::string source;            ///< sine | impulse | limit_cycle
  std::string file;
  double gain() const { return std::abs(H); }
  double phase_deg() const { return rad_to_deg(std::arg(H)); }
};

/// The steady harmonic response of a record with a periodic rudder (sinusoidal
/// steering, Nomoto 2.2, or the limit cycle of a (modified) zigzag, Fujino 2.1):
/// fundamental harmonics of rudder and heading over the last whole periods,
/// |H| = w |G|, arg H = arg G + pi/2 (Fujino eq. 8). The source is "sine" or
/// "limit_cycle" by the shape of the rudder. Throws std::invalid_argument
/// naming the file when fewer than two periods are found.
FrequencyPoint harmonic_response(const TimeSeries& ts, int periods = 0);

/// Cosine-impulse transient (Nomoto 2.3, eqs. 7-9): the Fourier integral of the
/// measured yaw rate to t_b (where the decay has become a single exponential,
/// found from the log-linear asymptote) plus the exponential tail in closed
/// form, divided by the Fourier transform of the measured rudder; at `omegas`
/// (default: 8 frequencies spread up to ~1/t1).
std::vector<FrequencyPoint> impulse_response(const TimeSeries& ts, std::vector<double> omegas = {});

enum class FrequencyRoute { kAuto, kHarmonic, kImpulse };

/// kImpulse when the helm is active (|delta| > 1 % of its peak) for less than a
/// fifth of the record, else kHarmonic (a sine or a limit cycle).
FrequencyRoute detect_route(const TimeSeries& ts);

/// The frequency-response points of one record by the given route (kAuto:
/// detect_route): one harmonic point, or the impulse's points.
std::vector<FrequencyPoint> frequency_points(const TimeSeries& ts, FrequencyRoute route = FrequencyRoute::kAuto);

/// K, T1, T2, T3 by least squares on the complex points (gain and phase:
/// a gain alone cannot tell a stable ship from an unstable one): a linear
/// start (Levy) refined by Gauss-Newton on the relative complex error.
Indices fit_transfer_function(const std::vector<FrequencyPoint>& points);

/// Relay with hysteresis +-delta* switched at +-psi*: N(A) = (4 delta*/(pi A)) e^{-j asin(psi*/A)}.
std::complex<double> relay_describing_function(double A, double psi_star, double delta_star);

struct DfRoot {
  double amplitude = 0;  ///< heading amplitude A [rad]
  double omega = 0;      ///< [rad/s]
  bool stable = false;   ///< Loeb's criterion
};

/// Every solution of 1 + N(A) G(jw; A) = 0 for the model with the cubic term
/// replaced by its describing function (1 -> 1 + 3/4 p w^2 A^2; Fujino eq. 14).
std::vector<DfRoot> describing_function_roots(const Indices& ix, double p, double psi_star, double delta_star);

/// For a course-unstable ship, the largest psi*/delta* with a limit cycle
/// (4/pi times the depth of the minimum of Im G); +inf for a stable ship.
double critical_ratio(const Indices& ix);

}  // namespace nomoto
