#pragma once
// Options shared by the nomoto CLI and the three processes: the ship, the law,
// the LCM node settings. Each adds its flags to a CLI11 app and builds the
// library object from them.

#include <CLI/CLI.hpp>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "nomoto/core/format.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/lcm/nodes.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/model/time_series.hpp"
#include "nomoto/pilot/law_registry.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "numbers.hpp"

namespace nomoto::cli {

/// A number as a flag value for a child process, without loss.
inline std::string flag_number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// The installed ship files: PREFIX/share/nomoto/ships of the prefix this
/// executable was installed in (PREFIX/bin/nomoto).
std::string installed_ships_dir();

/// Where a bare ship file name is looked up after the working directory:
/// installed_ships_dir(), and for a binary in its build tree the clone's ships/.
std::vector<std::string> ship_search_dirs();

/// The ship file `name` names: as given (absolute, with a folder, or found
/// from the working directory), else a bare name in ship_search_dirs();
/// throws ShipError saying where it looked.
std::string find_ship_file(const std::string& name);

/// Output paths are checked when the command line is parsed, before any work
/// (a 3000 s run never simulates to fail on its CSV): the folder must exist
/// and a file must be makeable in it, and the path must not be a folder. "-"
/// (stdout) passes. The check makes the file (or a probe file) and removes it
/// at once, so a read-only or virtual file system (/proc) is found; nothing
/// is left, and an existing file is never truncated.
CLI::Validator output_file();
/// A folder to write into: its parent must exist (nothing above the path
/// given is ever created); the folder, if absent, is probed by making it,
/// with a file in it, and removing both; if present, by a file made in it.
CLI::Validator output_dir();
/// A path prefix (PREFIX<name>.png): its folder must exist and be writable.
CLI::Validator output_prefix();

/// Prints each of `warnings` as a line "warning: ..." on stderr.
void print_warnings(const std::vector<std::string>& warnings);

/// The plausibility warnings of a result's first-order K, T (a fit, an
/// analysis: nomoto/model/plausibility.hpp), printed.
void warn_implausible_result(const std::vector<std::string>& names, const std::vector<double>& values, double L,
                             double U, const std::string& source);

/// A ship from a file and/or NAME=VALUE overrides (README, "Ship files").
struct ShipArgs {
  std::string ship_file, model, sea, wind, sensor_noise;
  std::vector<std::string> params;
  double length = NAN, speed = NAN;
  bool warn = true;  ///< plausibility warnings when built (a process started by nomoto run: off, run said them)

  void add(CLI::App* app) {
    app->add_option("--ship", ship_file,
                    "ship parameter file (ships/*.toml; a name not found from the working directory is looked "
                    "up in the installed PREFIX/share/nomoto/ships)");
    app->add_option("--model", model, "model spec, e.g. nomoto1+rudder_bias+cubic_yaw (replaces the file's)");
    app->add_option("--param", params,
                    "NAME=VALUE override, repeatable: K, T, T1, T2, T3, cubic_yaw.p, rudder_bias.bias_deg, "
                    "gear.rate_degps, gear.max_deg, gear.lag_s, gear.deadzone_deg, length_m, speed_mps, "
                    "allow_unstable=true; a _nd suffix gives a nondimensional value");
    app->add_option("--length", length, "ship length L [m] (short for --param length_m=)");
    app->add_option("--speed", speed, "approach speed U [m/s] (short for --param speed_mps=)");
    app->add_option("--sea", sea,
                    "waves as an equivalent rudder angle: rms_deg=R,omega=W,zeta=Z[,seed=N] (RMS [deg], peak "
                    "encounter frequency [rad/s], damping ratio; the ship file's [sea])");
    app->add_option("--wind", wind, "steady wind or current and gusts: steady_deg=S,gust_rms_deg=G,gust_tau_s=TAU ([wind])");
    app->add_option("--sensor-noise", sensor_noise,
                    "noise of the heading and yaw-rate sensors the autopilot reads: heading_deg=H,yaw_rate_degps=R "
                    "([sensor_noise])");
  }
  /// --sea/--wind/--sensor-noise KEY=V,... as GROUP.KEY=V overrides.
  static void spec_overrides(const std::string& group, const std::string& spec, std::vector<std::string>& out) {
    size_t a = 0;
    while (a <= spec.size()) {
      const size_t b = std::min(spec.find(',', a), spec.size());
      const std::string item = spec.substr(a, b - a);
      if (!item.empty()) {
        if (item.find('=') == std::string::npos)
          throw CLI::ValidationError("--" + group, "'" + item + "': expected KEY=VALUE");
        out.push_back(group + "." + item);
      }
      a = b + 1;
    }
  }
  std::vector<std::string> overrides() const {
    std::vector<std::string> all;
    if (std::isfinite(length)) all.push_back("length_m=" + std::to_string(length));
    if (std::isfinite(speed)) all.push_back("speed_mps=" + std::to_string(speed));
    spec_overrides("sea", sea, all);
    spec_overrides("wind", wind, all);
    spec_overrides("sensor_noise", sensor_noise, all);
    all.insert(all.end(), params.begin(), params.end());
    return all;
  }
  Ship build() const {
    if (ship_file.empty() && model.empty())
      throw ShipError("give a ship: --ship FILE, or --model SPEC with --param NAME=VALUE ...");
    Ship s = ship_file.empty() ? ship_from_args(model, overrides())
                               : load_ship(find_ship_file(ship_file), model, overrides());
    if (warn) warn_implausible(s);
    return s;
  }
  /// Its values against real ships' (warnings naming --length, --speed where they gave them).
  void warn_implausible(const Ship& s) const;
  /// The same ship as flags for a child process.
  std::vector<std::string> argv() const {
    std::vector<std::string> a;
    if (!ship_file.empty()) a.insert(a.end(), {"--ship", find_ship_file(ship_file)});
    if (!model.empty()) a.insert(a.end(), {"--model", model});
    for (const auto& p : overrides()) a.insert(a.end(), {"--param", p});
    return a;
  }
};

/// `nomoto run --param-at NAME=VALUE@T_S` (repeatable): the ship's model
/// parameters changing mid-run, each change the ship of `args` with every
/// change due by then added to its overrides (so NAME is any model parameter
/// --param takes, _nd included), in time order. Gear, length, speed and sea
/// do not change mid-run: such a NAME is refused, as is a bad VALUE or T_S
/// (CLI::ValidationError naming --param-at and the text).
std::vector<ParamChange> param_changes(const ShipArgs& args, const Ship& base, const std::vector<std::string>& specs);

/// The law and its options, from the law registry: every registered law's
/// options become flags (--delta, --kp, ...), so a new law needs no change here.
struct LawArgs {
  std::string law = "hysteresis";
  void add(CLI::App* app, bool with_law_flag) {
    if (with_law_flag) add_law_flag(app, law);
    for (const auto& o : all_law_options()) {
      auto& v = storage_[o.name];
      v = o.default_value;
      auto* opt = app->add_option("--" + o.name, v, o.help);
      if (std::isfinite(o.default_value)) opt->capture_default_str();
      options_.emplace_back(o.name, opt);
    }
  }
  /// Adds --law (the registered names) bound to `target`; its help shows
  /// `target` as the default only where the verb applies it (`no_default`:
  /// none, e.g. `run`, which needs a law, a programme or a ship's [pilot]).
  static CLI::Option* add_law_flag(CLI::App* app, std::string& target, const std::string& no_default = "") {
    std::string names;
    for (const auto& n : law_names()) names += (names.empty() ? "" : " | ") + n;
    auto* o = app->add_option("--law", target, "autopilot law: " + names + no_default)->check(CLI::IsMember(law_names()));
    return no_default.empty() ? o->capture_default_str() : o;
  }
  /// The law with the options given on the command line.
  LawSpec spec() const {
    LawSpec s;
    s.law = law;
    for (const auto& [name, opt] : options_)
      if (opt->count() > 0) s.values[name] = storage_.at(name);
    return s;
  }
  /// The law a run uses: --law with its options when given; else the ship
  /// file's [pilot] with the options given on the command line replacing
  /// its own; else `spec()` (the default law). `from_ship` (may be null)
  /// says whether it was the ship's.
  LawSpec resolve(const Ship& ship, bool law_given, bool* from_ship = nullptr) const {
    if (from_ship) *from_ship = false;
    if (law_given || !ship.pilot.given()) return spec();
    LawSpec s;
    s.law = ship.pilot.law;
    s.values = ship.pilot.options;
    for (const auto& [name, opt] : options_)
      if (opt->count() > 0) s.values[name] = storage_.at(name);
    if (from_ship) *from_ship = true;
    return s;
  }
  /// The same law as flags for a child process.
  std::vector<std::string> argv() const { return argv(spec()); }
  static std::vector<std::string> argv(const LawSpec& s) {
    std::vector<std::string> a = {"--law", s.law};
    for (const auto& [name, v] : s.values) a.insert(a.end(), {"--" + name, flag_number(v)});
    return a;
  }

 private:
  std::map<std::string, double> storage_;
  std::vector<std::pair<std::string, CLI::Option*>> options_;
};

/// A law named in a row of a table: 'NAME: --law L --opt V ...' (keep's
/// --compare, tune's --baseline), parsed as the CLI's law flags.
struct NamedLaw {
  std::string name;
  LawSpec law;
};
/// Throws CLI::ValidationError naming `option` and the text.
NamedLaw parse_named_law(const std::string& text, const std::string& option);

/// The ship a model describes (imo, tune): MODEL is a fit's JSON, a
/// diagnosis.json or a ship file (.toml, looked up as --ship is); its
/// model and parameters on the ship file `ship_file` (gear, length, speed,
/// seaway, pilot, with `overrides`), or on the model's own when it is a ship
/// file, else on a default ship. `fitted` (may be null) gets the model read.
Ship ship_of_model(const std::string& model, const std::string& ship_file,
                   const std::vector<std::string>& overrides = {}, FittedModel* fitted = nullptr);

/// The key file of a --key option: read_key(), its error naming --key.
std::shared_ptr<const SigningKey> read_key_option(const std::string& path);

/// LCM node settings shared by the three processes.
struct NodeArgs {
  NodeCommon common;
  std::string clock = "realtime";
  std::string key_file;
  void add(CLI::App* app) {
    app->add_option("--lcm-url", common.lcm_url, "LCM URL (default: LCM's default, udpm://239.255.76.67:7667?ttl=0)");
    app->add_option("--key", key_file,
                    "the rig's key (nomoto keygen FILE): sign every message and take only messages signed with "
                    "it (default: an unsigned loop, said at start)");
    app->add_option("--clock", clock, "realtime (monotonic ticks) | lockstep (ship waits for each answer)")
        ->check(CLI::IsMember({"realtime", "lockstep"}))
        ->capture_default_str();
    app->add_option("--dt", common.dt, "control tick [s]")->capture_default_str();
    app->add_option("--timeout", common.timeout_s, "wall time without input before the safe state [s]")
        ->capture_default_str();
    app->add_option("--accept-source", common.accept_source,
                    "take input only from this publisher instance id (default: the first heard; another takes "
                    "over once it has been silent for --timeout, or on SIGUSR1)");
    app->add_option("--ch-ship-state", common.channels.ship_state, "channel")->capture_default_str();
    app->add_option("--ch-rudder-cmd", common.channels.rudder_cmd, "channel")->capture_default_str();
    app->add_option("--ch-rudder-state", common.channels.rudder_state, "channel")->capture_default_str();
    app->add_option("--ch-autopilot-status", common.channels.autopilot_status, "channel")->capture_default_str();
    app->add_option("--ch-heading-setpoint", common.channels.heading_setpoint, "channel")->capture_default_str();
    app->add_option("--ch-recorder-ack", common.channels.recorder_ack, "channel")->capture_default_str();
    app->add_option("--ch-nmea-ack", common.channels.nmea_ack, "channel")->capture_default_str();
    app->add_option("--ch-disturbance", common.channels.disturbance, "channel")->capture_default_str();
    app->set_config("--config", "", "TOML file with any of these options (name = value)");
  }
  NodeCommon get() const {
    NodeCommon c = common;
    c.clock = clock == "lockstep" ? Clock::kLockstep : Clock::kRealtime;
    if (!(std::isfinite(c.dt) && c.dt > 0 && c.dt <= 60))
      throw std::invalid_argument("--dt " + flag_number(c.dt) + ": must be a number in (0, 60] s");
    if (!(std::isfinite(c.timeout_s) && c.timeout_s > 0 && c.timeout_s <= 3600))
      throw std::invalid_argument("--timeout " + flag_number(c.timeout_s) + ": must be a number in (0, 3600] s");
    if (!key_file.empty()) c.key = read_key_option(key_file);
    return c;
  }
};

void install_stop_handlers();

/// Parses the command line, every number through guard_numbers; on a usage
/// error prints CLI11's message and returns 2 (0 for --help), as every
/// nomoto program does. -1: parsed.
inline int parse_or_exit(CLI::App& app, int argc, char** argv) {
  guard_numbers(app);  // every number through one parser (numbers.hpp)
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return -1;
}

}  // namespace nomoto::cli

namespace nomoto::cli {

/// --plugin LIB.so (repeatable): effect plugins, loaded before any model is parsed.
struct PluginArgs {
  std::vector<std::string> paths;
  void add(CLI::App* app) {
    app->add_option("--plugin", paths, "effect plugin LIB.so to load (repeatable; examples/plugins/)");
  }
  /// Loads them; throws std::runtime_error naming a plugin that cannot be used.
  void load() const;
};

}  // namespace nomoto::cli
