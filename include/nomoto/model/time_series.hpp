#pragma once
/// A manoeuvre time series: one row per sample, the columns of the CSV
/// contract (docs/architecture.md, "Files"), degrees at the edge. A plain data
/// type shared by the simulator, the identification and the readers in io/.

#include <string>
#include <vector>

namespace nomoto {

struct TimeSeries {
  std::vector<double> t_s;
  std::vector<double> rudder_cmd_deg;  ///< empty when not recorded
  std::vector<double> rudder_deg;      ///< empty when not recorded
  std::vector<double> heading_deg;
  std::vector<double> yaw_rate_degps;  ///< empty when not recorded
  std::vector<double> speed_mps;       ///< empty when not recorded
  /// A simulated seaway's equivalent rudder angle (added to delta in the
  /// ship's equation), total and parts; empty when calm or not recorded.
  std::vector<double> disturbance_deg, disturbance_wave_deg, disturbance_wind_deg;
  std::string source;                  ///< file it came from, if any

  size_t size() const { return t_s.size(); }
  bool has_rudder() const { return !rudder_deg.empty(); }
  bool has_rudder_cmd() const { return !rudder_cmd_deg.empty(); }
  bool has_yaw_rate() const { return !yaw_rate_degps.empty(); }
  bool has_speed() const { return !speed_mps.empty(); }
  bool has_disturbance() const {
    return !disturbance_deg.empty() && disturbance_wave_deg.size() == disturbance_deg.size() &&
           disturbance_wind_deg.size() == disturbance_deg.size();
  }
};

}  // namespace nomoto
