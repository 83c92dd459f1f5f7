#pragma once
/// Kempf's zigzag test analysed by Nomoto 1957 sec 2.4, eqs. (10)-(15).
///
/// The helm of a zigzag is a sequence of trapezoidal steerings: a ramp to
/// +delta0 in t1 from the start of helm (t = 0), then at each reversal t2, t4,
/// t6 a ramp through midships to the other side in 2 t1. For the first-order
/// ship T r' + r = K delta this input is a sum of ramps, and the response is
/// known in closed form:
///   r(t)     = K sum_k c_k [s - T (1 - e^{-s/T})],                 s = t - tau_k > 0
///   theta(t) = K sum_k c_k [s^2/2 - T s + T^2 (1 - e^{-s/T})]
/// (c_k the slope changes of delta at tau_k). Nomoto's equations are these
/// expressions set to the measured values, with the exponentials that have
/// decayed dropped; here every term is kept, so each line is exact for a
/// first-order ship (docs/paper-corrections.md):
///   (10)/(11) r(t_e) = 0 at the extreme times      -> T
///   (12)/(13) theta(t_e) = theta_e                -> K
///   (14)      theta(t_o) = 0 at the zero crossings -> T
///   (15)      theta(t_2k) = theta_2k at reversals   -> K
/// (10)/(12) hold when t_e >= t2 + 2 t1, (11)/(13) otherwise; the formula above
/// covers both and the lines are labelled by the branch the data are on. The
/// root of each T line nearest Nomoto's first guess T ~ t_e - t2 is taken.
/// Residual helm (sec 2.4): Nomoto's hidden turning, a constant rate, is the
/// ship's answer K b to a rudder offset b (the ship responds to delta + b).
/// b is read from every full cycle of the measured helm (reversal j to j + 2),
/// where the first-order equation integrates to
///   T (r_end - r_start) + (theta_end - theta_start) = K (integral of delta + b dt),
/// and the lines are solved again with b in the response to the measured
/// events; the two are iterated (docs/paper-corrections.md). Exact for a
/// first-order ship with either sign of helm.

#include <cmath>
#include <string>
#include <vector>

#include "nomoto/model/time_series.hpp"

namespace nomoto {

struct ZigzagLine {
  std::string eq;     ///< "10.1", "12.2", "14.1", "15.3", ...
  double T = NAN;     ///< [s] for the T lines
  double K = NAN;     ///< [1/s] for the K lines
};

struct ZigzagTimes {
  double t1 = NAN;                         ///< helm time to delta0 (start of reversal to midships) [s]
  std::vector<double> reversals;           ///< t2, t4, t6, ... from the start of helm [s]
  std::vector<double> extremes_t, extremes_deg;  ///< t_e, t'_e, ... and theta_e, ... (signed)
  std::vector<double> zeros_t;             ///< t_o, t'_o, ...
  std::vector<double> at_reversal_deg;     ///< theta_2, theta_4, ... (signed)
};

struct ZigzagResult {
  double delta0_deg = NAN, psi_star_deg = NAN;
  /// The helm's centre, halfway between its two plateaus (0 where they are
  /// symmetric about the rudder's zero); delta0 is read about it.
  double rudder_center_deg = 0.0;
  bool modified = false;          ///< psi* < delta*: Fujino's modified zigzag (K*, T*)
  double start_s = NAN;           ///< start of helm in the file's time [s]
  double heading0_deg = NAN;      ///< initial course
  ZigzagTimes times;
  std::vector<ZigzagLine> lines;  ///< uncorrected
  double K_te = NAN, T_te = NAN;  ///< from the extreme-time lines (10/11, 12/13)
  double K_mean = NAN, T_mean = NAN;  ///< over every line
  std::vector<double> overshoots_deg, overshoot_times_s;  ///< IMO: |theta_e| - psi*, t_e - t_(reversal)
  double residual_rate_degps = NAN;  ///< hidden turning rate K b (signed: + to starboard)
  double residual_helm_deg = NAN;    ///< the residual helm b itself (the ship answers delta + b)
  bool residual_detected = false;
  /// Non-empty where the correction changes K's sign or T by more than 2x:
  /// the uncorrected and corrected values in words.
  std::string correction_warning;
  double K_corrected = NAN, T_corrected = NAN;
  std::vector<ZigzagLine> corrected_lines;
  double K = NAN, T = NAN;        ///< recommended: from t_e, corrected for residual helm if detected
  std::string report() const;
};

/// Analyses a recorded zigzag (needs rudder_deg, or rudder_cmd_deg with a
/// stated t1). Throws std::invalid_argument naming the file when the manoeuvre
/// cannot be found (fewer than two reversals, no rudder).
ZigzagResult analyse_zigzag(const TimeSeries& ts);

/// What a relay run did, read off its heading and the relay's switch times:
/// the extreme heading after each switch (the zigzag's overshoots, |extreme|
/// less psi*) and the period of the last full cycle.
struct RelayRunSummary {
  std::vector<double> extreme_t_s, extreme_deg, overshoot_deg;  ///< extreme_deg from heading0, signed
  double period_s = NAN;
};
RelayRunSummary summarize_relay_run(const TimeSeries& ts, const std::vector<double>& switch_times_s,
                                    double psi_star_deg, double heading0_deg);

/// The closed-form first-order response to a zigzag helm (for tests and the
/// analysis): helm start at 0, ramps of t1, reversals at `reversals`.
void zigzag_response(double K, double T, double delta0, double t1, const std::vector<double>& reversals,
                     double t, double* r, double* theta);

}  // namespace nomoto
