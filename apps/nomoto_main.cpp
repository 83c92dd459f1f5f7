// nomoto: the command-line front end. Each verb parses, validates, builds and
// runs one thing from the library, printing a short report and writing files.
//
//   nomoto run      closed loop in process (law or helm programme) -> CSV
//   nomoto indices  Fujino Table 2 hydrodynamic derivatives -> T1', T2', T3', K'

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "nomoto/ident/derivatives.hpp"
#include "nomoto/io/time_series.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace {

constexpr double kRad = M_PI / 180.0;

/// Ship options shared by every verb that takes a ship (DESIGN.md "Ship files and parameters").
struct ShipArgs {
  std::string ship_file, model;
  std::vector<std::string> params;
  double length = NAN, speed = NAN;

  void add(CLI::App* app) {
    app->add_option("--ship", ship_file, "ship parameter file (ships/*.toml)");
    app->add_option("--model", model, "model spec, e.g. nomoto1+rudder_bias+cubic_yaw (replaces the file's)");
    app->add_option("--param", params,
                    "NAME=VALUE override, repeatable: K, T, T1, T2, T3, cubic_yaw.p, rudder_bias.bias_deg, "
                    "gear.rate_degps, gear.max_deg, length_m, speed_mps, allow_unstable=true; a _nd suffix "
                    "gives a nondimensional value");
    app->add_option("--length", length, "ship length L [m] (short for --param length_m=)");
    app->add_option("--speed", speed, "approach speed U [m/s] (short for --param speed_mps=)");
  }

  nomoto::Ship build() const {
    std::vector<std::string> all;
    if (std::isfinite(length)) all.push_back("length_m=" + std::to_string(length));
    if (std::isfinite(speed)) all.push_back("speed_mps=" + std::to_string(speed));
    all.insert(all.end(), params.begin(), params.end());
    if (ship_file.empty() && model.empty())
      throw nomoto::ShipError("give a ship: --ship FILE, or --model SPEC with --param NAME=VALUE ...");
    if (ship_file.empty()) return nomoto::ship_from_args(model, all);
    return nomoto::load_ship(ship_file, model, all);
  }
};

struct RunArgs {
  ShipArgs ship;
  std::string law, programme, csv, switching = "sampled";
  double delta = 10.0, psi = NAN, gamma = 1.0, td = 0.0;
  double setpoint = NAN, kp = 1.0, ki = 0.0, kd = 10.0;
  double band = 1.0, gain = 1.0, lowpass = 0.0;
  double amplitude = 10.0, period = 60.0, t1 = NAN, t2 = 60.0;
  double duration = 600.0, dt = 0.1, heading0 = 0.0;
};

void add_run(CLI::App& app, RunArgs& a) {
  auto* run = app.add_subcommand("run", "closed loop in process: ship + steering gear + law or helm programme");
  a.ship.add(run);
  auto* law = run->add_option("--law", a.law, "autopilot law: hysteresis | deadband | pid")
                  ->check(CLI::IsMember({"hysteresis", "deadband", "pid"}));
  auto* prog = run->add_option("--programme", a.programme, "open-loop helm: step | trapezoid | sine | cosine")
                   ->check(CLI::IsMember({"step", "trapezoid", "sine", "cosine"}));
  law->excludes(prog);
  run->add_option("--delta", a.delta, "hysteresis: relay rudder delta* [deg]")->capture_default_str();
  run->add_option("--psi", a.psi, "hysteresis: switching heading psi* [deg] (default delta*: Kempf's zigzag)");
  run->add_option("--gamma", a.gamma, "hysteresis: phase-lead gamma in (0,1] (Fujino eq. 9)")->capture_default_str();
  run->add_option("--td", a.td, "hysteresis: phase-lead T_D [s] (0: no filter)")->capture_default_str();
  run->add_option("--switching", a.switching,
                  "hysteresis: sampled (at the ticks, as the LCM processes) | continuous (exact root-finding)")
      ->check(CLI::IsMember({"sampled", "continuous"}))
      ->capture_default_str();
  run->add_option("--setpoint", a.setpoint, "course to steer [deg] (default: the initial heading)");
  run->add_option("--kp", a.kp, "pid: proportional gain [deg/deg]")->capture_default_str();
  run->add_option("--ki", a.ki, "pid: integral gain [1/s]")->capture_default_str();
  run->add_option("--kd", a.kd, "pid: yaw-rate gain [s]")->capture_default_str();
  run->add_option("--band", a.band, "deadband: weather band [deg]")->capture_default_str();
  run->add_option("--gain", a.gain, "deadband: gain outside the band [deg/deg]")->capture_default_str();
  run->add_option("--lowpass", a.lowpass, "deadband: low-pass time constant ahead of it [s]")->capture_default_str();
  run->add_option("--amplitude", a.amplitude, "programme: peak rudder delta0 [deg]")->capture_default_str();
  run->add_option("--period", a.period, "sine: period [s]")->capture_default_str();
  run->add_option("--t1", a.t1, "step/trapezoid: ramp time; cosine: impulse width [s] (default: at the gear's rate)");
  run->add_option("--t2", a.t2, "trapezoid: start of the return ramp [s]")->capture_default_str();
  run->add_option("--duration", a.duration, "ship time [s]")->capture_default_str();
  run->add_option("--dt", a.dt, "control period [s]")->capture_default_str();
  run->add_option("--heading0", a.heading0, "initial course [deg]")->capture_default_str();
  run->add_option("--csv", a.csv, "write the time series here (DESIGN.md columns)");
}

/// Extremes of heading after each relay switch: the overshoot angles of a zigzag.
void print_zigzag_summary(const nomoto::TimeSeries& ts, const std::vector<double>& switches, double psi_star,
                          double heading0) {
  if (switches.empty()) return;
  std::printf("  rudder reversals at t =");
  for (size_t i = 0; i < switches.size() && i < 8; ++i) std::printf(" %.1f", switches[i]);
  std::printf("%s s\n", switches.size() > 8 ? " ..." : "");
  for (size_t i = 0; i < switches.size() && i < 4; ++i) {
    const double t0 = switches[i], t1 = i + 1 < switches.size() ? switches[i + 1] : ts.t_s.back();
    double best = 0.0, tbest = t0;
    for (size_t k = 0; k < ts.size(); ++k) {
      if (ts.t_s[k] < t0 || ts.t_s[k] > t1) continue;
      const double e = ts.heading_deg[k] - heading0;
      if (std::abs(e) > std::abs(best)) best = e, tbest = ts.t_s[k];
    }
    std::printf("  overshoot %zu: %.3f deg (heading %+.3f deg at t = %.1f s)\n", i + 1, std::abs(best) - psi_star,
                best, tbest);
  }
  if (switches.size() >= 3) {
    const size_t n = switches.size();
    std::printf("  period (last full cycle): %.2f s\n", switches[n - 1] - switches[n - 3]);
  }
}

int do_run(const RunArgs& a) {
  const nomoto::Ship ship = a.ship.build();
  nomoto::LoopOptions o;
  o.dt = a.dt;
  o.duration_s = a.duration;
  o.heading0_deg = a.heading0;
  o.setpoint_deg = a.setpoint;
  o.switching = a.switching == "continuous" ? nomoto::Switching::kContinuous : nomoto::Switching::kSampled;
  std::printf("%s\n", ship.describe().c_str());
  nomoto::LoopResult res;
  double psi_star = 0.0;
  const nomoto::GearParams gear = nomoto::effective_gear(ship);
  if (!a.programme.empty()) {
    std::unique_ptr<nomoto::Programme> p;
    const double d0 = a.amplitude * kRad;
    const double ramp = std::isfinite(a.t1) ? a.t1 : std::abs(a.amplitude) / gear.rate_degps;
    if (a.programme == "step") p = std::make_unique<nomoto::StepProgramme>(d0, ramp);
    if (a.programme == "trapezoid") p = std::make_unique<nomoto::TrapezoidProgramme>(d0, ramp, a.t2);
    if (a.programme == "sine") p = std::make_unique<nomoto::SineProgramme>(d0, a.period);
    if (a.programme == "cosine")
      p = std::make_unique<nomoto::CosineImpulseProgramme>(d0, std::isfinite(a.t1) ? a.t1 : 10.0);
    std::printf("programme %s, delta0 = %g deg\n", a.programme.c_str(), a.amplitude);
    res = nomoto::run_programme(ship, *p, o);
  } else {
    if (a.law.empty()) throw CLI::ValidationError("run", "give --law L or --programme P");
    std::unique_ptr<nomoto::Law> law;
    if (a.law == "hysteresis") {
      psi_star = std::isfinite(a.psi) ? a.psi : a.delta;
      law = std::make_unique<nomoto::Hysteresis>(a.delta * kRad, psi_star * kRad, a.gamma, a.td);
      std::printf("law hysteresis: delta* = %g deg, psi* = %g deg (%s), %s switching\n", a.delta, psi_star,
                  psi_star == a.delta ? "Kempf zigzag" : "modified zigzag", a.switching.c_str());
    } else if (a.law == "pid") {
      law = std::make_unique<nomoto::Pid>(a.kp, a.ki, a.kd);
      std::printf("law pid: kp = %g, ki = %g 1/s, kd = %g s, setpoint %g deg\n", a.kp, a.ki, a.kd,
                  std::isfinite(a.setpoint) ? a.setpoint : a.heading0);
    } else {
      law = std::make_unique<nomoto::Deadband>(a.gain, a.band * kRad, a.lowpass);
      std::printf("law deadband: band %g deg, gain %g, low-pass %g s\n", a.band, a.gain, a.lowpass);
    }
    res = nomoto::run_law(ship, *law, o);
  }
  const auto& ts = res.series;
  std::printf("ran %ld ticks of %g s (%g s of ship time): %ld solver steps, %ld re-initialisations\n",
              res.stats.ticks, a.dt, ts.t_s.back(), res.stats.steps, res.stats.reinits);
  if (a.law == "hysteresis") print_zigzag_summary(ts, res.stats.switch_times_s, psi_star, a.heading0);
  std::printf("  final: heading %.3f deg, yaw rate %.4f deg/s, rudder %.3f deg\n", ts.heading_deg.back(),
              ts.yaw_rate_degps.back(), ts.rudder_deg.back());
  if (!a.csv.empty()) {
    nomoto::write_csv(ts, a.csv);
    std::printf("wrote %zu rows to %s\n", ts.size(), a.csv.c_str());
  }
  return 0;
}

int do_indices(const std::string& file, const std::string& json_out) {
  const auto d = nomoto::load_derivatives(file);
  const auto ix = nomoto::indices_from_derivatives(d);
  std::printf("%s (Fujino & Motora 1970 Table 2 form)\n", file.c_str());
  std::printf("  T1' = %.6g\n  T2' = %.6g\n  T3' = %.6g\n  K'  = %.6g\n", ix.T1, ix.T2, ix.T3, ix.K);
  if (ix.T1 < 0) std::printf("  T1' < 0: the ship is course-unstable\n");
  if (!json_out.empty()) {
    nlohmann::json j = {{"T1_nd", ix.T1}, {"T2_nd", ix.T2}, {"T3_nd", ix.T3}, {"K_nd", ix.K}, {"file", file}};
    if (json_out == "-") {
      std::cout << j.dump(2) << "\n";
    } else {
      std::ofstream out(json_out);
      out << j.dump(2) << "\n";
      if (!out) throw std::runtime_error("cannot write " + json_out);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"nomoto: ship-steering simulator, autopilot and steering-quality identification "
               "(Nomoto et al. 1957; Fujino & Motora 1970)"};
  app.require_subcommand(1);
  RunArgs run_args;
  add_run(app, run_args);
  std::string deriv_file, json_out;
  auto* indices = app.add_subcommand("indices", "Fujino Table 2 hydrodynamic derivatives to T1', T2', T3', K'");
  indices->add_option("--derivatives", deriv_file, "TOML file of the derivatives (x 1e-3)")->required();
  indices->add_option("--json", json_out, "write the indices as JSON here ('-': stdout)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (app.got_subcommand("run")) return do_run(run_args);
    if (app.got_subcommand("indices")) return do_indices(deriv_file, json_out);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
