// nomoto-gear: the steering gear as an LCM process.
//
//   RUDDER_CMD --> SteeringGear (saturation, rate limit, lag, dead zone) --> RUDDER_STATE
//
// Answers each command as it arrives; in realtime also publishes on its own
// tick and holds the rudder when no command comes for --timeout.
#include <cstdio>

#include "cli_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto-gear: steering gear; subscribes RUDDER_CMD, publishes RUDDER_STATE"};
  nomoto::cli::NodeArgs node;
  nomoto::GearNodeOptions o;
  node.add(&app);
  app.add_option("--max-deg", o.gear.max_deg, "saturation [deg]")->check(nomoto::cli::number_in(0, 90, true))->capture_default_str();
  app.add_option("--rate-degps", o.gear.rate_degps, "rate limit [deg/s]")->check(nomoto::cli::number_in(0, 1000, true))->capture_default_str();
  app.add_option("--lag-s", o.gear.lag_s, "first-order servo lag [s]")->check(nomoto::cli::number_in(0, 60))->capture_default_str();
  app.add_option("--deadzone-deg", o.gear.deadzone_deg, "dead zone / backlash [deg]")->check(nomoto::cli::number_in(0, 90))->capture_default_str();
  app.add_option("--publish-hz", o.publish_hz, "realtime: own publishing rate [Hz]")
      ->check(nomoto::cli::number_in(0, 1000, true))
      ->capture_default_str();
  if (const int rc = nomoto::cli::parse_or_exit(app, argc, argv); rc >= 0) return rc;
  try {
    o.common = node.get();
    nomoto::cli::install_stop_handlers();
    return nomoto::run_gear_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto-gear: error: %s\n", e.what());
    return nomoto::kExitBadInput;
  }
}
