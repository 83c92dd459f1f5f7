// nomoto imo: the IMO manoeuvring criteria (MSC.137(76)) of a model (a fit's
// JSON, a diagnosis.json or a ship file), each with its limit, pass or fail,
// and from the fit's covariance a 95 % interval and the probability of
// passing (nomoto/analysis/imo.hpp).
//
//   MODEL --> load_fitted_model (+ the ship file's gear, L, V) --> imo_criteria --> table, JSON
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "../cli_common.hpp"
#include "imo_plot.hpp"
#include "../verb.hpp"
#include "nomoto/analysis/imo.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/report/json.hpp"

namespace nomoto::cli {
namespace {

class ImoVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* c = app.add_subcommand("imo", "the IMO manoeuvring criteria (MSC.137(76)) of a model: each value against "
                                        "its limit, with a 95 % interval and the probability of passing from the "
                                        "fit's covariance");
    c->add_option("model", model_, "fit --json file, diagnosis.json or ship file (.toml)")->required();
    c->add_option("--ship", ship_, "ship file whose gear, length and speed are used (default: the model's own "
                                   "when it is a ship file; a bare name is looked up in the installed ships)");
    c->add_option("--length", length_, "ship length L [m] (default: the ship file's length_m)");
    c->add_option("--speed", speed_, "approach speed V [m/s] (default: the ship file's speed_mps)");
    c->add_option("--draws", draws_, "parameter draws from the covariance for the intervals (0: none)")
        ->check(CLI::Range(0, 100000))
        ->capture_default_str();
    c->add_option("--seed", seed_, "seed of the draws")->capture_default_str();
    c->add_option("--json", json_, "write the criteria as JSON here ('-': stdout only JSON)")->check(output_file());
    c->add_option("--plot", plot_, "the estimate's manoeuvres (zigzags, turns and the turning circle's track) as a PNG")
        ->check(output_file());
    plugins_.add(c);
    return c;
  }

  int run() override {
    plugins_.load();
    FittedModel m;
    const Ship ship = ship_of_model(model_, ship_, {}, &m);
    ImoOptions o;
    o.length_m = std::isfinite(length_) ? length_ : ship.length_m;
    o.speed_mps = std::isfinite(speed_) ? speed_ : ship.speed_mps;
    if (!(o.length_m > 0))
      throw CLI::ValidationError("--length", "the criteria are in ship lengths: give --length L [m] (or a ship "
                                             "file with length_m: --ship)");
    if (!(o.speed_mps > 0))
      throw CLI::ValidationError("--speed", "the limits depend on L/V: give --speed V [m/s] (or a ship file with "
                                            "speed_mps: --ship)");
    o.draws = draws_;
    o.seed = seed_;
    o.covariance = m.covariance;
    o.model_warning = m.model_error_warning();
    o.campaign_max_rudder_deg = m.max_abs_rudder_deg;
    o.campaign_max_yaw_rate_degps = m.max_abs_yaw_rate_degps;
    const ImoResult r = imo_criteria(ship, o);

    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "IMO MSC.137(76) criteria of %s (%s), L %s m, V %s m/s, L/V %s s:\n", m.spec.c_str(),
                 model_.c_str(), cell(o.length_m, 4).c_str(), cell(o.speed_mps, 4).c_str(), cell(r.L_over_V_s, 3).c_str());
    const bool intervals = r.draws > 0;
    std::fprintf(out, "  %-72s %9s %8s  %-4s%s\n", "criterion", "value", "limit", "", intervals ? "  95 % interval    P(pass)" : "");
    for (const auto& c : r.criteria) {
      if (!c.assessable) {
        std::fprintf(out, "  %-72s %9s %8s  %-4s  %s\n", c.name.c_str(), "-", (cell(c.limit, 3) + " " + c.unit).c_str(),
                     "n/a", c.reason.c_str());
        continue;
      }
      std::fprintf(out, "  %-72s %9s %8s  %-4s", c.name.c_str(), (cell(c.value, 4) + " " + c.unit).c_str(),
                   (cell(c.limit, 3) + " " + c.unit).c_str(), c.pass ? "pass" : "fail");
      if (intervals) std::fprintf(out, "  %7s - %-7s  %5.1f %%", cell(c.ci_lo, 4).c_str(), cell(c.ci_hi, 4).c_str(), 100 * c.p_pass);
      std::fputc('\n', out);
    }
    for (const auto& c : r.criteria)
      if (c.assessable && !c.reason.empty()) std::fprintf(out, "  %s: %s\n", c.name.c_str(), c.reason.c_str());
    for (const auto& c : r.criteria)
      for (const auto& w : c.warnings) std::fprintf(out, "  warning: %s: %s\n", c.name.c_str(), w.c_str());
    if (!intervals)
      std::fprintf(out, "  no intervals: %s\n",
                   m.covariance.empty() ? "the model carries no covariance (a ship file, or a JSON written before "
                                          "fits carried one): the values are the estimate's alone"
                                        : "--draws 0");
    else
      std::fprintf(out,
                   "  intervals from %d draws of the parameters (seed %u) through the same manoeuvres: the "
                   "parameters' uncertainty alone; they exclude the model's own error\n",
                   r.draws, static_cast<unsigned>(o.seed));

    nlohmann::json crit = nlohmann::json::object();
    for (const auto& c : r.criteria) {
      nlohmann::json j = {{"name", c.name},
                          {"unit", c.unit},
                          {"value", num_or_null(c.value)},
                          {"limit", num_or_null(c.limit)},
                          {"pass", c.assessable ? nlohmann::json(c.pass) : nlohmann::json()},
                          {"p_pass", num_or_null(c.p_pass)},
                          {"ci95", intervals && c.assessable
                                       ? nlohmann::json::array({num_or_null(c.ci_lo), num_or_null(c.ci_hi)})
                                       : nlohmann::json()},
                          {"draws_used", c.draws_used}};
      if (!c.reason.empty()) j["reason"] = c.reason;
      j["warnings"] = c.warnings;
      crit[c.key] = j;
    }
    nlohmann::json j = {{"model", m.spec},
                        {"source", model_},
                        {"length_m", o.length_m},
                        {"speed_mps", o.speed_mps},
                        {"L_over_V_s", num_or_null(r.L_over_V_s)},
                        {"turning_rudder_deg", num_or_null(r.turn_rudder_deg)},
                        {"track", r.speed_note},
                        {"draws", r.draws},
                        {"intervals_exclude_model_error", true},
                        {"model_warning", o.model_warning.empty() ? nlohmann::json() : nlohmann::json(o.model_warning)},
                        {"seed", o.seed},
                        {"criteria", crit}};
    write_json(j, json_);
    if (!plot_.empty()) {
      const auto said = plot_imo(r, o.length_m, o.speed_mps, model_, plot_);
      if (!said.empty()) std::fprintf(stderr, "wrote %s: the limits in red, each value read at a black point:\n", plot_.c_str());
      for (const auto& l : said) std::fprintf(stderr, "  %s\n", l.c_str());
    }
    return 0;
  }

 private:
  std::string model_, ship_, json_, plot_;
  double length_ = NAN, speed_ = NAN;
  int draws_ = 200;
  uint32_t seed_ = 1;
  PluginArgs plugins_;
};

}  // namespace

NOMOTO_REGISTER_VERB(imo, 77, ImoVerb);

}  // namespace nomoto::cli
