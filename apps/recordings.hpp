#pragma once
// Recordings as the analysis verbs read them (nomoto's own objects, not the
// processes': the check of units and signs is the identification's).
#include <string>
#include <vector>

#include "nomoto/model/time_series.hpp"

namespace nomoto::cli {

/// A recording (CSV or LCM log) as every analysis verb reads it: through
/// read_series, then check_recording_units (a heading in radians, a yaw rate
/// in rad/s or of the wrong sign is refused, naming the file and column).
TimeSeries read_recording(const std::string& path);
/// Several recordings; the same content given twice (the same manoeuvre
/// twice: a held-out file validated against itself) is refused, naming both.
std::vector<TimeSeries> read_recordings(const std::vector<std::string>& paths);

}  // namespace nomoto::cli
