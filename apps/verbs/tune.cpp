// nomoto tune: a heading autopilot designed for an identified ship (a fit's
// JSON, a diagnosis.json or a ship file): the closed form from its indices,
// refined on Koyama's criterion in seeded seas, checked for limit cycles,
// margins and a course change; written as a ship file's [pilot] section,
// with the before/after course-keeping table on the same seas.
//
//   MODEL --> ship_of_model --> tune_autopilot (closed form, Nelder-Mead on evaluate_law, checks)
//         --> evaluate_law of each row on the report's seas --> table, [pilot], JSON
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "../cli_common.hpp"
#include "../interrupt.hpp"
#include "../progress.hpp"
#include "../verb.hpp"
#include "nomoto/analysis/tune.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace nomoto::cli {
namespace {

/// A gain as the [pilot] section prints it (6 significant digits).
std::string printed(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// The law as a ship file's [pilot] section (every option, so that a later
/// change of a default does not change the pilot).
std::string pilot_section(const LawSpec& s) {
  std::ostringstream o;
  o << "[pilot]\nlaw = \"" << s.law << "\"\n";
  for (const auto& opt : law_info(s.law).options) o << opt.name << " = " << printed(s.get(opt.name)) << "\n";
  return o.str();
}

/// The law's gains rounded as the [pilot] section prints them, so that the
/// table's tuned row is the law the section gives.
LawSpec as_printed(const LawSpec& s) {
  LawSpec r = s;
  for (auto& [k, v] : r.values) v = std::stod(printed(v));
  return r;
}

class TuneVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* t = app.add_subcommand("tune", "a heading autopilot designed for the identified ship: closed form from K "
                                         "and T, refined on Koyama's criterion in seeded seas, checked");
    t->add_option("model", model_, "fit --json file, diagnosis.json or ship file (.toml)")->required();
    t->add_option("--ship", ship_, "ship file whose gear, length, speed, seaway and [pilot] are used (default: the "
                                   "model's own when it is a ship file)");
    t->add_option("--param", params_, "NAME=VALUE override of the ship file (gear.deadzone_deg=0.5, ...)");
    t->add_option("--law", o_.law, "the law to tune: pid | deadband")->check(CLI::IsMember({"pid", "deadband"}))->capture_default_str();
    t->add_option("--sea", sea_, "waves rms_deg=R,omega=W,zeta=Z (default: the ship file's [sea], else "
                                 "rms_deg=2,omega=0.6,zeta=0.1)");
    t->add_option("--wind", wind_, "steady_deg=S,gust_rms_deg=G,gust_tau_s=TAU (default: the ship file's [wind])");
    t->add_option("--sensor-noise", noise_, "heading_deg=H,yaw_rate_degps=R (default: the ship file's)");
    t->add_option("--lambda", o_.lambda, "Koyama's weight of the rudder: J = <e^2> + lambda <delta^2> [deg^2]")
        ->capture_default_str();
    t->add_option("--tradeoff", tradeoff_, "more lambdas, each tuned: the trade-off curve (RMS heading vs RMS rudder)")
        ->delimiter(',');
    t->add_option("--max-at-rate", max_rate_pct_, "share of the time the rudder may move at the gear's rate [%]")
        ->capture_default_str();
    t->add_option("--change", o_.change_deg, "the course change checked [deg]")->capture_default_str();
    t->add_option("--max-overshoot", o_.max_overshoot_deg, "its overshoot allowed [deg]")->capture_default_str();
    t->add_option("--change-time", o_.max_change_time_s,
                  "time by which it must be within 1 deg of the new course [s] (default: 1.25 x the closed form's)");
    t->add_option("--evaluations", o_.max_evaluations, "candidates the refinement may try (0: the closed form only)")
        ->check(CLI::Range(0, 10000))
        ->capture_default_str();
    t->add_option("--train-seeds", o_.seeds, "seas of the refinement (seeds from --train-seed)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    t->add_option("--train-seed", o_.seed, "first seed of the refinement's seas (not the table's)")->capture_default_str();
    t->add_option("--train-duration", o_.duration_s, "each refinement run [s]")->capture_default_str();
    t->add_option("--seeds", seeds_, "seas of the before/after table: the sea's seed and the N - 1 after it")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str();
    t->add_option("--duration", duration_, "each table run [s]")->capture_default_str();
    t->add_option("--skip", o_.skip_s, "settling time left out of the statistics [s]")->capture_default_str();
    t->add_option("--dt", o_.dt, "control period [s]")->capture_default_str();
    t->add_option("--baseline", baselines_, "'NAME: --law L OPTIONS', repeatable: rows of the table beside the "
                                            "ship's [pilot], the closed form and the tuned law");
    t->add_option("--out", out_, "write the [pilot] section here (else it is printed)")->check(output_file());
    t->add_option("--json", json_, "write the result as JSON here ('-': stdout only JSON)")->check(output_file());
    add_progress_flag(t, progress_);
    plugins_.add(t);
    return t;
  }

  int run() override {
    plugins_.load();
    if (!(o_.skip_s >= 0 && o_.skip_s < std::min(duration_, o_.duration_s)))
      throw CLI::ValidationError("--skip", "must be >= 0 and below --duration and --train-duration");
    if (!(o_.lambda >= 0)) throw CLI::ValidationError("--lambda", "must be >= 0");
    for (double l : tradeoff_)
      if (!(l >= 0)) throw CLI::ValidationError("--tradeoff", "lambdas must be >= 0");
    if (!(max_rate_pct_ >= 0 && max_rate_pct_ <= 100)) throw CLI::ValidationError("--max-at-rate", "must be in [0, 100] %");
    o_.max_rate_frac = max_rate_pct_ / 100;
    std::vector<NamedLaw> rows;
    for (const auto& b : baselines_) rows.push_back(parse_named_law(b, "--baseline"));

    FittedModel fitted;
    Ship ship = ship_of_model(model_, ship_, params_, &fitted);
    std::vector<std::string> defaults;
    if (!sea_.empty() || !wind_.empty() || !noise_.empty()) {
      try {
        if (!sea_.empty()) apply_sea_spec(ship.sea, "sea", sea_);
        if (!wind_.empty()) apply_sea_spec(ship.sea, "wind", wind_);
        if (!noise_.empty()) apply_sea_spec(ship.sea, "sensor_noise", noise_);
      } catch (const std::invalid_argument& e) {
        throw CLI::ValidationError("--sea", e.what());
      }
    } else if (!ship.sea.any()) {
      ship.sea.wave_rms_deg = 2, ship.sea.wave_omega_radps = 0.6, ship.sea.wave_zeta = 0.1;
      defaults.push_back("waves 2 deg RMS at 0.6 rad/s (zeta 0.1) as an equivalent rudder angle");
    }
    const GearParams gear = effective_gear(ship);
    // Ctrl-C: the library cannot be asked to stop, so it exits at once, saying where it was
    Interrupt interrupt("tune", false);
    // (said from here, before the header a test waits for: no window where the words are other)
    interrupt.doing("refining the " + o_.law + " law on " + std::to_string(o_.seeds) + " seas: nothing written (a "
                    "tune is written only when it has ended)");
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "tune %s for %s (%s)\n", o_.law.c_str(), fitted.spec.c_str(), model_.c_str());
    std::fprintf(out, "  gear: max %s deg, rate %s deg/s, backlash %s deg, lag %s s; control period %s s\n",
                 cell(gear.max_deg, 4).c_str(), cell(gear.rate_degps, 4).c_str(), cell(gear.deadzone_deg, 3).c_str(),
                 cell(gear.lag_s, 3).c_str(), cell(o_.dt, 3).c_str());
    std::fprintf(out, "  seaway: %s%s; Koyama's J = <e^2> + %s <delta^2> [deg^2]\n", ship.sea.describe().c_str(),
                 defaults.empty() ? "" : " (the default)", cell(o_.lambda, 4).c_str());
    const std::string model_warning = fitted.model_error_warning();
    if (!model_warning.empty())
      std::fprintf(out, "  warning: %s; the tuned law and its margins are for the model, not for the ship it "
                        "does not explain\n", model_warning.c_str());
    std::fflush(out);

    Progress bar("tune", progress_);
    bar.update(0, 1, "the closed form and its refinement");
    const TuneResult r = tune_autopilot(ship, o_);
    interrupt.doing("running the before/after table: nothing written (a tune is written only when it has ended)");
    const LawSpec tuned = as_printed(r.tuned.law);
    std::fprintf(out, "closed form: %s\n  %s\n", r.design_note.c_str(), r.closed_form.law.describe().c_str());
    std::fprintf(out, "refined on %d sea%s of %s s (seeds from %llu): %d candidates\n", o_.seeds, o_.seeds == 1 ? "" : "s",
                 cell(o_.duration_s, 5).c_str(), static_cast<unsigned long long>(o_.seed), r.evaluations);
    std::fprintf(out, "  constraints: at the gear's rate <= %s %% of the time; a %s deg course change in calm water "
                      "with overshoot <= %s deg, within 1 deg by %s s\n",
                 cell(100 * o_.max_rate_frac, 3).c_str(), cell(o_.change_deg, 3).c_str(),
                 cell(o_.max_overshoot_deg, 3).c_str(), cell(r.change_time_limit_s, 4).c_str());
    std::fprintf(out, "  J: closed form %s deg^2%s -> tuned %s deg^2%s\n", cell(r.closed_form.cost, 4).c_str(),
                 r.closed_form.feasible ? "" : (" (" + r.closed_form.violated + ")").c_str(),
                 cell(r.tuned.cost, 4).c_str(), r.tuned.feasible ? "" : (" (" + r.tuned.violated + ")").c_str());
    std::fprintf(out, "  %s\n", tuned.describe().c_str());
    if (!r.tuned.feasible)
      std::fprintf(out, "WARNING: no candidate meets the constraints (%s): the law above is the least wrong, not a "
                        "design\n", r.tuned.violated.c_str());
    print_checks(out, r);
    bar.finish();

    const nlohmann::json jrows = table(out, ship, r, tuned, rows);
    const nlohmann::json curve = tradeoff(out, ship, r);
    const std::string section = pilot_section(tuned);
    if (!out_.empty()) {
      std::ofstream f(out_);
      f << "# nomoto tune " << model_ << ": " << tuned.describe() << "\n" << section;
      if (!f) throw std::runtime_error("cannot write " + out_);
      std::fprintf(stderr, "wrote %s\n", out_.c_str());
    } else {
      std::fprintf(out, "%s", section.c_str());
    }
    if (!json_.empty()) {
      nlohmann::json j = {{"model", fitted.spec},
                          {"source", model_},
                          {"law", o_.law},
                          {"lambda", o_.lambda},
                          {"seaway", ship.sea.describe()},
                          {"closed_form", {{"note", r.design_note}, {"law", law_json(r.closed_form.law)}}},
                          {"tuned", law_json(tuned)},
                          {"feasible", r.tuned.feasible},
                          {"evaluations", r.evaluations},
                          {"change_time_limit_s", num_or_null(r.change_time_limit_s)},
                          {"table", jrows},
                          {"tradeoff", curve},
                          {"checks", checks_json(r)},
                          {"pilot_section", section},
                          {"model_warning", model_warning.empty() ? nlohmann::json() : nlohmann::json(model_warning)}};
      write_json(j, json_);
    }
    return 0;
  }

 private:
  /// The before/after table, on the report's seas (the refinement's are others).
  nlohmann::json table(FILE* out, const Ship& ship, const TuneResult& r, const LawSpec& tuned,
                       const std::vector<NamedLaw>& rows) const {
    TuneOptions table = o_;
    table.seeds = seeds_;
    table.seed = ship.sea.seed;
    table.duration_s = duration_;
    std::vector<NamedLaw> all;
    if (ship.pilot.given()) {
      LawSpec s;
      s.law = ship.pilot.law, s.values = ship.pilot.options;
      all.push_back({"before", s});
    }
    all.insert(all.end(), rows.begin(), rows.end());
    all.push_back({"closed-form", r.closed_form.law});
    all.push_back({"tuned", tuned});
    std::fprintf(out, "course keeping, %d sea%s of %s s from seed %llu (the same for every row), statistics after %s s:\n",
                 seeds_, seeds_ == 1 ? "" : "s", cell(duration_, 5).c_str(), static_cast<unsigned long long>(table.seed), cell(o_.skip_s, 4).c_str());
    std::fprintf(out, "  %-12s %12s %11s %10s %12s %11s %11s\n", "law", "RMS heading", "RMS rudder", "at rate",
                 "J [deg^2]", "overshoot", "to 1 deg");
    nlohmann::json jrows = nlohmann::json::array();
    bool starred = false;
    for (const auto& row : all) {
      const TuneEvaluation e = evaluate_law(ship, row.law, table, r.change_time_limit_s);
      starred = starred || (!e.feasible && std::isfinite(e.cost));
      if (!std::isfinite(e.cost)) {
        std::fprintf(out, "  %-12s %s\n", row.name.c_str(), e.violated.c_str());
      } else {
        std::fprintf(out, "  %-12s %8s deg %7s deg %8s %% %12s %7s deg %9s s%s\n", row.name.c_str(),
                     cell(e.keep.rms_heading_deg, 4).c_str(), cell(e.keep.rms_rudder_deg, 4).c_str(),
                     cell(100 * e.keep.rate_limited_frac, 3).c_str(), cell(e.cost, 4).c_str(),
                     cell(e.overshoot_deg, 3).c_str(), cell(e.change_time_s, 4).c_str(), e.feasible ? "" : "  *");
      }
      std::fprintf(out, "  %-12s %s\n", "", row.law.describe().c_str());
      jrows.push_back(row_json(row.name, e));
    }
    if (starred) std::fprintf(out, "  (* outside the constraints)\n");

    return jrows;
  }
  /// --tradeoff: each lambda tuned, on the refinement's seas.
  nlohmann::json tradeoff(FILE* out, const Ship& ship, const TuneResult& r) const {
    nlohmann::json curve = nlohmann::json::array();
    if (!tradeoff_.empty()) {
      std::fprintf(out, "trade-off (each lambda tuned, on the refinement's seas):\n  %8s %12s %11s  %s\n", "lambda",
                   "RMS heading", "RMS rudder", "law");
      for (double l : tradeoff_) {
        TuneOptions ol = o_;
        ol.lambda = l;
        ol.max_change_time_s = r.change_time_limit_s;
        const TuneResult rl = tune_autopilot(ship, ol);
        std::fprintf(out, "  %8s %8s deg %7s deg  %s%s\n", cell(l, 4).c_str(), cell(rl.tuned.keep.rms_heading_deg, 4).c_str(),
                     cell(rl.tuned.keep.rms_rudder_deg, 4).c_str(), as_printed(rl.tuned.law).describe().c_str(),
                     rl.tuned.feasible ? "" : "  (outside the constraints)");
        nlohmann::json c = row_json("lambda", rl.tuned);
        c["lambda"] = l;
        curve.push_back(c);
      }
    }

    return curve;
  }
  static nlohmann::json law_json(const LawSpec& s) {
    nlohmann::json j = {{"law", s.law}, {"describe", s.describe()}};
    for (const auto& opt : law_info(s.law).options) j[opt.name] = s.get(opt.name);
    return j;
  }
  static nlohmann::json row_json(const std::string& name, const TuneEvaluation& e) {
    nlohmann::json j = {{"name", name}, {"law", law_json(e.law)}, {"cost_deg2", num_or_null(e.cost)},
                        {"overshoot_deg", num_or_null(e.overshoot_deg)}, {"change_time_s", num_or_null(e.change_time_s)},
                        {"feasible", e.feasible}};
    if (std::isfinite(e.cost)) j["keep"] = to_json(e.keep);
    if (!e.violated.empty()) j["violated"] = e.violated;
    return j;
  }
  static nlohmann::json checks_json(const TuneResult& r) {
    nlohmann::json cycles = nlohmann::json::array();
    for (const auto& c : r.cycles) cycles.push_back(to_json(c));
    return {{"predicted_cycles", cycles},
            {"simulated", to_json(r.simulated)},
            {"simulated_from_deg", r.simulated_from_deg},
            {"limit_cycle", r.limit_cycle()},
            {"phase_margin_deg", num_or_null(r.margins.phase_margin_deg)},
            {"crossover_radps", num_or_null(r.margins.crossover_radps)},
            {"gain_margin_db", num_or_null(r.margins.gain_margin_db)},
            {"phase_crossover_radps", num_or_null(r.margins.phase_crossover_radps)},
            {"overshoot_deg", num_or_null(r.tuned.overshoot_deg)},
            {"change_time_s", num_or_null(r.tuned.change_time_s)},
            {"notes", r.notes}};
  }
  static void print_checks(FILE* out, const TuneResult& r) {
    std::fprintf(out, "checks of the tuned law (calm water, the ship file's gear):\n");
    int stable = 0;
    for (const auto& c : r.cycles)
      if (c.stable) {
        ++stable;
        std::fprintf(out, "  describing function: a limit cycle of %s deg, period %s s\n",
                     cell(rad_to_deg(c.amplitude_rad), 3).c_str(), cell(c.period_s, 4).c_str());
      }
    if (stable == 0) std::fprintf(out, "  describing function: no limit cycle predicted\n");
    std::fprintf(out, "  simulated from %s deg off the course: %s\n", cell(r.simulated_from_deg, 3).c_str(),
                 std::isfinite(r.simulated.period_s)
                     ? ("oscillates, " + cell(r.simulated.amplitude_deg, 3) + " deg, period " + cell(r.simulated.period_s, 4) + " s").c_str()
                     : "settles (no periodic oscillation)");
    const auto& m = r.margins;
    const std::string gain = std::isfinite(m.phase_crossover_radps)
                                 ? "gain margin " + cell(m.gain_margin_db, 3) + " dB at " + cell(m.phase_crossover_radps, 3) + " rad/s"
                                 : "no phase crossing of -180 deg above it (gain margin unbounded)";
    std::fprintf(out, "  linear loop: phase margin %s deg at %s rad/s, %s\n", cell(m.phase_margin_deg, 3).c_str(),
                 cell(m.crossover_radps, 3).c_str(), gain.c_str());
    for (const auto& n : r.notes) std::fprintf(out, "  note: %s\n", n.c_str());
    if (r.limit_cycle())
      std::fprintf(out, "WARNING: the tuned loop oscillates by itself (backlash or dead band with this law): see "
                        "`nomoto stability`\n");
  }

  std::string model_, ship_, sea_, wind_, noise_, out_, json_;
  std::vector<std::string> params_, baselines_;
  std::vector<double> tradeoff_;
  TuneOptions o_;
  double max_rate_pct_ = 5.0;
  int seeds_ = 10;
  double duration_ = 3600.0;
  bool progress_ = false;
  PluginArgs plugins_;
};

}  // namespace

NOMOTO_REGISTER_VERB(tune, 78, TuneVerb);

}  // namespace nomoto::cli
