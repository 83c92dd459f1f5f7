// nomoto-pilot: the autopilot (helmsman) as an LCM process.
//
//   SHIP_STATE, HEADING_SETPOINT --> Law (hysteresis | deadband | pid) --> RUDDER_CMD, AUTOPILOT_STATUS
//
// Answers each state as it arrives; without SHIP_STATE for --timeout it raises
// an alarm and (realtime) commands midships or holds.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cli_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto-pilot: autopilot; subscribes SHIP_STATE and HEADING_SETPOINT, publishes RUDDER_CMD and "
               "AUTOPILOT_STATUS"};
  nomoto::cli::NodeArgs node;
  nomoto::cli::LawArgs law;
  nomoto::PilotNodeOptions o;
  node.add(&app);
  law.add(&app, true);
  app.add_option("--setpoint", o.setpoint_deg, "course to steer [deg] (default: the first heading heard)")
      ->check(nomoto::cli::number_in(-1e5, 1e5));
  app.add_option("--max-rudder-deg", o.max_rudder_deg, "the gear's saturation [deg]: commands are clamped to it")
      ->check(nomoto::cli::number_in(0, 90, true))
      ->capture_default_str();
  app.add_flag("--hold-on-stale", o.hold_on_stale, "stale SHIP_STATE: hold the last command (default: midships)");
  if (const int rc = nomoto::cli::parse_or_exit(app, argc, argv); rc >= 0) return rc;
  try {
    o.common = node.get();
    // (NaN: not given, the first heading heard)
    if (std::isinf(o.setpoint_deg) || (std::isfinite(o.setpoint_deg) && std::abs(o.setpoint_deg) > 1e5))
      throw std::invalid_argument("--setpoint " + nomoto::cli::flag_number(o.setpoint_deg) +
                                  ": must be a course within +-1e5 deg");
    o.law = law.spec();
    nomoto::cli::install_stop_handlers();
    return nomoto::run_pilot_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto-pilot: error: %s\n", e.what());
    return nomoto::kExitBadInput;
  }
}
