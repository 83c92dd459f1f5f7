#pragma once
/// The IMO Standards for Ship Manoeuvrability (resolution MSC.137(76)) from
/// a yaw model: the standard manoeuvres simulated with the model and the
/// ship's gear at the approach speed, each criterion's value against its
/// limit, and, from the estimates' covariance, a 95 % interval of each value
/// and the probability of passing (the same simulations on seeded draws of
/// the parameters).
///
/// What a Nomoto model can and cannot say: the zigzags' overshoots and the
/// initial turning are heading quantities, the model's own; the turning
/// circle's advance and tactical diameter need the track, integrated here
/// from the heading at the approach speed (x' = U cos psi, y' = U sin psi):
/// a yaw model has no drift angle and no speed loss in the turn, so both
/// are estimates (a real ship's drift carries the track outwards, its speed
/// loss tightens the circle); the stopping track reach needs the surge
/// equation and is not assessable.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "nomoto/model/ship.hpp"

namespace nomoto {

/// The criteria's limits (MSC.137(76) 5.3, 5.4; explanatory notes
/// MSC/Circ.1053), L/V in seconds: the 10/10 zigzag's first overshoot
/// 10 deg below L/V = 10 s, 20 deg from 30 s, 5 + (L/V)/2 between; its
/// second 25 deg, 40 deg, 17.5 + 0.75 L/V between.
double imo_first_overshoot_limit_deg(double L_over_V_s);
double imo_second_overshoot_limit_deg(double L_over_V_s);

struct ImoOptions {
  double length_m = 0, speed_mps = 0;  ///< the ship's L and approach speed V
  double turn_rudder_deg = 35;         ///< the turning circle's rudder (the gear's maximum where it is less)
  int draws = 200;                     ///< parameter draws for the intervals (0: none)
  uint32_t seed = 1;
  /// The estimates' covariance, params x params row-major in the ship
  /// model's parameter order (FitResult::covariance); empty: no intervals.
  std::vector<double> covariance;
  /// The criteria to compute, by key (empty: all); the others are listed
  /// as not assessable ("not asked for").
  std::vector<std::string> only;
  /// What is known of the model's own error (FittedModel::model_error_warning:
  /// "" where none is known or it explains its data), a warning on every
  /// criterion; and the envelope of the campaign it was identified from
  /// (NaN: unknown), a warning on each criterion whose manoeuvre goes beyond
  /// it (an extrapolation).
  std::string model_warning;
  double campaign_max_rudder_deg = NAN, campaign_max_yaw_rate_degps = NAN;
};

struct ImoCriterion {
  std::string key;     ///< JSON key, e.g. zigzag_10_10_first_overshoot_deg
  std::string name;    ///< as the table names it
  std::string unit;    ///< "deg" or "L"
  bool assessable = false;
  std::string reason;  ///< why not (when not assessable), or what the value neglects
  double value = NAN, limit = NAN;
  bool pass = false;
  /// From the draws: the 2.5 and 97.5 % points of the value, and the share
  /// of draws that pass (NaN without a covariance).
  double ci_lo = NAN, ci_hi = NAN, p_pass = NAN;
  int draws_used = 0;  ///< draws whose manoeuvre could be assessed
  /// Why the value (and its interval, which is the parameters' alone and
  /// excludes model error) may not hold: the model's error, a manoeuvre
  /// beyond the campaign's rudder angles or yaw rates.
  std::vector<std::string> warnings;
};

/// One of the estimate's manoeuvres as simulated (for plots): time, the
/// ship's heading and the rudder; a turn's track too (x ahead, y to
/// starboard, at the approach speed).
struct ImoManoeuvre {
  std::string name;  ///< "10/10 zigzag", "20/20 zigzag", "10 deg turn", "35 deg turn"
  std::vector<double> t_s, heading_deg, rudder_deg, x_m, y_m;
};

struct ImoResult {
  double L_over_V_s = NAN;
  double turn_rudder_deg = NAN;  ///< the rudder the turning circle used
  std::vector<ImoCriterion> criteria;
  std::string speed_note;        ///< which speed the track used
  int draws = 0;
  std::vector<ImoManoeuvre> manoeuvres;  ///< the estimate's (not the draws')
};

/// Throws std::invalid_argument for a missing length or speed, or a
/// covariance of the wrong size.
ImoResult imo_criteria(const Ship& ship, const ImoOptions& options);

}  // namespace nomoto
