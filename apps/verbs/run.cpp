// nomoto run: the closed loop of Nomoto 1957 Fig. 1, in process (a law or an
// open-loop helm programme) or as three LCM processes (--processes).
//
//   ship file / --model --param --> Ship --> run_law | run_programme --> CSV
//                                        \-> nomoto-ship + nomoto-gear + nomoto-pilot (+ recorder) --> log --> CSV
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <cstdio>

#include "../cli_common.hpp"
#include "../nmea_args.hpp"
#include "../progress.hpp"
#include "../processes.hpp"
#include "../verb.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"

namespace nomoto::cli {
namespace {

/// A folder of its own under $TMPDIR (or /tmp), removed with everything in it.
class TempDir {
 public:
  TempDir() = default;
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& make() {
    const char* t = std::getenv("TMPDIR");
    std::string tmpl = std::string(t && *t ? t : "/tmp") + "/nomoto-run-XXXXXX";
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot make a temporary folder " + tmpl);
    path_ = tmpl;
    return path_;
  }

 private:
  std::string path_;
};

class RunVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    run_ = app.add_subcommand("run", "closed loop: ship + steering gear + law or helm programme, in process or "
                                     "as three LCM processes");
    ship_.add(run_);
    plugins_.add(run_);
    law_opt_ = LawArgs::add_law_flag(run_, law_.law, " (no default: give a law, a --programme, or a ship file with [pilot])");
    auto* prog = run_->add_option("--programme", programme_, "open-loop helm: step | trapezoid | sine | cosine")
                     ->check(CLI::IsMember({"step", "trapezoid", "sine", "cosine"}));
    law_opt_->excludes(prog);
    law_.add(run_, false);
    run_->add_option("--switching", switching_,
                     "hysteresis: sampled (at the ticks, as the LCM processes) | continuous (exact root-finding)")
        ->check(CLI::IsMember({"sampled", "continuous"}))
        ->capture_default_str();
    run_->add_option("--setpoint", setpoint_, "course to steer [deg] (default: the initial heading)")
        ->check(number_in(-1e5, 1e5));
    run_->add_option("--amplitude", amplitude_, "programme: peak rudder delta0 [deg]")->capture_default_str();
    run_->add_option("--period", period_, "sine: period [s]")->capture_default_str();
    run_->add_option("--t1", t1_,
                     "step/trapezoid: ramp time; cosine: impulse width [s] (default: the gear's full rate, "
                     "amplitude/rate and pi amplitude/rate)");
    run_->add_option("--t2", t2_, "trapezoid: start of the return ramp [s]")->capture_default_str();
    run_->add_option("--param-at", param_at_,
                     "NAME=VALUE@T_S: the ship's model parameter changes at ship time T_S (repeatable; any model "
                     "parameter --param takes, e.g. K=0.07@600, rudder_bias.bias_deg=1@1800 with the effect in "
                     "--model; in process only)");
    run_->add_option("--duration", duration_, "ship time [s]")->capture_default_str();
    run_->add_option("--dt", dt_, "control period [s]")->capture_default_str();
    run_->add_option("--heading0", heading0_, "initial course [deg]")->capture_default_str();
    run_->add_option("--csv", csv_, "write the time series here (columns: README, \"Data format\")")
        ->check(output_file());
    run_->add_option("--heading-noise", heading_noise_,
                     "white noise [deg] added to the written heading (a compass; the loop steers on the true state)")
        ->check(CLI::NonNegativeNumber);
    run_->add_option("--yaw-rate-noise", yaw_rate_noise_, "white noise [deg/s] added to the written yaw rate")
        ->check(CLI::NonNegativeNumber);
    run_->add_option("--seed", seed_, "seed of the noise")->capture_default_str();
    run_->add_flag("--compass", compass_, "write the heading as a compass reads it, wrapped to [0, 360)");
    run_->add_flag("--processes", processes_,
                   "run nomoto-ship, nomoto-gear and nomoto-pilot over LCM (found next to this executable)");
    run_->add_option("--clock", clock_, "with --processes: lockstep | realtime")
        ->check(CLI::IsMember({"realtime", "lockstep"}))
        ->capture_default_str();
    run_->add_option("--record", record_,
                     "with --processes: record every channel to this LCM log (see --recorder)")->check(output_file());
    run_->add_option("--lcm-url", lcm_url_, "with --processes: LCM URL (default: LCM's default)");
    run_->add_option("--key", key_,
                     "with --processes: the rig's key (nomoto keygen FILE), given to every process started (the "
                     "bridge and the recorder too): every message signed and verified; the recording is read with it");
    run_->add_option("--recorder", recorder_,
                     "with --record: nomoto-record (handshake recorder, the default in lockstep: no gaps at any "
                     "speed) | lcm-logger (the stock logger, the default in realtime)")
        ->check(CLI::IsMember({"nomoto-record", "lcm-logger"}));
    run_->add_option("--max-rate", max_rate_,
                     "with --processes --clock lockstep: pace to this many steps/s (0: as fast as the messages go)")
        ->capture_default_str();
    run_->add_option("--timeout", timeout_, "with --processes: input timeout of each process [s]")
        ->check(number_in(0, 3600, true))
        ->capture_default_str();
    run_->add_option("--nmea", nmea_, "with --processes: start nomoto-nmea with these flags too, e.g. "
                                      "'--udp 127.0.0.1:10110' (README, \"Marine equipment\")");
    run_->add_flag("--wait-nmea", wait_nmea_,
                   "with --processes --clock lockstep: the ship also waits for the NMEA_ACK of a nomoto-nmea started "
                   "on its own (--nmea gives it for the bridge it starts)");
    add_progress_flag(run_, progress_);
    return run_;
  }

  int run() override {
    plugins_.load();
    return processes_ ? run_processes_() : run_in_process();
  }

  /// The recording as the instruments would give it: noise (seeded) and a compass.
  void measure(TimeSeries& ts) const {
    std::mt19937 gen(seed_);
    add_instrument_noise(ts, {heading_noise_, yaw_rate_noise_, compass_}, gen);
  }

 private:
  /// --nmea's flags (split at blanks) to *flags, and the bridge's options as
  /// the bridge will parse them with what run adds (nmea_args.hpp): checked
  /// before anything starts. The gear's travel `max_deg` bounds its ROR
  /// unless the flags say --max-rudder-deg. No --nmea: no flags, no command port.
  NmeaNodeOptions bridge_options(double max_deg, std::vector<std::string>* flags) const {
    if (nmea_.empty()) return {};
    std::istringstream in(nmea_);
    for (std::string tok; in >> tok;) flags->push_back(tok);
    std::vector<std::string> as_given = *flags;
    as_given.insert(as_given.end(), {"--clock", clock_, "--dt", flag_number(dt_), "--timeout", flag_number(timeout_)});
    if (!lcm_url_.empty()) as_given.insert(as_given.end(), {"--lcm-url", lcm_url_});
    bool given = false;
    NmeaNodeOptions o = parse_nmea_flags(as_given, "--nmea", &given);
    if (!given) {
      flags->insert(flags->end(), {"--max-rudder-deg", flag_number(max_deg)});
      o.max_rudder_deg = max_deg;
    }
    return o;
  }

  /// The flags every process gets: clock, tick, timeout, and the rig's key
  /// (read here: a bad key file is refused before anything starts).
  std::vector<std::string> common_flags(ProcessRun* r, std::shared_ptr<const SigningKey>* key) const {
    std::vector<std::string> common = {"--clock", clock_, "--dt", flag_number(dt_), "--timeout", flag_number(timeout_)};
    if (!key_.empty()) {
      *key = read_key_option(key_);
      r->key_file = std::filesystem::absolute(key_).string();
      common.insert(common.end(), {"--key", r->key_file});
    }
    return common;
  }

  /// What --processes does not do, refused before anything is built.
  void refuse_for_processes_() const {
    if (!programme_.empty()) throw CLI::ValidationError("run", "--processes runs an autopilot law, not a programme");
    if (!param_at_.empty())
      throw CLI::ValidationError("--param-at", "changes the ship's model mid-run in process only: not over --processes yet");
    if (switching_ == "continuous")
      throw CLI::ValidationError("run", "--processes samples the law at the ticks: --switching sampled");
    if (!record_.empty() && std::filesystem::exists(record_))
      throw CLI::ValidationError("--record", record_ + " exists: a recording is never overwritten (remove it or name another)");
  }

  int run_processes_() {
    refuse_for_processes_();
    const Ship ship = ship_.build();  // validate here, before starting anything
    const GearParams gear = effective_gear(ship);
    bool from_ship = false;
    const LawSpec law = law_.resolve(ship, law_opt_->count() > 0, &from_ship);
    std::vector<std::string> nmea_flags;
    const NmeaNodeOptions bridge = bridge_options(gear.max_deg, &nmea_flags);
    const bool commanded = bridge.command_port >= 0;  // the bridge commands the rudder: no autopilot
    if (law_opt_->count() == 0 && !from_ship && !commanded)  // as in process: no law is assumed
      throw CLI::ValidationError("run", "give --law L (or a ship file with [pilot]): --processes runs an autopilot law");
    if (from_ship) std::fprintf(stderr, "run: the ship file's [pilot]: %s\n", law.describe().c_str());
    const auto made = law.make();  // validate the law's options before starting anything
    warn_beyond_gear(law, gear);
    loop_options(dt_, duration_, heading0_, setpoint_);  // (checked before anything starts)
    const auto num = flag_number;
    ProcessRun r;
    r.lcm_url = lcm_url_;
    r.record = record_;
    // --csv without --record: the run is recorded to a temporary log, converted, and the log removed
    TempDir scratch;
    if (record_.empty() && !csv_.empty()) {
      r.record = scratch.make() + "/run.lcmlog";
      r.record_is_temporary = true;
    }
    std::shared_ptr<const SigningKey> key;
    const std::vector<std::string> common = common_flags(&r, &key);
    r.recorder = !recorder_.empty() ? recorder_ : (clock_ == "lockstep" ? "nomoto-record" : "lcm-logger");
    if (r.recorder == "nomoto-record" && clock_ != "lockstep")
      throw CLI::ValidationError("run", "nomoto-record's handshake needs --clock lockstep; use --recorder lcm-logger");
    r.ship_argv = ship_.argv();
    for (const auto& p : plugins_.paths)  // the ship integrates the model: it loads the effects' plugins
      r.ship_argv.insert(r.ship_argv.end(), {"--plugin", std::filesystem::absolute(p).string()});
    // the ship waits for the recorder's ack of each tick, for --csv's temporary
    // recording too (without it, under load LCM's queue dropped states: a CSV
    // of 1,156 of 1,201 rows)
    if (!r.record.empty() && r.recorder == "nomoto-record") r.ship_argv.push_back("--wait-recorder");
    r.ship_argv.insert(r.ship_argv.end(), common.begin(), common.end());
    // the integrator the in-process loop would choose for this law (parity)
    r.ship_argv.insert(r.ship_argv.end(),
                       {"--integrator", method_name(closed_loop_method(*made))});
    r.ship_argv.insert(r.ship_argv.end(),
                       {"--duration", num(duration_), "--heading0", num(heading0_), "--max-rate", num(max_rate_)});
    r.gear_argv = common;
    r.gear_argv.insert(r.gear_argv.end(), {"--max-deg", num(gear.max_deg), "--rate-degps", num(gear.rate_degps),
                                           "--lag-s", num(gear.lag_s), "--deadzone-deg", num(gear.deadzone_deg)});
    if (!nmea_.empty()) {
      r.nmea_argv = nmea_flags;
      r.nmea_commands = commanded;
      r.nmea_line = bridge.pty || !bridge.serial.empty();
      r.nmea_argv.insert(r.nmea_argv.end(), common.begin(), common.end());
      if (clock_ == "lockstep") r.ship_argv.push_back("--wait-nmea");  // every tick's sentences written, however slow the line
    } else if (wait_nmea_ && clock_ == "lockstep") {
      r.ship_argv.push_back("--wait-nmea");  // a bridge of the user's own, already running
    }
    r.pilot_argv = common;
    const auto law_flags = LawArgs::argv(law);
    r.pilot_argv.insert(r.pilot_argv.end(), law_flags.begin(), law_flags.end());
    r.pilot_argv.insert(r.pilot_argv.end(), {"--setpoint", num(std::isfinite(setpoint_) ? setpoint_ : heading0_),
                                             "--max-rudder-deg", num(gear.max_deg)});
    std::printf("%s\n", ship.describe().c_str());
    if (r.nmea_commands)
      std::printf("processes over LCM (%s), %s clock; the rudder commanded by a heading control system through "
                  "nomoto-nmea (no nomoto-pilot)\n",
                  lcm_url_.empty() ? "LCM's default URL" : lcm_url_.c_str(), clock_.c_str());
    else
      std::printf("three processes over LCM (%s), %s clock, law %s\n",
                  lcm_url_.empty() ? "LCM's default URL" : lcm_url_.c_str(), clock_.c_str(), law.describe().c_str());
    install_stop_handlers();
    std::fflush(stdout);
    // a realtime run takes its ship time in wall time: say how far it is
    Progress bar("run", progress_);
    if (clock_ == "realtime")
      r.on_wait = [&](double wall) {
        const auto done = static_cast<size_t>(std::min(wall, duration_));
        bar.update(done, static_cast<size_t>(std::ceil(duration_)), "s of ship time");
      };
    const int rc = run_processes(r);
    bar.finish();
    if (rc == 0 && !r.record.empty()) {
      LogReadReport rep;
      auto ts = read_lcm_log(r.record, {}, &rep, key);
      if (rep.incomplete())
        throw FlawedLog("the recording " + r.record + " is not whole: " + rep.summary());
      if (key) std::printf("  %s\n", rep.signatures().c_str());
      if (ts.size() == 0) throw std::runtime_error("the recording " + r.record + " holds no tick of the ship");
      std::printf("  %zu ticks %s; final heading %.3f deg\n", ts.size(), r.record_is_temporary ? "run" : "recorded",
                  ts.heading_deg.back());
      if (!csv_.empty()) {
        measure(ts);
        write_csv(ts, csv_);
        std::printf("wrote %zu rows to %s\n", ts.size(), csv_.c_str());
      }
    }
    return rc;
  }

  int run_in_process() {
    if (!key_.empty()) throw CLI::ValidationError("--key", "signs the messages of the processes: give --processes");
    // everything is checked before the first line of the report
    const Ship ship = ship_.build();
    LoopOptions o = loop_options(dt_, duration_, heading0_, setpoint_);
    o.switching = switching_ == "continuous" ? Switching::kContinuous : Switching::kSampled;
    o.param_changes = param_changes(ship_, ship, param_at_);
    validate_loop_options(o);
    const GearParams gear = effective_gear(ship);
    bool from_ship = false;
    const LawSpec law = law_.resolve(ship, law_opt_->count() > 0, &from_ship);
    const bool law_given = law_opt_->count() > 0 || from_ship;
    std::unique_ptr<Programme> p;
    std::unique_ptr<Law> l;
    if (!programme_.empty()) {
      const double d0 = amplitude_ * kRad;
      // default ramp or impulse width: the gear's full rate
      const double ramp = std::isfinite(t1_) ? t1_ : std::abs(amplitude_) / gear.rate_degps;
      const double width = std::isfinite(t1_) ? t1_ : M_PI * std::abs(amplitude_) / gear.rate_degps;
      if (programme_ == "step") p = std::make_unique<StepProgramme>(d0, ramp);
      if (programme_ == "trapezoid") p = std::make_unique<TrapezoidProgramme>(d0, ramp, t2_);
      if (programme_ == "sine") p = std::make_unique<SineProgramme>(d0, period_);
      if (programme_ == "cosine") p = std::make_unique<CosineImpulseProgramme>(d0, width);
      check_programme(*p, gear);
    } else {
      if (!law_given) throw CLI::ValidationError("run", "give --law L or --programme P (or a ship file with [pilot])");
      l = law.make();
      warn_beyond_gear(law, gear);
    }
    std::printf("%s\n", ship.describe().c_str());
    LoopResult res;
    if (p) {
      std::printf("programme %s, delta0 = %g deg\n", programme_.c_str(), amplitude_);
      res = run_programme(ship, *p, o);
    } else {
      std::printf("law %s, %s switching%s\n", law.describe().c_str(), switching_.c_str(),
                  from_ship ? " (the ship file's [pilot])" : "");
      res = run_law(ship, *l, o);
    }
    auto& ts = res.series;
    std::printf("ran %ld ticks of %g s (%g s of ship time): %ld solver steps (%s), %ld re-initialisations\n",
                res.stats.ticks, dt_, ts.t_s.back(), res.stats.steps, res.stats.integrator.c_str(), res.stats.reinits);
    if (law.law == "hysteresis" && programme_.empty()) print_relay_summary(ts, res.stats.switch_times_s, law);
    std::printf("  final: heading %.3f deg, yaw rate %.4f deg/s, rudder %.3f deg\n", ts.heading_deg.back(),
                ts.yaw_rate_degps.back(), ts.rudder_deg.back());
    if (!csv_.empty()) {
      measure(ts);
      write_csv(ts, csv_);
      std::printf("wrote %zu rows to %s\n", ts.size(), csv_.c_str());
    }
    return 0;
  }

  /// A relay asking more rudder than the gear has is run as asked, saturated: say so.
  static void warn_beyond_gear(const LawSpec& law, const GearParams& gear) {
    if (law.law == "hysteresis" && law.get("delta") > gear.max_deg)
      std::fprintf(stderr,
                   "nomoto: warning: delta* = %g deg exceeds the gear's max_deg = %g deg: the rudder saturates at "
                   "%g deg\n",
                   law.get("delta"), gear.max_deg, gear.max_deg);
  }

  void print_relay_summary(const TimeSeries& ts, const std::vector<double>& switches, const LawSpec& law) const {
    if (switches.empty()) return;
    const double psi_star = std::isfinite(law.get("psi")) ? law.get("psi") : law.get("delta");
    const auto s = summarize_relay_run(ts, switches, psi_star, heading0_);
    std::printf("  rudder reversals at t =");
    for (size_t i = 0; i < switches.size() && i < 8; ++i) std::printf(" %.1f", switches[i]);
    std::printf("%s s\n", switches.size() > 8 ? " ..." : "");
    for (size_t i = 0; i < s.overshoot_deg.size() && i < 4; ++i)
      std::printf("  overshoot %zu: %.3f deg past psi* = %g deg (heading %+.3f deg at t = %.1f s)\n", i + 1,
                  s.overshoot_deg[i], psi_star, s.extreme_deg[i], s.extreme_t_s[i]);
    // zigzag and imo measure past the heading at the first reversal, which a
    // sampled relay reaches a tick after psi*: say why their numbers differ
    const double at = std::abs(heading_at(ts, switches[0]) - heading0_);
    if (!s.overshoot_deg.empty() && std::abs(at - psi_star) >= 0.0005)
      std::printf("  (nomoto zigzag and imo measure overshoots past the heading at the first reversal, %.3f deg, with\n"
                  "  the peaks between the ticks: the relay reverses at the first tick past psi*, so theirs are\n"
                  "  %.3f deg smaller)\n",
                  at, at - psi_star);
    if (std::isfinite(s.period_s)) std::printf("  period (last full cycle): %.2f s\n", s.period_s);
  }

  /// The heading at time `t` [deg], linear between the ticks.
  static double heading_at(const TimeSeries& ts, double t) {
    size_t k = 1;
    while (k + 1 < ts.size() && ts.t_s[k] < t) ++k;
    if (ts.size() < 2) return ts.heading_deg.empty() ? NAN : ts.heading_deg[0];
    const double w = (t - ts.t_s[k - 1]) / (ts.t_s[k] - ts.t_s[k - 1]);
    return ts.heading_deg[k - 1] + w * (ts.heading_deg[k] - ts.heading_deg[k - 1]);
  }

  CLI::App* run_ = nullptr;
  CLI::Option* law_opt_ = nullptr;
  ShipArgs ship_;
  PluginArgs plugins_;
  double heading_noise_ = 0.0, yaw_rate_noise_ = 0.0;
  unsigned seed_ = 1;
  bool compass_ = false;
  LawArgs law_;
  std::string programme_, csv_, switching_ = "sampled", record_, lcm_url_, clock_ = "lockstep", recorder_, nmea_;
  std::string key_;
  std::vector<std::string> param_at_;
  bool wait_nmea_ = false;
  bool processes_ = false, progress_ = false;
  double setpoint_ = NAN;
  double amplitude_ = 10.0, period_ = 60.0, t1_ = NAN, t2_ = 60.0;
  double duration_ = 600.0, dt_ = 0.1, heading0_ = 0.0, max_rate_ = 0.0, timeout_ = 1.0;
};

}  // namespace

NOMOTO_REGISTER_VERB(run, 10, RunVerb);

}  // namespace nomoto::cli
