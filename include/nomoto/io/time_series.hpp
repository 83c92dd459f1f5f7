#pragma once
/// A manoeuvre time series with the CSV columns of DESIGN.md, degrees at the edge.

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
  std::string source;                  ///< file it came from, if any

  size_t size() const { return t_s.size(); }
  bool has_rudder() const { return !rudder_deg.empty(); }
  bool has_rudder_cmd() const { return !rudder_cmd_deg.empty(); }
  bool has_yaw_rate() const { return !yaw_rate_degps.empty(); }
  bool has_speed() const { return !speed_mps.empty(); }
};

/// Writes the CSV (header t_s, rudder_cmd_deg, rudder_deg, heading_deg,
/// yaw_rate_degps[, speed_mps]; absent columns are left out), 6 decimals.
void write_csv(const TimeSeries& ts, const std::string& path);
std::string to_csv(const TimeSeries& ts);

/// Reads a CSV by column names (any order, unknown columns ignored). Requires
/// t_s and heading_deg. Throws std::runtime_error naming the file, the line and
/// the column of a bad value, a missing column, or non-increasing time.
TimeSeries read_csv(const std::string& path);
TimeSeries parse_csv(const std::string& text, const std::string& source);

}  // namespace nomoto
