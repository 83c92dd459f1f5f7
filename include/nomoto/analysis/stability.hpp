#pragma once
/// Describing-function stability of a ship's closed loop with a nonlinear
/// autopilot and steering gear (Nomoto 1957 appendix; the generalised Nyquist
/// criterion of Kochenburger, Loeb's stability test of a predicted cycle).
///
/// The loop is split into a nonlinear chain and a linear part:
///
///   x --> law element --> clamp to the gear's travel --> backlash --> rate limit --> delta
///   delta --> gear lag, control-tick hold, sensor delay --> ship G(s) = psi/delta --> psi --> -H(s) --> x
///
/// with the law's linear part H(s) and its element from the law itself
/// (Law::linear_part, Law::element: every law that splits so, a plugin's
/// too): the phase-lead filter G_D(s) of a relay (Fujino eq. 9), the
/// low-pass 1/(1 + tau s) of a dead band, kp + ki/s + kd s of a PID (whose
/// element is the identity); a relay with hysteresis (+-delta*, psi*), a
/// dead band (gain, band). The gear's
/// saturation, backlash (SteeringGear's dead zone: no motion while
/// |cmd - delta| <= it) and rate limit make the chain's describing function
/// N(A, omega) depend on the frequency as well as on the amplitude A of x
/// (a rate limit does; the static elements do not). N is computed by
/// simulating the chain on x = A sin(omega t) to its periodic state and
/// taking the fundamental; checked against the closed forms of each element.
///
/// A self-excited oscillation is a solution (A, omega) of the harmonic
/// balance 1 + N(A, omega) L(j omega) = 0, i.e. L(j omega) = -1/N(A, omega):
/// where the Nyquist curve of L crosses the -1/N locus. It is stable when a
/// small growth of A moves the balance to the damped side (Loeb).
/// The ship is its linear model (a cubic yaw term is not in L: said in `notes`).

#include <cmath>
#include <complex>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nomoto/core/units.hpp"
#include "nomoto/model/responses.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/pilot/laws.hpp"

namespace nomoto {

struct NonlinearLoop {
  /// The law: its element() is the chain's nonlinearity, its linear_part()
  /// H(s), its element_threshold() the smallest input that helms.
  std::shared_ptr<const Law> law;
  // gear
  double max_rad = deg_to_rad(35.0), rate_radps = INFINITY, backlash_rad = 0.0, lag_s = 0.0;
  // the loop
  double dt = 0.1;              ///< control period: a hold of dt/2 delay
  double sensor_delay_s = 0.0;
  Indices ship;                 ///< K, T1, T2 (0 for nomoto1), T3
};

/// `loop` with `law` (std::invalid_argument naming it where the law does
/// not split into a linear part and an element: Law::element is null).
NonlinearLoop with_law(NonlinearLoop loop, const Law& law);

/// The loop of `ship` with its gear (effective_gear: travel, rate, backlash,
/// lag), its sensor delay and the control period `dt`; the law is the
/// caller's (with_law). `p`: the ship's cubic coefficient, which the linear part
/// leaves out (0 if none). One home for `stability` and `limit-cycle`.
NonlinearLoop loop_of_ship(const Ship& ship, double dt, double* p = nullptr);

/// The input amplitude below which the law's element gives nothing: a relay's
/// psi*, a dead band's band, 0 for a PID [rad].
double chain_threshold(const NonlinearLoop& loop);
/// The frequencies searched for cycles (and plotted) [rad/s]: from 1e-3 to
/// the lower of 20 and 0.9 x the control tick's Nyquist frequency pi / dt.
struct FrequencyRange {
  double lo, hi;
};
FrequencyRange frequency_range(const NonlinearLoop& loop);

/// The law's linear part H(j omega) alone (x = -H psi).
std::complex<double> law_linear_part(const NonlinearLoop& loop, double omega);
/// L(j omega): everything linear from delta round to x, so that x = -L delta.
std::complex<double> loop_linear_part(const NonlinearLoop& loop, double omega);
/// The nonlinear chain's describing function for x = A sin(omega t).
std::complex<double> chain_describing_function(const NonlinearLoop& loop, double A, double omega);

struct PredictedCycle {
  double x_amplitude = 0.0;    ///< at the nonlinear chain's input [rad]
  double amplitude_rad = 0.0;  ///< of the heading: x_amplitude / |H| [rad]
  double omega = 0.0;          ///< [rad/s]
  double period_s = 0.0;
  bool stable = false;
};

/// Every harmonic-balance solution, in order of amplitude.
std::vector<PredictedCycle> predict_cycles(const NonlinearLoop& loop);

/// The heading's oscillation in the time domain: the closed loop run in calm
/// water from `offset_deg` off a course of 0 for `duration_s`, measured over
/// its last 40 %: half the peak to peak, and the period from the crossings of
/// its mean (NaN with fewer than three: no periodic oscillation).
struct SimulatedOscillation {
  double amplitude_deg = 0.0;
  double period_s = NAN;
};
SimulatedOscillation simulate_oscillation(const Ship& ship, Law& law, double dt, double offset_deg, double duration_s);
/// Where the simulation beside a prediction starts and how long it runs
/// (`stability`, `tune`): 1.2 x the smallest stable cycle's heading
/// amplitude (inside its basin, above any threshold below it), else 10 deg;
/// 20 of the longest predicted periods, at least 3,000 s.
struct SimulationPlan {
  double smallest_stable_deg = 0;  ///< 0: no stable cycle predicted
  double offset_deg = 10, duration_s = 3000;
};
SimulationPlan simulation_plan(const std::vector<PredictedCycle>& cycles);
/// The prediction against the simulation of the same loop. The describing
/// function keeps the fundamental only, so it is an approximation: for these
/// loops (the ship a low-pass well above the cycle's frequency) within about
/// 25 % in amplitude and 20 % in period. Beyond that, or a cycle where the
/// simulation settles, or no cycle where it oscillates, they disagree and
/// `reason` says how.
struct Agreement {
  bool agrees = true;
  std::string reason;
};
Agreement judge_prediction(const std::vector<PredictedCycle>& cycles, const SimulatedOscillation& sim);

/// The whole analysis of `nomoto stability`, in calm water: the loop of the
/// ship (its linear model: a cubic yaw term is noted and left out) under the
/// law, the cycles the describing function predicts, the simulation beside
/// them (from offset_deg off the course for duration_s; NaN: the plan's; with
/// neither a prediction nor an oscillation from the plan's offset, once more
/// from 1.5 x the chain's threshold, since a cycle may live near the course),
/// and the prediction judged against it. Throws std::invalid_argument for a
/// law that does not split into an element and a linear part.
struct StabilityReport {
  NonlinearLoop loop;
  std::vector<PredictedCycle> cycles;
  /// Each simulation run, in order: its offset [deg] and what it gave.
  std::vector<std::pair<double, SimulatedOscillation>> runs;
  SimulatedOscillation simulated;  ///< the one judged
  double simulated_offset_deg = NAN, duration_s = NAN;
  Agreement agreement;
  std::vector<std::string> notes;
};
StabilityReport analyse_stability(Ship ship, const Law& law, double dt, double offset_deg = NAN,
                                  double duration_s = NAN);

/// The measurement alone, of a heading series [deg] at times t [s].
SimulatedOscillation measure_oscillation(const std::vector<double>& t, const std::vector<double>& psi_deg);

}  // namespace nomoto
