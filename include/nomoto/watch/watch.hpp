#pragma once
/// The watch on a recording, as if live (`nomoto watch`): each sample goes
/// through the Detector in time order; at an alarm the window since the
/// change (the alarming CUSUM's last zero) is fitted with the candidates
/// (the library's own fit, warm-started from the model, one parameter free
/// each) once it holds min_window_s of data, so that the effect is named
/// from the data up to the alarm's time alone; after a named change the
/// watch goes on from the updated model, after an unexplained one it takes
/// a new warm-up. Uses only what a ship measures: heading, yaw rate, the
/// rudder (measured, else commanded), speed; never a disturbance column.

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "nomoto/model/time_series.hpp"
#include "nomoto/watch/detector.hpp"

namespace nomoto {

struct WatchParam {
  std::string block, name;  ///< "rudder_bias", "bias_deg" (as the fit's JSON keys it)
  double value = 0.0, ci95_low = 0.0, ci95_high = 0.0;
};

struct WatchAlarm {
  std::string file;
  double t_s = 0.0;       ///< raised (and named) at
  double detected_s = 0.0;  ///< the test crossed its threshold at
  double began_s = 0.0;   ///< the change's estimated start
  std::string effect;     ///< a candidate's effect, the base model's name for its K, or "unexplained"
  std::vector<WatchParam> params;
  double statistic = 0.0, threshold = 0.0;
  std::string direction;  ///< the test's direction that crossed
};

struct WatchResult {
  std::vector<WatchAlarm> alarms;
  double threshold = 0.0, false_alarms_per_day = 0.0;
  std::vector<double> t_s, statistic;  ///< the statistic at every sample (0 before the warm-up)
};

/// What a candidate's fit on a window says.
struct Naming {
  std::string effect = "unexplained";
  std::vector<WatchParam> params;
  std::string spec;            ///< the updated model (empty: unexplained)
  std::vector<double> values;  ///< its parameters
};

/// Names the change in `window` (the samples since it began) against the
/// model (spec, params): each candidate fitted with its one parameter free,
/// the others held, judged on the fit's cost against the model's own.
/// `floor_se`: per effect, the seaway's standard error of its parameter
/// (Detector::seaway_se), added to the fit's own (in quadrature).
/// `start`: the state at the window's first sample (heading [deg], yaw rate
/// [deg/s], yaw acceleration [deg/s^2]; the filter's, which knows it from
/// the samples before): every fit starts there instead of estimating it,
/// which on a short window would absorb a helm or a gain (NaN: estimated).
Naming name_change(const TimeSeries& window, const std::string& spec, const std::vector<double>& params,
                   const WatchOptions& options, const std::map<std::string, double>& floor_se = {},
                   const std::array<double, 3>& start = {NAN, NAN, NAN});

/// The recording with only what a ship measures (no disturbance columns).
TimeSeries measured_only(const TimeSeries& ts);

/// The watch over one recording from the model (spec, params).
WatchResult watch_series(const TimeSeries& ts, const std::string& spec, const std::vector<double>& params,
                         const WatchOptions& options);

}  // namespace nomoto
