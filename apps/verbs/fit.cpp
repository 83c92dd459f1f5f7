// nomoto fit: output-error fit of a model spec to recordings, jointly.
//
//   CSV / LCM logs --> fit_model (CVODES sensitivities, Levenberg-Marquardt) --> report, JSON
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "../interrupt.hpp"
#include "../progress.hpp"
#include "../verb.hpp"
#include "compare_report.hpp"
#include "nomoto/ident/compare.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/lcm/log.hpp"

namespace nomoto::cli {
namespace {

class FitVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* fit = app.add_subcommand("fit", "output-error fit of a model to recordings (CSV or LCM log), jointly");
    fit->add_option("files", files_, "recordings: CSV (README, \"Data format\") or LCM log")->required();
    fit->add_option("--model", model_, "model spec, e.g. nomoto1+rudder_bias+cubic_yaw")->capture_default_str();
    fit->add_option("--json", json_, "write the result as JSON here ('-': stdout)")->check(output_file());
    add_progress_flag(fit, progress_);
    fit->add_option("--shooting", shooting_,
                    "auto (single; where it collapses, continuity, then multiple) | single | multiple (segments "
                    "from the measured state) | continuity (segments with estimated states joined by penalties)")
        ->check(CLI::IsMember({"auto", "single", "multiple", "continuity"}))
        ->capture_default_str();
    fit->add_option("--segment", segment_, "multiple shooting (and continuity) segment length [s]")->capture_default_str();
    fit->add_option("--max-iterations", max_iterations_, "Levenberg-Marquardt iterations")->capture_default_str();
    fit->add_option("--fix", fixed_, "hold a parameter at its start value (full name, repeatable)");
    fit->add_option("--start", start_, "start value NAME=VALUE (default: from the data), repeatable");
    fit->add_option("--per-file", per_file_, "estimate this parameter per file (full name, repeatable), "
                                             "e.g. rudder_bias.bias_deg for runs in different wind");
    plugins_.add(fit);
    key_.add(fit);
    fit->add_flag("--no-yaw-rate", no_yaw_rate_, "fit the heading only, even where the yaw rate is recorded");
    fit->add_flag("--ignore-disturbance", ignore_disturbance_,
                  "do not add a recording's disturbance_deg column (a known seaway) to the rudder");
    fit->add_option("--validate", validate_,
                    "recordings to judge the fitted model on (parameters fixed, initial state estimated), "
                    "as nomoto compare does");
    return fit;
  }

  int run() override {
    plugins_.load();
    std::vector<TimeSeries> series;
    series = read_recordings(files_, key_.get());
    FitOptions o;
    o.shooting = shooting_ == "single" ? Shooting::kSingle
                 : shooting_ == "multiple"   ? Shooting::kMultiple
                 : shooting_ == "continuity" ? Shooting::kContinuity
                                             : Shooting::kAuto;
    o.segment_s = segment_;
    o.max_iterations = max_iterations_;
    o.use_yaw_rate = !no_yaw_rate_;
    o.known_disturbance = !ignore_disturbance_;
    o.fixed = fixed_;
    o.per_file = per_file_;
    for (const auto& s : start_) {
      const auto eq = s.find('=');
      if (eq == std::string::npos) throw CLI::ValidationError("--start", "wants NAME=VALUE, got '" + s + "'");
      double v = 0;
      if (const std::string e = number_error(s.substr(eq + 1), false, &v); !e.empty())
        throw CLI::ValidationError("--start", s.substr(0, eq) + ": " + e);
      o.start.push_back({s.substr(0, eq), v});
    }
    Progress bar("fit", progress_);
    // Ctrl-C: stops at the next iteration; a fit not finished is not written (said so, with its last iterate)
    Interrupt interrupt("fit", true);
    std::string last;
    o.progress = [&](int it, const std::string& line) {
      last = line;
      if (bar.mode() == Progress::Mode::kLines) bar.note("fit " + line);
      else bar.update(static_cast<size_t>(it), 0, "iterations (at most " + std::to_string(max_iterations_) + ")");
      Interrupt::poll();
    };
    FitResult r;
    try {
      r = fit_model(series, model_, o);
    } catch (const Interrupted&) {
      bar.finish();
      std::fprintf(stderr, "nomoto fit: interrupted during the fit of %s (%s); nothing written: a fit is written "
                           "only when it has ended\n",
                   model_.c_str(), last.empty() ? "before its first iteration" : ("last iterate: " + last).c_str());
      return Interrupt::exit_code();
    }
    bar.finish();
    for (size_t i = 0; i < r.params.size(); ++i)
      if (!std::isfinite(r.params[i]))
        throw std::runtime_error("the fit of " + model_ + " gave a non-finite " + r.names[i] + " (" + r.termination +
                                 ")");
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s", r.report().c_str());
    std::fflush(out);
    warn_implausible_result(r.names, r.params, NAN, series[0].has_speed() ? series[0].speed_mps.front() : NAN,
                            "the fit of " + model_);
    nlohmann::json j = to_json(r);
    if (!validate_.empty()) {
      std::vector<TimeSeries> held;
      held = read_recordings(validate_, key_.get());
      const Comparison c = compare_model(held, r.model, r.params);
      if (!c.ok) throw std::runtime_error("validation of the fitted " + r.model + ": " + c.note);
      std::fprintf(out, "validation on %zu other file(s):\n", held.size());
      print_comparison(out, c);
      j["validation"] = to_json(c);
    }
    write_json(j, json_);
    return 0;
  }

 private:
  std::vector<std::string> files_;
  std::string model_ = "nomoto1", json_, shooting_ = "auto";
  double segment_ = 30.0;
  int max_iterations_ = 60;
  bool no_yaw_rate_ = false, ignore_disturbance_ = false, progress_ = false;
  std::vector<std::string> fixed_, start_, validate_, per_file_;
  PluginArgs plugins_;
  KeyArg key_;
};

}  // namespace

NOMOTO_REGISTER_VERB(fit, 40, FitVerb);

}  // namespace nomoto::cli
