// nomoto-record: records every LCM channel to a standard LCM log (as lcm-logger
// does) and takes part in the lockstep handshake: it acknowledges each ship tick
// on RECORDER_ACK once that tick's state, command, rudder state and status are
// written, and a ship run with --wait-recorder waits for it. So a recording made
// in lockstep has no gaps however fast the loop runs.
//
//   every channel --> LogFile (lcm-logger format);  complete tick k --> RECORDER_ACK
#include <cstdio>

#include "cli_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto-record: handshake recorder writing the standard LCM log format"};
  nomoto::cli::NodeArgs node;
  nomoto::RecorderNodeOptions o;
  node.add(&app);
  app.add_option("file", o.path, "LCM log file to write")->check(nomoto::cli::output_file())->required();
  app.add_option("--flush", o.flush_s, "flush to disk this often [s]")->check(nomoto::cli::number_in(0, 3600, true))->capture_default_str();
  if (const int rc = nomoto::cli::parse_or_exit(app, argc, argv); rc >= 0) return rc;
  try {
    o.common = node.get();
    nomoto::cli::install_stop_handlers();
    return nomoto::run_recorder_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto-record: error: %s\n", e.what());
    return nomoto::kExitBadInput;
  }
}
