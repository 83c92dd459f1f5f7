// nomoto diagnose: which physical effect the model misses (the model ladder),
// and where the final model still fails.
//
//   FILE... --> read_series --> diagnose() --> DIR/diagnosis.json, DIR/report.html (+ PNGs), summary
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "../interrupt.hpp"
#include "../progress.hpp"
#include "../verb.hpp"
#include "nomoto/report/diagnosis_report.hpp"
#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/report/diagnosis_json.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/lcm/log.hpp"

namespace nomoto::cli {
namespace {

class DiagnoseVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* c = app.add_subcommand("diagnose", "the model ladder: which effect the model misses, added one by one "
                                             "while it lowers the leave-one-out error; where the model still fails");
    c->add_option("files", files_, "recordings: CSV or LCM log (one manoeuvre each)")->required();
    c->add_option("--out", out_, "directory for diagnosis.json and report.html (made if absent; its parent must exist)")->check(output_dir());
    c->add_option("--base", base_, "base model")->check(CLI::IsMember({"nomoto1", "nomoto2"}))->capture_default_str();
    c->add_option("--effects", effects_, "comma-separated effects to try (default: every known effect)")->delimiter(',');
    plugins_.add(c);
    key_.add(c);
    c->add_option("--length", length_, "ship length L [m]: the report gives K' and T' too");
    c->add_option("--speed", speed_, "approach speed U [m/s]: the report gives K' and T' too");
    c->add_option("--json", json_, "also write diagnosis.json here ('-': stdout only JSON)")->check(output_file());
    add_progress_flag(c, progress_);
    c->add_option("--branches", branches_,
                  "look-alike ties explored as paths of their own, each run to its end (0: the greedy ladder alone)")
        ->check(CLI::Range(0, 8))
        ->capture_default_str();
    c->add_flag("--in-sample", in_sample_,
                "allow one recording: judged on the fit's own error (nothing held out; the JSON's validation "
                "errors are null)");
    return c;
  }

  int run() override {
    if (out_.empty() && json_ != "-")
      throw CLI::ValidationError("--out", "give --out DIR (or --json - for the JSON alone)");
    plugins_.load();
    std::vector<TimeSeries> series;
    series = read_recordings(files_, key_.get());
    check_campaign(series);  // what is wrong with a file is said before what is wrong with the campaign
    if (files_.size() < 2 && !in_sample_)
      throw CLI::ValidationError(
          "files", "one recording: no manoeuvre can be held out, so the validation the rule judges on is "
                   "impossible; give two or more manoeuvres, or --in-sample to judge this one on the fit's own error");
    DiagnoseOptions o;
    o.base = base_;
    o.effects = effects_;
    o.max_branches = branches_;
    Progress bar("diagnose", progress_);
    // Ctrl-C: the fits under way end, the ladder stops at the next fit, and
    // nothing is written (a diagnosis is whole or not at all): said so, with
    // the models it had accepted
    Interrupt interrupt("diagnose", true);
    std::vector<std::string> accepted;
    size_t fits = 0;
    std::string last;
    o.progress = [&](const std::string& s) {
      if (s.rfind("diagnose: accepted ", 0) == 0) accepted.push_back(s.substr(19));
      if (bar.mode() == Progress::Mode::kLines) bar.note(s);
      Interrupt::poll();
    };
    o.on_fit = [&](size_t done, size_t planned, const std::string& model) {
      fits = done, last = model;
      bar.update(done, planned, "fits, last " + model, true);
      Interrupt::poll();
    };
    Diagnosis d;
    try {
      d = diagnose(series, o);
    } catch (const Interrupted&) {
      bar.finish();
      std::string acc;
      for (const auto& a : accepted) acc += (acc.empty() ? "" : ", ") + a;
      std::fprintf(stderr,
                   "nomoto diagnose: interrupted after %zu fits (the last of %s), %s; nothing written%s: a "
                   "diagnosis is written only when its ladder is finished\n",
                   fits, last.empty() ? "none" : last.c_str(),
                   acc.empty() ? "no model accepted yet" : ("accepted so far: " + acc).c_str(),
                   out_.empty() ? "" : (" (" + out_ + " is as it was)").c_str());
      return Interrupt::exit_code();
    }
    bar.finish();
    nlohmann::json j = to_json(d);
    if (std::isfinite(length_) && std::isfinite(speed_) && length_ > 0 && speed_ > 0)
      j["final"]["nondimensional"] = nondimensional_json(d.final.fit, length_, speed_);
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fputs(summary_text(d, length_, speed_).c_str(), out);
    std::fflush(out);
    {
      const double U = std::isfinite(speed_) ? speed_ : series[0].has_speed() ? series[0].speed_mps.front() : NAN;
      warn_implausible_result(d.final.fit.names, d.final.fit.params, length_, U, "the diagnosis's final model");
    }
    std::string jp;  // DIR/diagnosis.json
    if (!out_.empty()) {
      std::filesystem::create_directories(out_);
      jp = (std::filesystem::path(out_) / "diagnosis.json").string();
      write_json(j, jp);
      const std::string page = write_report(d, series, out_, length_, speed_);
      std::fprintf(out, "wrote %s and %s\n", jp.c_str(), page.c_str());
    }
    if (!json_.empty() && json_ != jp) write_json(j, json_);
    return 0;
  }

 private:
  std::vector<std::string> files_, effects_;
  std::string out_, json_, base_ = "nomoto1";
  PluginArgs plugins_;
  KeyArg key_;
  double length_ = NAN, speed_ = NAN;
  bool progress_ = false, in_sample_ = false;
  int branches_ = DiagnoseOptions{}.max_branches;
};

}  // namespace

NOMOTO_REGISTER_VERB(diagnose, 48, DiagnoseVerb);

}  // namespace nomoto::cli
