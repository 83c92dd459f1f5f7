// nomoto watch: a fitted model (fit --json, diagnosis.json or a ship file)
// beside recordings replayed as if live: a change detected (a Kalman filter
// on the model, a CUSUM on its innovations' scores) and named (the window
// since it began fitted with the catalog's candidates).
//
//   MODEL --> load_fitted_model --> watch_series(each recording) --> alarms: table, JSON, PNG
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "../verb.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/report/plot.hpp"
#include "nomoto/report/watch_json.hpp"
#include "nomoto/watch/watch.hpp"

namespace nomoto::cli {
namespace {

/// printf into a string.
template <typename... A>
std::string pf(const char* f, A... a) {
  char b[512];
  std::snprintf(b, sizeof b, f, a...);
  return b;
}

std::string describe_params(const WatchAlarm& a) {
  std::string s;
  for (const auto& p : a.params)
    s += pf("%s%s.%s = %.4g [%.4g, %.4g]", s.empty() ? "" : ", ", p.block.c_str(), p.name.c_str(), p.value,
             p.ci95_low, p.ci95_high);
  return s;
}

class WatchVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* c = app.add_subcommand("watch", "a fitted model beside recordings replayed as if live: a change in the "
                                          "ship detected and named (a helm, K, a sensor delay)");
    c->add_option("model", model_, "fit --json file, diagnosis.json or ship file (.toml)")->required();
    c->add_option("files", files_, "recordings: CSV, LCM log or NMEA 0183 log")->required();
    c->add_option("--json", json_, "write the alarms as JSON here ('-': stdout only JSON)")->check(output_file());
    c->add_option("--plot", plot_, "the test's statistic with its threshold and the alarms (PNG)")
        ->check(output_file());
    c->add_option("--false-alarms-per-day", o_.false_alarms_per_day,
                  "the false-alarm rate the threshold is set for, per 24 h of sea time")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    c->add_option("--warm-up", o_.warm_up_s, "the seaway's statistics are measured on the first this many seconds")
        ->check(CLI::Range(120.0, 1e6))
        ->capture_default_str();
    c->add_option("--block", o_.block_s, "the test's block [s]: the scores are summed over blocks of this length")
        ->check(CLI::Range(0.5, 600.0))
        ->capture_default_str();
    c->add_option("--k", o_.cusum_k, "the CUSUM's reference value, in whitened block units")
        ->check(CLI::Range(0.05, 5.0))
        ->capture_default_str();
    c->add_option("--process-noise", o_.process_noise_deg,
                  "the filter's process noise: a white equivalent rudder angle per sample [deg]")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    plugins_.add(c);
    key_.add(c);
    return c;
  }

  int run() override {
    plugins_.load();
    // (a ship file by its bare name, looked up as --ship is)
    const bool ship = model_.size() > 5 && model_.compare(model_.size() - 5, 5, ".toml") == 0;
    const FittedModel m = load_fitted_model(ship && !std::filesystem::exists(model_) ? find_ship_file(model_) : model_);
    const auto series = read_recordings(files_, key_.get());
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "watching with %s (%s), %g false alarms per day\n", m.spec.c_str(), model_.c_str(),
                 o_.false_alarms_per_day);
    std::vector<WatchResult> results;
    nlohmann::json alarms = nlohmann::json::array(), files = nlohmann::json::array();
    for (size_t f = 0; f < series.size(); ++f) {
      WatchResult r;
      try {
        r = watch_series(series[f], m.spec, m.params, o_);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(files_[f] + ": " + e.what());
      }
      for (auto& a : r.alarms) a.file = files_[f];
      const double hours = r.t_s.size() > 1 ? (r.t_s.back() - r.t_s.front()) / 3600 : 0;
      std::fprintf(out, "  %s: %.2f h, threshold %.3f, %zu alarm%s\n", files_[f].c_str(), hours, r.threshold,
                   r.alarms.size(), r.alarms.size() == 1 ? "" : "s");
      for (const auto& a : r.alarms) {
        std::fprintf(out, "    t = %.1f s: %s (began %.1f s, detected %.1f s, statistic %.2f)%s%s\n", a.t_s,
                     a.effect.c_str(), a.began_s, a.detected_s, a.statistic, a.params.empty() ? "" : ": ",
                     describe_params(a).c_str());
        alarms.push_back(to_json(a));
      }
      files.push_back({{"file", files_[f]}, {"threshold", r.threshold}, {"hours", hours}});
      results.push_back(std::move(r));
    }
    nlohmann::json j = {{"model", to_json(m, model_)},
                        {"false_alarms_per_day", o_.false_alarms_per_day},
                        {"test", {{"kind", "two-sided CUSUM on whitened innovation scores"},
                                  {"block_s", o_.block_s},
                                  {"k", o_.cusum_k},
                                  {"warm_up_s", o_.warm_up_s}}},
                        {"files", files},
                        {"alarms", alarms}};
    if (!json_.empty()) write_json(j, json_);
    if (!plot_.empty()) plot(results, out);
    return 0;
  }

 private:
  void plot(const std::vector<WatchResult>& results, FILE* out) const {
    Gnuplot g(plot_, 1100, 500);
    std::string cmd = "plot ";
    for (size_t f = 0; f < results.size(); ++f) {
      const auto& r = results[f];
      // (one point a second: an hour at 10 Hz is 36,000 samples)
      std::vector<double> t, s;
      for (size_t i = 0; i < r.t_s.size(); i += 10) {
        t.push_back(r.t_s[i]);
        s.push_back(r.statistic[i]);
      }
      g.data("s" + std::to_string(f), {t, s});
      cmd += pf("%s$s%zu using 1:2 with lines title %s", f ? ", " : "", f,
                 Gnuplot::quote(std::filesystem::path(files_[f]).filename().string()).c_str());
      for (const auto& a : r.alarms) {
        g.line(pf("set arrow from %g, graph 0 to %g, graph 1 nohead lc rgb 'red' dt 2", a.t_s, a.t_s));
        g.line(pf("set label %s at %g, graph 0.95 rotate by 90 right tc rgb 'red'",
                       Gnuplot::quote(a.effect).c_str(), a.t_s));
      }
    }
    const double h = results.empty() ? 0 : results.front().threshold;
    g.line("set grid\nset xlabel 't [s]'\nset ylabel 'CUSUM statistic'");
    g.line("set title " + Gnuplot::quote(pf("nomoto watch: %s, threshold %.2f (%g false alarms/day)",
                                             model_.c_str(), h, o_.false_alarms_per_day)));
    g.line(cmd + pf(", %g with lines lc rgb 'black' dt 3 title 'threshold'", h));
    if (g.run()) std::fprintf(out, "plot: %s\n", plot_.c_str());
  }

  std::string model_, json_, plot_;
  std::vector<std::string> files_;
  WatchOptions o_;
  PluginArgs plugins_;
  KeyArg key_;
};

}  // namespace

NOMOTO_REGISTER_VERB(watch, 49, WatchVerb);

}  // namespace nomoto::cli
