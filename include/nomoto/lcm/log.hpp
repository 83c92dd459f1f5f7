#pragma once
/// Reading LCM logs of a run (written by the stock lcm-logger): conversion to
/// the CSV time series (README, "Data format") and a completeness check (sequence gaps).

#include <string>
#include <vector>

#include "nomoto/lcm/nodes.hpp"
#include "nomoto/model/time_series.hpp"

namespace nomoto {

/// One row per SHIP_STATE tick (repeats dropped): t_s, rudder_cmd_deg (the
/// command answering that tick; the previous one where none did), rudder_deg,
/// heading_deg, yaw_rate_degps, speed_mps. Throws std::runtime_error naming the
/// file when it cannot be read or holds no SHIP_STATE.
TimeSeries read_lcm_log(const std::string& path, const Channels& channels = {});

/// A CSV or an LCM log (recognised by its content), for every analysis verb.
TimeSeries read_series(const std::string& path);
bool is_lcm_log(const std::string& path);

struct StreamGaps {
  std::string channel;
  long long source = 0;
  long messages = 0;
  long long first_seq = 0, last_seq = 0;
  long missing = 0;     ///< sequence numbers never seen
  long repeats = 0;     ///< same seq again (SHIP_STATE REPEATs)
  long undecodable = 0; ///< messages on a known channel that are not its type
};

/// Per channel and publisher instance (a restarted process is a new stream).
std::vector<StreamGaps> log_gaps(const std::string& path, const Channels& channels = {});

}  // namespace nomoto
