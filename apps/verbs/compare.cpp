// nomoto compare: a fitted model (fit --json, diagnosis.json or a ship file)
// against recordings it was not fitted to: parameters fixed, each file's
// initial state estimated; whole-run and per-segment heading errors and the
// fit percentage (NRMSE); --plot draws measured vs model and the residual.
//
//   MODEL file --> load_fitted_model --> compare_model(recordings) --> table, JSON, PNG per file
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "nomoto/report/plot.hpp"
#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "../verb.hpp"
#include "compare_report.hpp"
#include "nomoto/ident/compare.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/lcm/log.hpp"

namespace nomoto::cli {

void print_comparison(FILE* out, const Comparison& c) {
  std::fprintf(out, "%s with fixed parameters, each file's initial state estimated:\n", c.model.c_str());
  std::fprintf(out, "  %-28s %8s %10s %10s %8s\n", "file", "samples", "RMS deg", "max deg", "fit %");
  for (const auto& f : c.files) {
    std::fprintf(out, "  %-28s %8zu %10.4f %10.4f %8.2f\n", f.file.c_str(), f.samples, f.rms_heading_deg,
                 f.max_heading_deg, f.fit_percent);
    // the speed loss only where the speed changed (a run at constant speed says nothing of it)
    bool slowed = false;
    for (const auto& s : f.segments) slowed = slowed || (std::isfinite(s.speed_loss) && s.speed_loss >= 0.005);
    for (const auto& s : f.segments) {
      std::fprintf(out, "      %-15s %7.1f-%7.1f s %10.4f %10.4f", to_string(s.kind), s.t0_s, s.t1_s,
                   s.rms_heading_deg, s.max_heading_deg);
      if (slowed && std::isfinite(s.speed_loss)) std::fprintf(out, "   speed loss %.0f %%", 100 * s.speed_loss);
      std::fputc('\n', out);
    }
  }
  std::fprintf(out, "  pooled RMS heading error %.4f deg\n", c.rms_heading_deg);
}

void plot_comparison(const Comparison& c, const std::string& prefix, FILE* out) {
  for (const auto& f : c.files) {
    const std::string png = prefix + std::filesystem::path(f.file).stem().string() + ".png";
    Gnuplot g(png, 1000, 700);
    std::vector<double> res(f.t_s.size());
    for (size_t i = 0; i < res.size(); ++i) res[i] = f.measured_heading_deg[i] - f.model_heading_deg[i];
    g.data("d", {f.t_s, f.measured_heading_deg, f.model_heading_deg, res});
    g.line("set multiplot layout 2,1 title " + Gnuplot::quote(f.file + ": " + c.model));
    g.line("set grid\nset ylabel 'heading [deg]'");
    g.line("plot $d using 1:2 with lines lw 2 title 'measured', $d using 1:3 with lines title 'model'");
    g.line("set ylabel 'measured - model [deg]'\nset xlabel 't [s]'");
    g.line("plot $d using 1:4 with lines title 'residual'");
    g.line("unset multiplot");
    if (g.run()) std::fprintf(out, "plot: %s\n", png.c_str());
  }
}

namespace {

class CompareVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* c = app.add_subcommand("compare", "a fitted model (fit/diagnose JSON or ship file) against other "
                                            "recordings, parameters fixed: whole-run and per-segment error, fit %");
    c->add_option("model", model_, "fit --json file, diagnosis.json or ship file (.toml)")->required();
    c->add_option("files", files_, "recordings: CSV or LCM log")->required();
    c->add_option("--json", json_, "write the result as JSON here ('-': stdout only JSON)")->check(output_file());
    plugins_.add(c);
    key_.add(c);
    c->add_flag("--plot", plot_, "measured vs model and the residual, one PNG per file (compare_<file>.png)");
    c->add_option("--plot-prefix", prefix_, "path prefix of the PNGs")->check(output_prefix())->capture_default_str();
    return c;
  }

  int run() override {
    plugins_.load();
    const FittedModel m = load_fitted_model(model_);
    std::vector<TimeSeries> series;
    series = read_recordings(files_, key_.get());
    const Comparison c = compare_model(series, m.spec, m.params, m.per_file);
    if (!c.ok) throw std::runtime_error(model_ + " on these files: " + c.note);
    FILE* out = json_ == "-" ? stderr : stdout;
    print_comparison(out, c);
    nlohmann::json j = to_json(c);
    j["source"] = to_json(m, model_);
    write_json(j, json_);
    if (plot_) plot_comparison(c, prefix_, out);
    return 0;
  }

 private:
  std::string model_, json_, prefix_ = "compare_";
  std::vector<std::string> files_;
  bool plot_ = false;
  PluginArgs plugins_;
  KeyArg key_;
};

}  // namespace

NOMOTO_REGISTER_VERB(compare, 45, CompareVerb);

}  // namespace nomoto::cli
