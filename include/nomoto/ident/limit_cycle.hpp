#pragma once
/// The self-excited cycle of a (psi*, delta*) zigzag as the simulation finds
/// it, beside the describing function's prediction (frequency.hpp), and the
/// K*, T* of modified zigzags against psi*/delta* (Fujino & Motora 1970
/// sec 2.1-2.2, Figs. 5-6). The relay switches at the exact crossing
/// (CVODES root-finding).

#include <string>
#include <vector>

#include "nomoto/model/responses.hpp"
#include "nomoto/model/ship.hpp"

namespace nomoto {

/// K, T1, T2, T3 of a ship (T1 = T, T2 = T3 = 0 for nomoto1) and its cubic p [s^2].
Indices ship_indices(const Ship& ship, double* p = nullptr);

struct SimulatedCycle {
  bool found = false;      ///< at least three full cycles of switching
  size_t switches = 0;
  double amplitude_rad = NAN;  ///< heading amplitude (half the peak to peak) over the last two cycles
  double omega = NAN;          ///< [rad/s]
  double K_star = NAN, T_star = NAN;  ///< its zigzag analysis (NaN if it fails)
  std::string error;       ///< the solver's message if the ship diverged
};

/// Runs the relay on the ship from a straight course for `duration_s`.
SimulatedCycle simulate_limit_cycle(const Ship& ship, double psi_star, double delta_star, double duration_s);

struct KStarPoint {
  double ratio = NAN;               ///< psi*/delta*
  double K_star = NAN, T_star = NAN;
  std::string error;                ///< why the analysis failed, if it did
};

/// K*, T* for each psi*/delta* (delta* in rad), each from a run of `duration_s`.
std::vector<KStarPoint> kstar_curve(const Ship& ship, const std::vector<double>& ratios, double delta_star,
                                    double duration_s = 3000.0);

}  // namespace nomoto
