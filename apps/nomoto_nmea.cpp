// nomoto-nmea: the NMEA 0183 bridge as an LCM process.
//
//   SHIP_STATE --> HDT, THS, ROT, RSA, VHW, RMC, GGA, VTG, ZDA --> UDP, TCP clients, a serial line or a pty
//
// Sentences go out by ship time at their rates (heading and rate of turn at
// the ship's tick by default, the GNSS sentences at 1 Hz); the position is
// dead reckoned from --start. Ends after the ship's last state.
#include <cstdio>

#include "nmea_args.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto-nmea: NMEA 0183 bridge; subscribes SHIP_STATE, writes the ship's sentences to marine "
               "equipment (UDP, TCP, a serial line or a pty)"};
  nomoto::cli::NmeaArgs args;  // (the same options `nomoto run --nmea` parses: nmea_args.hpp)
  args.add(&app);
  if (const int rc = nomoto::cli::parse_or_exit(app, argc, argv); rc >= 0) return rc;
  try {
    const nomoto::NmeaNodeOptions o = args.get();
    nomoto::cli::install_stop_handlers();  // (run_nmea_node checks the options before it opens anything)
    return nomoto::run_nmea_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto-nmea: error: %s\n", e.what());
    return nomoto::kExitBadInput;
  }
}
