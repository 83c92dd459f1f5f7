#pragma once
/// The CSV form of a TimeSeries: a header row, columns by name in any order.

#include <string>

#include "nomoto/model/time_series.hpp"

namespace nomoto {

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
