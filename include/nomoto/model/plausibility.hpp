#pragma once
/// Plausibility of a ship's values against real ships': warnings, never
/// refusals (an odd ship may be real). Each warning names the value, the
/// usual range and the likely cause. The ranges: Nomoto 1957 Table I (twelve
/// ships: K' 0.71-1.21, T' 0.53-2.03, K T 0.39-2.4), its Fig. 2 freighter
/// (K' 1.5, T' 2.5) and the literature's spread up to Fujino & Motora 1970's
/// full super tanker (K' 5.8, T' 12.2, K T 71) and fast warships (Froude
/// number 0.5, Nomoto's ship a at 32 kn).

#include <cmath>
#include <string>
#include <vector>

#include "nomoto/model/ship.hpp"

namespace nomoto {

struct PlausibilityInput {
  double K = NAN;  ///< gain [1/s] (first order, or the second order's steady-state K)
  double T = NAN;  ///< time constant [s] (first order, or T1 + T2 - T3)
  double L = NAN;  ///< length [m]
  double U = NAN;  ///< speed [m/s]
  /// How the user gave L and U, for the message ("--length", "length_m").
  std::string length_name = "length_m", speed_name = "speed_mps";
  /// The ship file's own speed [m/s] when U overrides it (NaN: none): an
  /// override equal to it in knots was meant in knots.
  double file_speed = NAN;
  /// Where K and T come from ("the ship file x.toml", "the fit"); a result
  /// (fit, zigzag, diagnosis) gets the recording's likely causes.
  std::string source;
  bool result = false;
};

/// The warnings (without the "warning: " prefix), in order: L, U, then K'
/// and T' where L and U are known and plausible, else K T and T.
std::vector<std::string> plausibility_warnings(const PlausibilityInput& in);

/// The first-order K [1/s] and T [s] of a model's parameters (full names,
/// model.param_names()): nomoto1's K, T; nomoto2's K and T1 + T2 - T3; NaN
/// where the model has no such base.
void first_order_indices(const std::vector<std::string>& names, const std::vector<double>& values, double* K,
                         double* T);

/// A ship's warnings: its first-order K, T, length and speed.
std::vector<std::string> plausibility_warnings(const Ship& ship, const std::string& source,
                                               double file_speed = NAN);

}  // namespace nomoto
