#pragma once
// `nomoto run --processes`: starts nomoto-gear, nomoto-pilot, nomoto-ship (and
// lcm-logger with --record), found next to this executable, waits for the
// ship to finish the scenario, stops the others and reports the recording.
#include <functional>
#include <string>
#include <vector>

namespace nomoto::cli {

struct ProcessRun {
  std::vector<std::string> ship_argv, gear_argv, pilot_argv;  // flags for each process
  std::vector<std::string> nmea_argv;  // nomoto-nmea's flags; empty: no bridge
  bool nmea_commands = false;          // the bridge commands the rudder (--command-udp): no nomoto-pilot
  bool nmea_line = false;              // the bridge writes a serial line or pty (--serial, --pty): it drains it before it ends
  std::string lcm_url;
  std::string key_file;      // the rig's key: --key for every process started ("" = an unsigned loop)
  std::string record;        // recording file ("" = none)
  bool record_is_temporary = false;  // made for --csv alone: not reported as a recording
  std::string recorder = "lcm-logger";  // lcm-logger (stock) | nomoto-record (handshake, lockstep)
  bool verbose = true;
  /// Called about every 20 ms while the ship runs, with the wall time since it started [s].
  std::function<void(double)> on_wait;
};

/// Returns the ship's exit code (0 = scenario completed).
int run_processes(const ProcessRun& run);

/// The message for a process `exe` not found in `dir`: it names the one
/// command that builds it (scripts/build EXE in a build tree) or installs it.
std::string missing_process(const std::string& dir, const std::string& exe);

/// Directory of the running executable.
std::string self_dir();

}  // namespace nomoto::cli
