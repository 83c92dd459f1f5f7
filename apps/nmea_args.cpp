// nomoto-nmea's command line (nmea_args.hpp).
#include "nmea_args.hpp"
#include "numbers.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "nomoto/io/nmea.hpp"

namespace nomoto::cli {

namespace {

/// A CLI11 check: the text is an IPv4 address, or (with `port`) ADDR:PORT.
CLI::Validator ipv4(bool port) {
  return CLI::Validator(
      [port](std::string& s) -> std::string {
        std::string host = s;
        if (port && s.find(':') != std::string::npos) {
          const std::string p = s.substr(s.find(':') + 1);
          host = s.substr(0, s.find(':'));
          if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) < 1 ||
              std::stoi(p) > 65535)
            return "'" + s + "': the port must be in [1, 65535]";
        }
        if (CLI::ValidIPV4(host).empty()) return "";
        return "'" + s + "': expected an IPv4 address" + (port ? " (ADDR or ADDR:PORT)" : "");
      },
      port ? "ADDR[:PORT]" : "ADDR");
}

}  // namespace

void NmeaArgs::add(CLI::App* app) {
  node.add(app);
  app->add_option("--udp", o.udp, "HOST:PORT to send each sentence to as a datagram (repeatable; OpenCPN, Signal K)");
  app->add_flag("--broadcast", o.broadcast, "allow a broadcast --udp address");
  app->add_option("--tcp", o.tcp_port, "serve the sentences to TCP clients on this port (10110 by convention)")
      ->check(port_number());
  app->add_flag("--pty", o.pty, "write to a new pseudo-terminal (its path is printed: `pty /dev/pts/N`)");
  app->add_option("--serial", o.serial, "write to this serial device (e.g. /dev/ttyUSB0; IEC 61162-1 is RS-422)");
  app->add_option("--baud", o.baud, "the serial line's or pty's rate: 4800 (IEC 61162-1) or 38400 (-2), ...")
      ->capture_default_str();
  app->add_option("--rates", rates,
                  "sentences per second of ship time, NAME=HZ,... (hdt ths rot rsa vhw rmc gga vtg zda; 0: off); "
                  "default hdt, rot, rsa at the tick (at most 10 Hz), vhw, rmc, gga, vtg, zda at 1 Hz");
  app->add_option("--talkers", talkers, "talker ids, heading=HE,rudder=AG,speed=VW,gnss=GP");
  app->add_option("--start", start, "the dead reckoning's start, LAT,LON [deg]")->capture_default_str();
  app->add_option("--command-udp", o.command_port, "take a heading control system's ROR (rudder order) and HTC "
                                                   "(heading to steer) on this UDP port: the bridge commands the rudder "
                                                   "(run without nomoto-pilot)")
      ->check(port_number());
  app->add_option("--command-bind", o.command_bind, "the address the command port is bound to (0.0.0.0: every interface)")
      ->check(ipv4(false))
      ->capture_default_str();
  app->add_option("--allow-peer", o.allow_peers, "read commands only from this peer, ADDR or ADDR:PORT (repeatable; "
                                                 "default: every peer that reaches --command-bind)")
      ->check(ipv4(true));
  app->add_option("--accept-talker", o.accept_talker, "the commands' talker id (default: the first heard)");
  max_rudder = app->add_option("--max-rudder-deg", o.max_rudder_deg,
                               "the gear's travel [deg]: ROR beyond it is refused (nomoto run gives the ship's)")
                   ->check(number_in(0, 90, true))
                   ->capture_default_str();
  app->add_option("--max-order-hz", o.max_order_hz, "orders (ROR, HTC) a second at most: above it every order is "
                                                    "refused while it lasts, the rudder midships (alarm)")
      ->capture_default_str();
  app->add_option("--start-utc", start_utc, "UTC of ship time 0 (ISO 8601 or epoch seconds; default 2027-01-01T00:00:00Z)");
}

NmeaNodeOptions NmeaArgs::get() {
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
      if (const std::string e = number_error(v, false, &o.rates[k]); !e.empty())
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
  if (comma == std::string::npos || !number_error(start.substr(0, comma), false, &o.start_lat_deg).empty() ||
      !number_error(start.substr(comma + 1), false, &o.start_lon_deg).empty())
    throw std::invalid_argument("--start " + start + ": expected LAT,LON in decimal degrees");
  if (!start_utc.empty() && !nomoto::parse_utc(start_utc, &o.start_utc_s))
    throw std::invalid_argument("--start-utc " + start_utc + ": expected ISO 8601 or epoch seconds");
  return o;
}

NmeaNodeOptions parse_nmea_flags(const std::vector<std::string>& args, const std::string& option, bool* max_rudder_given) {
  CLI::App app{"nomoto-nmea"};
  NmeaArgs a;
  a.add(&app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // (CLI11 takes them last first)
  try {
    app.parse(reversed);
    const NmeaNodeOptions o = a.get();
    const std::string bad = check_nmea_options(o, o.common.dt);
    if (!bad.empty()) throw std::invalid_argument(bad);
    if (max_rudder_given) *max_rudder_given = a.max_rudder->count() > 0;
    return o;
  } catch (const CLI::CallForHelp&) {
    throw CLI::ValidationError(option, "--help is not a flag for a bridge in a run (nomoto-nmea --help lists its flags)");
  } catch (const CLI::ParseError& e) {
    throw CLI::ValidationError(option, std::string("the bridge's flags: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError(option, std::string("the bridge's flags: ") + e.what());
  }
}

}  // namespace nomoto::cli
