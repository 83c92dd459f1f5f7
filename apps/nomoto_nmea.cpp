// nomoto-nmea: the NMEA 0183 bridge as an LCM process.
//
//   SHIP_STATE --> HDT, THS, ROT, RSA, VHW, RMC, GGA, VTG, ZDA --> UDP, TCP clients, a serial line or a pty
//
// Sentences go out by ship time at their rates (heading and rate of turn at
// the ship's tick by default, the GNSS sentences at 1 Hz); the position is
// dead reckoned from --start. Ends after the ship's last state.
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "cli_common.hpp"
#include "nomoto/io/nmea.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto-nmea: NMEA 0183 bridge; subscribes SHIP_STATE, writes the ship's sentences to marine "
               "equipment (UDP, TCP, a serial line or a pty)"};
  nomoto::cli::NodeArgs node;
  nomoto::NmeaNodeOptions o;
  std::string rates, talkers, start = "0,0", start_utc;
  node.add(&app);
  app.add_option("--udp", o.udp, "HOST:PORT to send each sentence to as a datagram (repeatable; OpenCPN, Signal K)");
  app.add_flag("--broadcast", o.broadcast, "allow a broadcast --udp address");
  app.add_option("--tcp", o.tcp_port, "serve the sentences to TCP clients on this port (10110 by convention)")
      ->check(nomoto::cli::port_number());
  app.add_flag("--pty", o.pty, "write to a new pseudo-terminal (its path is printed: `pty /dev/pts/N`)");
  app.add_option("--serial", o.serial, "write to this serial device (e.g. /dev/ttyUSB0; IEC 61162-1 is RS-422)");
  app.add_option("--baud", o.baud, "the serial line's or pty's rate: 4800 (IEC 61162-1) or 38400 (-2), ...")
      ->capture_default_str();
  app.add_option("--rates", rates,
                 "sentences per second of ship time, NAME=HZ,... (hdt ths rot rsa vhw rmc gga vtg zda; 0: off); "
                 "default hdt, rot, rsa at the tick (at most 10 Hz), vhw, rmc, gga, vtg, zda at 1 Hz");
  app.add_option("--talkers", talkers, "talker ids, heading=HE,rudder=AG,speed=VW,gnss=GP");
  app.add_option("--start", start, "the dead reckoning's start, LAT,LON [deg]")->capture_default_str();
  app.add_option("--command-udp", o.command_port, "take a heading control system's ROR (rudder order) and HTC "
                                                  "(heading to steer) on this UDP port: the bridge commands the rudder "
                                                  "(run without nomoto-pilot)")
      ->check(nomoto::cli::port_number());
  app.add_option("--accept-talker", o.accept_talker, "the commands' talker id (default: the first heard)");
  app.add_option("--max-rudder-deg", o.max_rudder_deg, "the gear's travel [deg]: ROR beyond it is refused")
      ->check(nomoto::cli::number_in(0, 90, true))
      ->capture_default_str();
  app.add_option("--start-utc", start_utc, "UTC of ship time 0 (ISO 8601 or epoch seconds; default 2027-01-01T00:00:00Z)");
  if (const int rc = nomoto::cli::parse_or_exit(app, argc, argv); rc >= 0) return rc;
  try {
    o.common = node.get();
    const double tick = std::min(10.0, 1.0 / o.common.dt);
    o.rates = {{"hdt", tick}, {"rot", tick}, {"rsa", tick}, {"vhw", 1}, {"rmc", 1}, {"gga", 1}, {"vtg", 1}, {"zda", 1}};
    auto pairs = [](const std::string& text, const std::string& flag, auto on) {
      std::stringstream in(text);
      for (std::string item; std::getline(in, item, ',');) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) throw std::invalid_argument(flag + " '" + item + "': expected NAME=VALUE");
        on(item.substr(0, eq), item.substr(eq + 1));
      }
    };
    if (!rates.empty()) {
      o.rates.clear();
      pairs(rates, "--rates", [&](const std::string& k, const std::string& v) {
        if (const std::string e = nomoto::cli::number_error(v, false, &o.rates[k]); !e.empty())
          throw std::invalid_argument("--rates " + k + ": " + e);
      });
    }
    pairs(talkers, "--talkers", [&](const std::string& k, const std::string& v) {
      if (v.size() != 2 || !std::isupper(static_cast<unsigned char>(v[0])) || !std::isupper(static_cast<unsigned char>(v[1])))
        throw std::invalid_argument("--talkers " + k + "=" + v + ": a talker id is two capital letters");
      if (k == "heading") o.talkers.heading = v;
      else if (k == "rudder") o.talkers.rudder = v;
      else if (k == "speed") o.talkers.speed = v;
      else if (k == "gnss") o.talkers.gnss = v;
      else throw std::invalid_argument("--talkers " + k + ": one of heading, rudder, speed, gnss");
    });
    const auto comma = start.find(',');
    if (comma == std::string::npos || !nomoto::cli::number_error(start.substr(0, comma), false, &o.start_lat_deg).empty() ||
        !nomoto::cli::number_error(start.substr(comma + 1), false, &o.start_lon_deg).empty())
      throw std::invalid_argument("--start " + start + ": expected LAT,LON in decimal degrees");
    if (!start_utc.empty() && !nomoto::parse_utc(start_utc, &o.start_utc_s))
      throw std::invalid_argument("--start-utc " + start_utc + ": expected ISO 8601 or epoch seconds");
    nomoto::cli::install_stop_handlers();  // (run_nmea_node checks the options before it opens anything)
    return nomoto::run_nmea_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto-nmea: error: %s\n", e.what());
    return nomoto::kExitBadInput;
  }
}
