#pragma once
/// A manoeuvre time series: one row per sample, the columns of the CSV
/// contract (docs/architecture.md, "Files"), degrees at the edge. A plain data
/// type shared by the simulator, the identification and the readers in io/.

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace nomoto {

struct TimeSeries {
  std::vector<double> t_s;
  /// Empty when not recorded; NaN at a tick whose command the recording
  /// lost (an empty CSV cell: a converted LCM log never invents one).
  std::vector<double> rudder_cmd_deg;
  std::vector<double> rudder_deg;      ///< empty when not recorded
  std::vector<double> heading_deg;
  std::vector<double> yaw_rate_degps;  ///< empty when not recorded
  std::vector<double> speed_mps;       ///< empty when not recorded
  /// A simulated seaway's equivalent rudder angle (added to delta in the
  /// ship's equation), total and parts; empty when calm or not recorded.
  std::vector<double> disturbance_deg, disturbance_wave_deg, disturbance_wind_deg;
  std::string source;                  ///< file it came from, if any
  /// What the reader made of the file that a user should know: a separator
  /// or decimal comma it detected, columns it did not read (and the known
  /// name each is a near miss of), a column another stands in for. One line
  /// each, without the file's name.
  std::vector<std::string> notes;

  size_t size() const { return t_s.size(); }
  bool has_rudder() const { return !rudder_deg.empty(); }
  bool has_rudder_cmd() const { return !rudder_cmd_deg.empty(); }
  /// Rows whose command was not recorded (NaN: an empty cell).
  size_t rudder_cmd_missing() const {
    return static_cast<size_t>(std::count_if(rudder_cmd_deg.begin(), rudder_cmd_deg.end(), [](double v) { return v != v; }));
  }
  /// The command is recorded at every row: an analysis may use it.
  bool rudder_cmd_complete() const { return has_rudder_cmd() && rudder_cmd_missing() == 0; }
  bool has_yaw_rate() const { return !yaw_rate_degps.empty(); }
  bool has_speed() const { return !speed_mps.empty(); }
  bool has_disturbance() const {
    return !disturbance_deg.empty() && disturbance_wave_deg.size() == disturbance_deg.size() &&
           disturbance_wind_deg.size() == disturbance_deg.size();
  }
  /// The approach speed U0: the mean measured speed of the first 10 s (NaN
  /// without speed).
  double approach_speed_mps() const {
    if (!has_speed() || t_s.empty()) return std::numeric_limits<double>::quiet_NaN();
    double s = 0;
    int n = 0;
    for (size_t i = 0; i < size() && t_s[i] - t_s[0] <= 10.0; ++i, ++n) s += speed_mps[i];
    return s / std::max(n, 1);
  }
};

}  // namespace nomoto
