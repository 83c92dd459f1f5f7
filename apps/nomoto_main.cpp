// nomoto: the command-line front end. Each verb parses, validates, builds and
// runs one thing from the library, printing a short report and writing files.
//
//   nomoto run      closed loop in process (law or helm programme) -> CSV
//   nomoto indices  Fujino Table 2 hydrodynamic derivatives -> T1', T2', T3', K'
//   nomoto convert  LCM recording -> CSV
//   nomoto setpoint operator's course orders (HEADING_SETPOINT)
//   nomoto fit      output-error fit of a model spec to recordings
//   nomoto zigzag   Kempf zigzag analysis, Nomoto eqs. (10)-(15)
//   nomoto freq     frequency response points and K, T1, T2, T3
//   nomoto limit-cycle / kstar   describing function vs simulation, K*, T* (Fujino & Motora)

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "nomoto/io/derivatives_file.hpp"
#include "nomoto/ident/derivatives.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/ident/frequency.hpp"
#include "nomoto/lcm/log.hpp"
#include "processes.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace {

constexpr double kRad = M_PI / 180.0;
using nomoto::cli::LawArgs;
using nomoto::cli::ShipArgs;

struct RunArgs {
  ShipArgs ship;
  LawArgs law;
  std::string programme, csv, switching = "sampled", record, lcm_url, clock = "lockstep", recorder;
  bool law_given = false, processes = false;
  double setpoint = NAN;
  double amplitude = 10.0, period = 60.0, t1 = NAN, t2 = 60.0;
  double duration = 600.0, dt = 0.1, heading0 = 0.0, max_rate = 0.0, timeout = 1.0;
};

void add_run(CLI::App& app, RunArgs& a) {
  auto* run = app.add_subcommand("run", "closed loop: ship + steering gear + law or helm programme, in process or "
                                        "as three LCM processes");
  a.ship.add(run);
  auto* law = run->add_option("--law", a.law.spec.law, "autopilot law: hysteresis | deadband | pid")
                  ->check(CLI::IsMember({"hysteresis", "deadband", "pid"}));
  auto* prog = run->add_option("--programme", a.programme, "open-loop helm: step | trapezoid | sine | cosine")
                   ->check(CLI::IsMember({"step", "trapezoid", "sine", "cosine"}));
  law->excludes(prog);
  a.law.add(run, false);
  run->add_option("--switching", a.switching,
                  "hysteresis: sampled (at the ticks, as the LCM processes) | continuous (exact root-finding)")
      ->check(CLI::IsMember({"sampled", "continuous"}))
      ->capture_default_str();
  run->add_option("--setpoint", a.setpoint, "course to steer [deg] (default: the initial heading)");
  run->add_option("--amplitude", a.amplitude, "programme: peak rudder delta0 [deg]")->capture_default_str();
  run->add_option("--period", a.period, "sine: period [s]")->capture_default_str();
  run->add_option("--t1", a.t1, "step/trapezoid: ramp time; cosine: impulse width [s] (default: at the gear's rate)");
  run->add_option("--t2", a.t2, "trapezoid: start of the return ramp [s]")->capture_default_str();
  run->add_option("--duration", a.duration, "ship time [s]")->capture_default_str();
  run->add_option("--dt", a.dt, "control period [s]")->capture_default_str();
  run->add_option("--heading0", a.heading0, "initial course [deg]")->capture_default_str();
  run->add_option("--csv", a.csv, "write the time series here (DESIGN.md columns)");
  run->add_flag("--processes", a.processes,
                "run nomoto-ship, nomoto-gear and nomoto-pilot over LCM (found next to this executable)");
  run->add_option("--clock", a.clock, "with --processes: lockstep | realtime")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();
  run->add_option("--record", a.record, "with --processes: record every channel with lcm-logger to this file");
  run->add_option("--lcm-url", a.lcm_url, "with --processes: LCM URL (default: LCM's default)");
  run->add_option("--recorder", a.recorder,
                  "with --record: nomoto-record (handshake recorder, the default in lockstep: no gaps at any "
                  "speed) | lcm-logger (the stock logger, the default in realtime)")
      ->check(CLI::IsMember({"nomoto-record", "lcm-logger"}));
  run->add_option("--max-rate", a.max_rate,
                  "with --processes --clock lockstep: pace to this many steps/s (0: as fast as the messages go)")
      ->capture_default_str();
  run->add_option("--timeout", a.timeout, "with --processes: input timeout of each process [s]")->capture_default_str();
}

int do_run_processes(RunArgs& a) {
  if (!a.programme.empty()) throw CLI::ValidationError("run", "--processes runs an autopilot law, not a programme");
  if (a.switching == "continuous")
    throw CLI::ValidationError("run", "--processes samples the law at the ticks: --switching sampled");
  const nomoto::Ship ship = a.ship.build();  // validate here, before starting anything
  const nomoto::GearParams gear = nomoto::effective_gear(ship);
  const auto num = nomoto::cli::flag_number;
  nomoto::cli::ProcessRun r;
  r.lcm_url = a.lcm_url;
  r.record = a.record;
  const std::vector<std::string> common = {"--clock", a.clock, "--dt", num(a.dt), "--timeout", num(a.timeout)};
  const double rate = a.max_rate;
  r.recorder = !a.recorder.empty() ? a.recorder : (a.clock == "lockstep" ? "nomoto-record" : "lcm-logger");
  if (r.recorder == "nomoto-record" && a.clock != "lockstep")
    throw CLI::ValidationError("run", "nomoto-record's handshake needs --clock lockstep; use --recorder lcm-logger");
  r.ship_argv = a.ship.argv();
  if (!a.record.empty() && r.recorder == "nomoto-record") r.ship_argv.push_back("--wait-recorder");
  r.ship_argv.insert(r.ship_argv.end(), common.begin(), common.end());
  r.ship_argv.insert(r.ship_argv.end(), {"--duration", num(a.duration), "--heading0", num(a.heading0), "--max-rate",
                                         num(rate)});
  r.gear_argv = common;
  r.gear_argv.insert(r.gear_argv.end(), {"--max-deg", num(gear.max_deg), "--rate-degps", num(gear.rate_degps),
                                         "--lag-s", num(gear.lag_s), "--deadzone-deg", num(gear.deadzone_deg)});
  r.pilot_argv = common;
  const auto law = a.law.argv();
  r.pilot_argv.insert(r.pilot_argv.end(), law.begin(), law.end());
  r.pilot_argv.insert(r.pilot_argv.end(),
                      {"--setpoint", num(std::isfinite(a.setpoint) ? a.setpoint : a.heading0), "--max-rudder-deg",
                       num(gear.max_deg)});
  std::printf("%s\n", ship.describe().c_str());
  std::printf("three processes over LCM (%s), %s clock, law %s\n",
              a.lcm_url.empty() ? "LCM's default URL" : a.lcm_url.c_str(), a.clock.c_str(),
              a.law.spec.describe().c_str());
  nomoto::cli::install_stop_handlers();
  std::fflush(stdout);
  const int rc = nomoto::cli::run_processes(r);
  if (rc == 0 && !a.record.empty()) {
    auto ts = nomoto::read_lcm_log(a.record);
    std::printf("  %zu ticks recorded; final heading %.3f deg\n", ts.size(), ts.heading_deg.back());
    if (!a.csv.empty()) {
      nomoto::write_csv(ts, a.csv);
      std::printf("wrote %zu rows to %s\n", ts.size(), a.csv.c_str());
    }
  }
  return rc;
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

int do_run(RunArgs& a) {
  if (a.processes) return do_run_processes(a);
  const nomoto::Ship ship = a.ship.build();
  nomoto::LoopOptions o;
  o.dt = a.dt;
  o.duration_s = a.duration;
  o.heading0_deg = a.heading0;
  o.setpoint_deg = a.setpoint;
  o.switching = a.switching == "continuous" ? nomoto::Switching::kContinuous : nomoto::Switching::kSampled;
  std::printf("%s\n", ship.describe().c_str());
  nomoto::LoopResult res;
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
    if (!a.law_given) throw CLI::ValidationError("run", "give --law L or --programme P");
    auto law = a.law.spec.make();
    std::printf("law %s, %s switching\n", a.law.spec.describe().c_str(), a.switching.c_str());
    res = nomoto::run_law(ship, *law, o);
  }
  const double psi_star = a.law.spec.psi_star_deg();
  const auto& ts = res.series;
  std::printf("ran %ld ticks of %g s (%g s of ship time): %ld solver steps, %ld re-initialisations\n",
              res.stats.ticks, a.dt, ts.t_s.back(), res.stats.steps, res.stats.reinits);
  if (a.law.spec.law == "hysteresis" && a.programme.empty()) print_zigzag_summary(ts, res.stats.switch_times_s, psi_star, a.heading0);
  std::printf("  final: heading %.3f deg, yaw rate %.4f deg/s, rudder %.3f deg\n", ts.heading_deg.back(),
              ts.yaw_rate_degps.back(), ts.rudder_deg.back());
  if (!a.csv.empty()) {
    nomoto::write_csv(ts, a.csv);
    std::printf("wrote %zu rows to %s\n", ts.size(), a.csv.c_str());
  }
  return 0;
}

/// {"nomoto1": {"K": ..}, "rudder_bias": {"bias_deg": ..}} from full names and values.
nlohmann::json by_block(const std::vector<std::string>& names, const std::vector<double>& values) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t i = 0; i < names.size(); ++i) {
    const auto dot = names[i].find('.');
    j[names[i].substr(0, dot)][names[i].substr(dot + 1)] = values[i];
  }
  return j;
}

void write_json(const nlohmann::json& j, const std::string& out) {
  if (out.empty()) return;
  if (out == "-") {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::ofstream f(out);
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("cannot write " + out);
}

struct FitArgs {
  std::vector<std::string> files;
  std::string model = "nomoto1", json, shooting = "auto";
  double segment = 30.0;
  int max_iterations = 60;
  bool no_yaw_rate = false;
  std::vector<std::string> fixed, start;
};

int do_fit(const FitArgs& a) {
  std::vector<nomoto::TimeSeries> series;
  for (const auto& f : a.files) series.push_back(nomoto::read_series(f));
  nomoto::FitOptions o;
  o.shooting = a.shooting == "single" ? nomoto::Shooting::kSingle
               : a.shooting == "multiple" ? nomoto::Shooting::kMultiple
                                          : nomoto::Shooting::kAuto;
  o.segment_s = a.segment;
  o.max_iterations = a.max_iterations;
  o.use_yaw_rate = !a.no_yaw_rate;
  o.fixed = a.fixed;
  for (const auto& s : a.start) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--start wants NAME=VALUE, got '" + s + "'");
    o.start.push_back({s.substr(0, eq), std::stod(s.substr(eq + 1))});
  }
  o.progress = true;
  const auto r = nomoto::fit_model(series, a.model, o);
  std::printf("%s", r.report().c_str());
  nlohmann::json pf = nlohmann::json::array();
  for (const auto& f : r.files)
    pf.push_back({{"file", f.file}, {"rms_heading_deg", f.rms_heading_deg},
                  {"sim_rms_heading_deg", std::isfinite(f.sim_rms_heading_deg) ? nlohmann::json(f.sim_rms_heading_deg) : nlohmann::json()},
                  {"pred_rms_heading_deg", f.pred_rms_heading_deg}, {"samples", f.samples},
                  {"initial_state", {{"heading_deg", f.psi0_deg}, {"yaw_rate_degps", f.r0_degps}}}});
  nlohmann::json j = {{"model", r.model},
                      {"params", by_block(r.names, r.params)},
                      {"stderr", by_block(r.names, r.stderr_)},
                      {"rms_heading_deg", r.rms_heading_deg},
                      {"sim_rms_heading_deg", std::isfinite(r.sim_rms_heading_deg) ? nlohmann::json(r.sim_rms_heading_deg) : nlohmann::json()},
                      {"pred_rms_heading_deg", r.pred_rms_heading_deg},
                      {"per_file", pf},
                      {"converged", r.converged},
                      {"iterations", r.iterations},
                      {"simulations", r.simulations},
                      {"termination", r.termination},
                      {"shooting", r.shooting},
                      {"segment_s", r.segment_s}};
  write_json(j, a.json);
  return 0;
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

int do_zigzag(const std::string& file, const std::string& json_out, double length, double speed) {
  const auto ts = nomoto::read_series(file);
  const auto z = nomoto::analyse_zigzag(ts);
  std::printf("%s: %s", file.c_str(), z.report().c_str());
  double U = speed;
  if (!std::isfinite(U) && ts.has_speed()) U = ts.speed_mps.front();
  nlohmann::json lines = nlohmann::json::array();
  for (const auto& l : z.lines) {
    nlohmann::json j = {{"eq", l.eq}, {"T", num_or_null(l.T)}};
    if (std::isfinite(l.K)) j["K"] = l.K;
    lines.push_back(j);
  }
  nlohmann::json j = {{"file", file},
                      {"K", num_or_null(z.K)},
                      {"T", num_or_null(z.T)},
                      {"modified", z.modified},
                      {"delta0_deg", z.delta0_deg},
                      {"psi_star_deg", z.psi_star_deg},
                      {"t1_s", z.times.t1},
                      {"reversals_s", z.times.reversals},
                      {"extremes_s", z.times.extremes_t},
                      {"extremes_deg", z.times.extremes_deg},
                      {"zero_crossings_s", z.times.zeros_t},
                      {"K_te", num_or_null(z.K_te)},
                      {"T_te", num_or_null(z.T_te)},
                      {"K_mean", num_or_null(z.K_mean)},
                      {"T_mean", num_or_null(z.T_mean)},
                      {"lines", lines},
                      {"overshoots_deg", z.overshoots_deg},
                      {"overshoot_times_s", z.overshoot_times_s},
                      {"residual_helm", {{"rate_degps", num_or_null(z.residual_rate_degps)},
                                         {"detected", z.residual_detected},
                                         {"K", num_or_null(z.K_corrected)},
                                         {"T", num_or_null(z.T_corrected)}}}};
  if (z.modified) {
    j["K_star"] = num_or_null(z.K);
    j["T_star"] = num_or_null(z.T);
  }
  if (std::isfinite(length) && std::isfinite(U) && U > 0) {
    j["K_nd"] = z.K * length / U;
    j["T_nd"] = z.T * U / length;
    std::printf("  nondimensional (L = %g m, U = %g m/s): K' = %.4g, T' = %.4g\n", length, U, z.K * length / U,
                z.T * U / length);
  }
  write_json(j, json_out);
  return 0;
}

struct FreqArgs {
  std::vector<std::string> files;
  std::string json, plot, route = "auto";
};

int do_freq(const FreqArgs& a) {
  std::vector<nomoto::FrequencyPoint> pts;
  for (const auto& f : a.files) {
    const auto ts = nomoto::read_series(f);
    std::string route = a.route;
    if (route == "auto") {
      // an impulse: helm for a short part of the record only
      const auto& d = ts.has_rudder() ? ts.rudder_deg : ts.rudder_cmd_deg;
      double dmax = 0;
      for (double v : d) dmax = std::max(dmax, std::abs(v));
      size_t active = 0;
      for (double v : d) active += std::abs(v) > 0.01 * dmax;
      route = active < d.size() / 5 ? "impulse" : "harmonic";
    }
    if (route == "impulse") {
      for (auto p : nomoto::impulse_response(ts)) pts.push_back(p);
    } else {
      pts.push_back(nomoto::harmonic_response(ts));
    }
  }
  std::printf("%-10s %-12s %-12s %-10s %s\n", "omega", "gain 1/s", "phase deg", "source", "file");
  for (const auto& p : pts)
    std::printf("%-10.5g %-12.6g %-12.5g %-10s %s\n", p.omega, p.gain(), p.phase_deg(), p.source.c_str(), p.file.c_str());
  nlohmann::json jp = nlohmann::json::array();
  for (const auto& p : pts)
    jp.push_back({{"omega", p.omega}, {"gain", p.gain()}, {"phase_deg", p.phase_deg()}, {"source", p.source}, {"file", p.file}});
  nlohmann::json j = {{"points", jp}};
  nomoto::Indices fit{};
  bool have_fit = false;
  if (pts.size() >= 3) {
    fit = nomoto::fit_transfer_function(pts);
    have_fit = true;
    std::printf("fit of H(jw) = K (1 + jw T3) / ((1 + jw T1)(1 + jw T2)) to %zu points: K = %.5g 1/s, T1 = %.5g s, T2 = "
                "%.5g s, T3 = %.5g s%s\n",
                pts.size(), fit.K, fit.T1, fit.T2, fit.T3, pts.size() < 4 ? " (fewer than 4 points: poorly determined)" : "");
    j["fit"] = {{"K", fit.K}, {"T1", fit.T1}, {"T2", fit.T2}, {"T3", fit.T3}};
  } else {
    std::printf("fewer than 3 points: no fit of K, T1, T2, T3\n");
  }
  write_json(j, a.json);
  if (!a.plot.empty()) {
    const std::string dat = a.plot + ".dat";
    std::ofstream d(dat);
    for (const auto& p : pts) d << p.omega << " " << p.gain() << " " << p.phase_deg() << " " << p.source << "\n";
    d.close();
    std::string model;
    if (have_fit) {
      char b[512];
      std::snprintf(b, sizeof b,
                    "H(w) = %.10g*sqrt(1+(w*%.10g)**2)/sqrt((1+(w*%.10g)**2)*(1+(w*%.10g)**2)); "
                    "P(w) = (atan(w*%.10g) - atan(w*%.10g) - atan(w*%.10g))*180/pi;",
                    std::abs(fit.K), fit.T3, fit.T1, fit.T2, fit.T3, fit.T1, fit.T2);
      model = b;
    }
    const std::string gp = a.plot + ".gp";
    std::ofstream g(gp);
    g << "set terminal pngcairo size 900,700\nset output '" << a.plot << "'\nset multiplot layout 2,1\n"
      << "set logscale xy\nset grid\nset ylabel '|r/delta| [1/s]'\n" << model << "\n"
      << "plot '" << dat << "' using 1:2 with points pt 7 title 'measured'"
      << (have_fit ? ", H(x) with lines title 'fit'" : "") << "\n"
      << "unset logscale y\nset ylabel 'phase [deg]'\nset xlabel 'omega [rad/s]'\n"
      << "plot '" << dat << "' using 1:3 with points pt 7 title 'measured'"
      << (have_fit && fit.K > 0 && fit.T1 > 0 ? ", P(x) with lines title 'fit'" : "") << "\nunset multiplot\n";
    g.close();
    const int rc = std::system(("gnuplot '" + gp + "'").c_str());
    if (rc != 0) std::fprintf(stderr, "nomoto: gnuplot failed (%d); the data are in %s\n", rc, dat.c_str());
    else std::printf("Bode plot: %s\n", a.plot.c_str());
  }
  return 0;
}

int do_limit_cycle(const ShipArgs& sa, double psi_star_deg, double delta_star_deg, double duration,
                   const std::string& json_out) {
  const nomoto::Ship ship = sa.build();
  const bool second = ship.model.second_order();
  nomoto::Indices ix{ship.param("K"), second ? ship.param("T1") : ship.param("T"), second ? ship.param("T2") : 0.0,
                     second ? ship.param("T3") : 0.0};
  const double p = ship.model.has_effect("cubic_yaw") ? ship.param("cubic_yaw.p") : 0.0;
  const double ps = psi_star_deg * kRad, ds = delta_star_deg * kRad;
  const double Lu = std::isfinite(ship.length_m) && std::isfinite(ship.speed_mps) ? ship.length_m / ship.speed_mps : NAN;
  std::printf("%s\n(psi*, delta*) = (%g, %g) deg\n", ship.describe().c_str(), psi_star_deg, delta_star_deg);
  const auto roots = nomoto::describing_function_roots(ix, p, ps, ds);
  nlohmann::json jr = nlohmann::json::array();
  std::printf("describing function (Fujino eqs. 3-6%s): %zu root(s)\n", p != 0 ? ", 14-15" : "", roots.size());
  for (const auto& r : roots) {
    std::printf("  amplitude %.5g rad (%.4g deg), omega %.5g rad/s (omega' %.5g), %s\n", r.amplitude,
                r.amplitude / kRad, r.omega, r.omega * Lu, r.stable ? "stable" : "unstable");
    jr.push_back({{"amplitude_rad", r.amplitude}, {"omega", r.omega}, {"omega_nd", num_or_null(r.omega * Lu)},
                  {"stable", r.stable}});
  }
  const double crit = nomoto::critical_ratio(ix);
  std::printf("critical psi*/delta*: %s\n", std::isfinite(crit) ? std::to_string(crit).c_str() : "none (course-stable ship)");
  // the cycle the simulation reaches from a straight course, relay switched at the exact crossing
  nomoto::Hysteresis law(ds, ps);
  nomoto::LoopOptions o;
  o.duration_s = duration;
  o.switching = nomoto::Switching::kContinuous;
  nlohmann::json sim = nullptr;
  try {
    const auto res = nomoto::run_law(ship, law, o);
    const auto& sw = res.stats.switch_times_s;
    if (sw.size() >= 6) {
      const double period = (sw[sw.size() - 1] - sw[sw.size() - 5]) / 2.0;
      double hi = -1e300, lo = 1e300;
      for (size_t i = 0; i < res.series.size(); ++i)
        if (res.series.t_s[i] >= sw[sw.size() - 5]) hi = std::max(hi, res.series.heading_deg[i]), lo = std::min(lo, res.series.heading_deg[i]);
      const double amp = 0.5 * (hi - lo) * kRad, w = 2 * M_PI / period;
      double Ks = NAN, Ts = NAN;
      try {
        const auto z = nomoto::analyse_zigzag(res.series);
        Ks = z.K;
        Ts = z.T;
      } catch (const std::exception&) {
      }
      std::printf("simulated: amplitude %.5g rad (%.4g deg), omega %.5g rad/s (omega' %.5g), K* %.5g 1/s, T* %.5g s\n",
                  amp, amp / kRad, w, w * Lu, Ks, Ts);
      sim = {{"amplitude_rad", amp}, {"omega", w}, {"omega_nd", num_or_null(w * Lu)}, {"K_star", num_or_null(Ks)},
             {"T_star", num_or_null(Ts)}};
    } else {
      std::printf("simulated: no sustained cycle in %g s (%zu switches)\n", duration, sw.size());
    }
  } catch (const nomoto::SolverError& e) {
    std::printf("simulated: %s\n", e.what());
  }
  write_json({{"describing_function", jr}, {"critical_ratio", num_or_null(crit)}, {"simulated", sim}}, json_out);
  return 0;
}

int do_kstar(const ShipArgs& sa, const std::vector<double>& ratios, double delta_star_deg, const std::string& json_out) {
  const nomoto::Ship ship = sa.build();
  std::printf("%s\nK*, T* against psi*/delta* (delta* = %g deg; Fujino & Motora Figs. 5-6)\n", ship.describe().c_str(),
              delta_star_deg);
  nlohmann::json rows = nlohmann::json::array();
  for (double q : ratios) {
    nomoto::Hysteresis law(delta_star_deg * kRad, q * delta_star_deg * kRad);
    nomoto::LoopOptions o;
    o.duration_s = 3000;
    o.switching = nomoto::Switching::kContinuous;
    double Ks = NAN, Ts = NAN;
    try {
      const auto z = nomoto::analyse_zigzag(nomoto::run_law(ship, law, o).series);
      Ks = z.K;
      Ts = z.T;
    } catch (const std::exception& e) {
      std::printf("  psi*/delta* = %g: %s\n", q, e.what());
    }
    std::printf("  psi*/delta* = %-6g K* = %-10.5g T* = %.5g\n", q, Ks, Ts);
    rows.push_back({{"ratio", q}, {"K_star", num_or_null(Ks)}, {"T_star", num_or_null(Ts)}});
  }
  write_json({{"delta_star_deg", delta_star_deg}, {"rows", rows}}, json_out);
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
  indices->add_option("--json", json_out, "print the indices as JSON (to FILE if given; '-' or nothing: stdout)")
      ->expected(0, 1)
      ->default_str("-");
  FitArgs fit_args;
  auto* fit = app.add_subcommand("fit", "output-error fit of a model to recordings (CSV or LCM log), jointly");
  fit->add_option("files", fit_args.files, "recordings: CSV (DESIGN.md columns) or LCM log")->required();
  fit->add_option("--model", fit_args.model, "model spec, e.g. nomoto1+rudder_bias+cubic_yaw")->capture_default_str();
  fit->add_option("--json", fit_args.json, "write the result as JSON here ('-': stdout)");
  fit->add_option("--shooting", fit_args.shooting,
                  "auto (single, or multiple when single collapses or the ship is unstable) | single | multiple")
      ->check(CLI::IsMember({"auto", "single", "multiple"}))
      ->capture_default_str();
  fit->add_option("--segment", fit_args.segment, "multiple shooting segment length [s]")->capture_default_str();
  fit->add_option("--max-iterations", fit_args.max_iterations, "Levenberg-Marquardt iterations")->capture_default_str();
  fit->add_option("--fix", fit_args.fixed, "hold a parameter at its start value (full name, repeatable)");
  fit->add_option("--start", fit_args.start, "start value NAME=VALUE (default: from the data), repeatable");
  fit->add_flag("--no-yaw-rate", fit_args.no_yaw_rate, "fit the heading only, even where the yaw rate is recorded");
  std::string zz_file, zz_json;
  double zz_length = NAN, zz_speed = NAN;
  auto* zz = app.add_subcommand("zigzag", "Kempf zigzag analysis (Nomoto 1957 eqs. 10-15, residual-helm correction)");
  zz->add_option("file", zz_file, "recording: CSV or LCM log")->required();
  zz->add_option("--json", zz_json, "write the result as JSON here ('-': stdout)");
  zz->add_option("--length", zz_length, "ship length L [m], for K', T'");
  zz->add_option("--speed", zz_speed, "speed U [m/s], for K', T' (default: the speed_mps column)");
  FreqArgs freq_args;
  auto* freq = app.add_subcommand("freq", "frequency response: sinusoidal steering, cosine impulse, limit cycles; "
                                          "then K, T1, T2, T3");
  freq->add_option("files", freq_args.files, "recordings: CSV or LCM log")->required();
  freq->add_option("--route", freq_args.route, "auto | harmonic (sine or limit cycle) | impulse")
      ->check(CLI::IsMember({"auto", "harmonic", "impulse"}))
      ->capture_default_str();
  freq->add_option("--json", freq_args.json, "write the result as JSON here ('-': stdout)");
  freq->add_option("--plot", freq_args.plot, "write a Bode plot (PNG, gnuplot) here");
  ShipArgs lc_ship;
  double lc_psi = 1.0, lc_delta = 5.0, lc_duration = 3000.0;
  std::string lc_json;
  auto* lc = app.add_subcommand("limit-cycle", "describing-function limit cycles of a (psi*, delta*) zigzag vs simulation");
  lc_ship.add(lc);
  lc->add_option("--psi-star", lc_psi, "switching heading psi* [deg]")->capture_default_str();
  lc->add_option("--delta-star", lc_delta, "relay rudder delta* [deg]")->capture_default_str();
  lc->add_option("--duration", lc_duration, "simulated time [s]")->capture_default_str();
  lc->add_option("--json", lc_json, "write the result as JSON here ('-': stdout)");
  ShipArgs ks_ship;
  std::vector<double> ks_ratios = {0.1, 0.2, 0.5, 1.0};
  double ks_delta = 10.0;
  std::string ks_json;
  auto* ks = app.add_subcommand("kstar", "K*, T* of modified zigzags against psi*/delta* (Fujino Figs. 5-6)");
  ks_ship.add(ks);
  ks->add_option("--ratios", ks_ratios, "psi*/delta* values")->delimiter(',');
  ks->add_option("--delta-star", ks_delta, "relay rudder delta* [deg]")->capture_default_str();
  ks->add_option("--json", ks_json, "write the result as JSON here ('-': stdout)");
  std::vector<double> sp_courses;
  nomoto::cli::NodeArgs sp_node;
  auto* sp = app.add_subcommand("setpoint", "operator: publish HEADING_SETPOINT course orders to the autopilot "
                                            "(the courses given, or one per line from stdin)");
  sp->add_option("courses", sp_courses, "courses to steer [deg]");
  sp->add_option("--lcm-url", sp_node.common.lcm_url, "LCM URL (default: LCM's default)");
  sp->add_option("--ch-heading-setpoint", sp_node.common.channels.heading_setpoint, "channel")->capture_default_str();
  std::string convert_in, convert_csv;
  auto* convert = app.add_subcommand("convert", "LCM recording of a run to the CSV of DESIGN.md");
  convert->add_option("log", convert_in, "LCM log file (lcm-logger)")->required();
  convert->add_option("--csv", convert_csv, "output CSV")->required();
  try {
    app.parse(argc, argv);
    run_args.law_given = app.got_subcommand("run") && app.get_subcommand("run")->count("--law") > 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (app.got_subcommand("run")) return do_run(run_args);
    if (app.got_subcommand("indices")) return do_indices(deriv_file, json_out);
    if (app.got_subcommand("fit")) return do_fit(fit_args);
    if (app.got_subcommand("zigzag")) return do_zigzag(zz_file, zz_json, zz_length, zz_speed);
    if (app.got_subcommand("freq")) return do_freq(freq_args);
    if (app.got_subcommand("limit-cycle")) return do_limit_cycle(lc_ship, lc_psi, lc_delta, lc_duration, lc_json);
    if (app.got_subcommand("kstar")) return do_kstar(ks_ship, ks_ratios, ks_delta, ks_json);
    if (app.got_subcommand("setpoint")) {
      nomoto::SetpointSender s(sp_node.common);
      if (!s.good()) throw std::runtime_error("cannot open LCM");
      auto send = [&](double c) {
        if (!std::isfinite(c)) throw std::invalid_argument("course must be a finite number of degrees");
        s.send(c);
        std::printf("HEADING_SETPOINT %.3f deg sent\n", c);
        std::fflush(stdout);
      };
      if (!sp_courses.empty()) {
        for (double c : sp_courses) send(c);
      } else {
        std::string line;
        while (std::getline(std::cin, line)) {
          if (line.empty() || line[0] == '#') continue;
          char* end = nullptr;
          const double c = std::strtod(line.c_str(), &end);
          if (end == line.c_str()) {
            std::fprintf(stderr, "nomoto: '%s' is not a course in degrees; ignored\n", line.c_str());
            continue;
          }
          send(c);
        }
      }
      return 0;
    }
    if (app.got_subcommand("convert")) {
      auto ts = nomoto::read_lcm_log(convert_in);
      long missing = 0;
      for (const auto& g : nomoto::log_gaps(convert_in)) missing += g.missing;
      nomoto::write_csv(ts, convert_csv);
      std::printf("%s: %zu ticks (%ld sequence gaps in the recording) -> %s\n", convert_in.c_str(), ts.size(),
                  missing, convert_csv.c_str());
      return 0;
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
