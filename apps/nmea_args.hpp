#pragma once
// nomoto-nmea's command line, built in one place: the bridge parses its argv
// with it, and `nomoto run --processes --nmea 'FLAGS'` parses the flags it
// will hand the bridge with it before anything starts (so that every
// spelling, --command-udp=P or --command-udp P or a --config file, means
// the same to both).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "nomoto/lcm/nodes.hpp"

namespace nomoto::cli {

struct NmeaArgs {
  NodeArgs node;
  NmeaNodeOptions o;
  std::string rates, talkers, start = "0,0", start_utc;
  CLI::Option* max_rudder = nullptr;  ///< --max-rudder-deg (its count: given or not)
  /// Adds every option of nomoto-nmea to `app`.
  void add(CLI::App* app);
  /// The options parsed; throws std::invalid_argument naming the option.
  NmeaNodeOptions get();
};

/// The bridge's options from the flags `args` (as nomoto-nmea gets them, the
/// program's name not included), checked as the bridge checks them
/// (check_nmea_options). Throws CLI::ValidationError naming `option` (e.g.
/// "--nmea") and what is wrong. `max_rudder_given` (may be null): whether
/// the flags name --max-rudder-deg (else a run gives the ship's gear travel).
NmeaNodeOptions parse_nmea_flags(const std::vector<std::string>& args, const std::string& option,
                                 bool* max_rudder_given = nullptr);

}  // namespace nomoto::cli
