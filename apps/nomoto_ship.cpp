// nomoto-ship: the ship of Nomoto 1957 Fig. 1 as an LCM process.
//
//   RUDDER_STATE --> RudderSegment --> ShipSimulator (--integrator) --> SHIP_STATE
//
// Realtime: ticks on a monotonic clock and uses the latest rudder it holds.
// Lockstep: publishes state k, integrates to k+1 once the rudder state
// answering k arrives (publishing k again after --timeout while it waits).
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cli_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto-ship: integrates the ship model and publishes SHIP_STATE (subscribes RUDDER_STATE)"};
  nomoto::cli::ShipArgs ship_args;
  ship_args.warn = false;  // (nomoto run, which starts this process, said them)
  nomoto::cli::PluginArgs plugins;
  nomoto::cli::NodeArgs node;
  nomoto::ShipNodeOptions o;
  ship_args.add(&app);
  plugins.add(&app);
  node.add(&app);
  app.add_option("--duration", o.duration_s, "ship time to run [s]")->capture_default_str();
  app.add_option("--heading0", o.heading0_deg, "initial course [deg]")->capture_default_str();
  app.add_option("--max-rate", o.max_rate_hz, "lockstep pacing [steps/s] (0: as fast as the messages go)")
      ->check(nomoto::cli::number_in(0, 1e7))
      ->capture_default_str();
  app.add_option("--startup-wait", o.startup_wait_s, "lockstep: wait for gear and autopilot [s]")
      ->check(nomoto::cli::number_in(0, 86400))
      ->capture_default_str();
  app.add_option("--max-wait", o.max_wait_s, "lockstep: give up when a tick stays unanswered this long [s] (exit 5)")
      ->check(nomoto::cli::number_in(0, 86400, true))
      ->capture_default_str();
  app.add_flag("--wait-recorder", o.wait_recorder, "lockstep: also wait for nomoto-record's RECORDER_ACK of each tick");
  app.add_flag("--wait-nmea", o.wait_nmea, "lockstep: also wait for nomoto-nmea's NMEA_ACK of each tick (its sentences written)");
  std::string integrator = "erk";
  app.add_option("--integrator", integrator,
                 "adams, bdf or erk (ARKODE's explicit Runge-Kutta: the choice for a law commanding at every tick; "
                 "nomoto run gives its law's choice)")
      ->capture_default_str();
  app.add_option("--latency-file", o.latency_file, "realtime: write each loop latency [us] here")
      ->check(nomoto::cli::output_file());
  if (const int rc = nomoto::cli::parse_or_exit(app, argc, argv); rc >= 0) return rc;
  try {
    o.common = node.get();
    o.integrator.method = nomoto::parse_method(integrator);
    if (o.integrator.method == nomoto::IntegratorOptions::Method::kAuto)
      throw std::invalid_argument("--integrator auto: the ship does not know the law; give adams, bdf or erk");
    // a run of at most 10^8 ticks (a day at 1 kHz), every value a finite number
    if (!(std::isfinite(o.duration_s) && o.duration_s >= 0 && o.duration_s / o.common.dt <= 1e8))
      throw std::invalid_argument("--duration " + nomoto::cli::flag_number(o.duration_s) +
                                  ": must be a number in [0, 1e8 x --dt] s");
    if (!std::isfinite(o.heading0_deg) || std::abs(o.heading0_deg) > 1e5)
      throw std::invalid_argument("--heading0: must be a number within +-1e5 deg");
    if (!(std::isfinite(o.max_rate_hz) && o.max_rate_hz >= 0))
      throw std::invalid_argument("--max-rate: must be a number >= 0");
    plugins.load();  // before the model that names their effects is parsed
    const nomoto::Ship ship = ship_args.build();
    nomoto::cli::install_stop_handlers();
    return nomoto::run_ship_node(ship, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto-ship: error: %s\n", e.what());
    return nomoto::kExitBadInput;
  }
}
