#pragma once
/// Course keeping in a seaway (Nomoto 1957, appendix: "auto-piloting in a sea
/// way"): what a closed-loop run cost in heading error and in steering-gear
/// wear. Computed from the ticks of a run, after a settling time.

#include <string>
#include <vector>

#include "nomoto/model/time_series.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace nomoto {

struct KeepMetrics {
  double rms_heading_deg = 0.0;          ///< RMS of the true heading's error from the setpoint
  double max_heading_deg = 0.0;          ///< its largest magnitude
  double rms_rudder_deg = 0.0;           ///< RMS of the rudder angle
  double reversals_per_min = 0.0;        ///< changes of the rudder's direction of motion, per minute
  double rudder_travel_deg_per_h = 0.0;  ///< total rudder travel (sum of |d delta|) per hour: the gear's wear
  double rate_limited_frac = 0.0;        ///< fraction of the time the rudder moved at the gear's full rate
};

/// The metrics of the ticks with t >= skip_s. `heading_deg` is the true
/// heading at each tick (the error is heading - setpoint), `rudder_deg` the
/// rudder angle at each tick; an interval counts as rate-limited when the
/// rudder moved at least 99.9 % of rate_degps x dt in it. Throws
/// std::invalid_argument when fewer than two ticks are left.
KeepMetrics keeping_metrics(const std::vector<double>& t_s, const std::vector<double>& heading_deg,
                            const std::vector<double>& rudder_deg, double setpoint_deg, double rate_degps,
                            double skip_s);

/// The mean of each metric over runs.
/// One run of `nomoto keep`: the closed loop under `law` with options `o`
/// (its setpoint, or where none is given its initial heading, the course kept), measured by keeping_metrics from the
/// true heading and the rudder, after `skip_s`, against the gear's rate.
KeepMetrics keep_run(const Ship& ship, Law& law, const LoopOptions& o, double skip_s);

KeepMetrics mean_metrics(const std::vector<KeepMetrics>& runs);

}  // namespace nomoto
