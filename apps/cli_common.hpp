#pragma once
// Options shared by the nomoto CLI and the three processes: the ship, the law,
// the LCM node settings. Each adds its flags to a CLI11 app and builds the
// library object from them.

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/lcm/nodes.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/pilot/law_spec.hpp"

namespace nomoto::cli {

/// A number as a flag value for a child process, without loss.
inline std::string flag_number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// DESIGN.md "Ship files and parameters".
struct ShipArgs {
  std::string ship_file, model;
  std::vector<std::string> params;
  double length = NAN, speed = NAN;

  void add(CLI::App* app) {
    app->add_option("--ship", ship_file, "ship parameter file (ships/*.toml)");
    app->add_option("--model", model, "model spec, e.g. nomoto1+rudder_bias+cubic_yaw (replaces the file's)");
    app->add_option("--param", params,
                    "NAME=VALUE override, repeatable: K, T, T1, T2, T3, cubic_yaw.p, rudder_bias.bias_deg, "
                    "gear.rate_degps, gear.max_deg, gear.lag_s, gear.deadzone_deg, length_m, speed_mps, "
                    "allow_unstable=true; a _nd suffix gives a nondimensional value");
    app->add_option("--length", length, "ship length L [m] (short for --param length_m=)");
    app->add_option("--speed", speed, "approach speed U [m/s] (short for --param speed_mps=)");
  }
  std::vector<std::string> overrides() const {
    std::vector<std::string> all;
    if (std::isfinite(length)) all.push_back("length_m=" + std::to_string(length));
    if (std::isfinite(speed)) all.push_back("speed_mps=" + std::to_string(speed));
    all.insert(all.end(), params.begin(), params.end());
    return all;
  }
  Ship build() const {
    if (ship_file.empty() && model.empty())
      throw ShipError("give a ship: --ship FILE, or --model SPEC with --param NAME=VALUE ...");
    if (ship_file.empty()) return ship_from_args(model, overrides());
    return load_ship(ship_file, model, overrides());
  }
  /// The same ship as flags for a child process.
  std::vector<std::string> argv() const {
    std::vector<std::string> a;
    if (!ship_file.empty()) a.insert(a.end(), {"--ship", ship_file});
    if (!model.empty()) a.insert(a.end(), {"--model", model});
    for (const auto& p : overrides()) a.insert(a.end(), {"--param", p});
    return a;
  }
};

struct LawArgs {
  LawSpec spec;
  void add(CLI::App* app, bool with_law_flag) {
    if (with_law_flag)
      app->add_option("--law", spec.law, "autopilot law: hysteresis | deadband | pid")
          ->check(CLI::IsMember({"hysteresis", "deadband", "pid"}))
          ->capture_default_str();
    app->add_option("--delta", spec.delta_deg, "hysteresis: relay rudder delta* [deg]")->capture_default_str();
    app->add_option("--psi", spec.psi_deg, "hysteresis: switching heading psi* [deg] (default delta*: Kempf's zigzag)");
    app->add_option("--gamma", spec.gamma, "hysteresis: phase-lead gamma in (0,1] (Fujino eq. 9)")->capture_default_str();
    app->add_option("--td", spec.td_s, "hysteresis: phase-lead T_D [s] (0: no filter)")->capture_default_str();
    app->add_option("--kp", spec.kp, "pid: proportional gain [deg/deg]")->capture_default_str();
    app->add_option("--ki", spec.ki, "pid: integral gain [1/s]")->capture_default_str();
    app->add_option("--kd", spec.kd, "pid: yaw-rate gain [s]")->capture_default_str();
    app->add_option("--band", spec.band_deg, "deadband: weather band [deg]")->capture_default_str();
    app->add_option("--gain", spec.gain, "deadband: gain outside the band [deg/deg]")->capture_default_str();
    app->add_option("--lowpass", spec.lowpass_s, "deadband: low-pass time constant ahead of it [s]")->capture_default_str();
  }
  std::vector<std::string> argv() const {
    const auto num = flag_number;
    std::vector<std::string> a = {"--law", spec.law, "--delta", num(spec.delta_deg), "--gamma", num(spec.gamma),
                                  "--td", num(spec.td_s), "--kp", num(spec.kp), "--ki", num(spec.ki), "--kd",
                                  num(spec.kd), "--band", num(spec.band_deg), "--gain", num(spec.gain),
                                  "--lowpass", num(spec.lowpass_s)};
    if (std::isfinite(spec.psi_deg)) a.insert(a.end(), {"--psi", num(spec.psi_deg)});
    return a;
  }
};

/// LCM node settings shared by the three processes.
struct NodeArgs {
  NodeCommon common;
  std::string clock = "realtime";
  void add(CLI::App* app) {
    app->add_option("--lcm-url", common.lcm_url, "LCM URL (default: LCM's default, udpm://239.255.76.67:7667?ttl=0)");
    app->add_option("--clock", clock, "realtime (monotonic ticks) | lockstep (ship waits for each answer)")
        ->check(CLI::IsMember({"realtime", "lockstep"}))
        ->capture_default_str();
    app->add_option("--dt", common.dt, "control tick [s]")->capture_default_str();
    app->add_option("--timeout", common.timeout_s, "wall time without input before the safe state [s]")
        ->capture_default_str();
    app->add_option("--ch-ship-state", common.channels.ship_state, "channel")->capture_default_str();
    app->add_option("--ch-rudder-cmd", common.channels.rudder_cmd, "channel")->capture_default_str();
    app->add_option("--ch-rudder-state", common.channels.rudder_state, "channel")->capture_default_str();
    app->add_option("--ch-autopilot-status", common.channels.autopilot_status, "channel")->capture_default_str();
    app->add_option("--ch-heading-setpoint", common.channels.heading_setpoint, "channel")->capture_default_str();
    app->add_option("--ch-recorder-ack", common.channels.recorder_ack, "channel")->capture_default_str();
    app->set_config("--config", "", "TOML file with any of these options (name = value)");
  }
  NodeCommon get() const {
    NodeCommon c = common;
    c.clock = clock == "lockstep" ? Clock::kLockstep : Clock::kRealtime;
    if (!(c.dt > 0)) throw std::invalid_argument("--dt must be > 0");
    if (!(c.timeout_s > 0)) throw std::invalid_argument("--timeout must be > 0");
    return c;
  }
};

void install_stop_handlers();

}  // namespace nomoto::cli
