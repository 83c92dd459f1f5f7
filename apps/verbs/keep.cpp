// nomoto keep: course keeping in a seaway (Nomoto 1957's appendix), every law
// on the same seeded seas: heading error against steering-gear wear.
//
//   Ship (+ --sea --wind --sensor-noise) x seeds x laws --> run_law --> keeping_metrics --> table, JSON
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "../cli_common.hpp"
#include "../interrupt.hpp"
#include "../progress.hpp"
#include "../verb.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/keeping.hpp"

namespace nomoto::cli {
namespace {

class KeepVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* k = app.add_subcommand("keep", "course keeping in a seaway: heading error and steering-gear wear of "
                                         "laws on the same seeded seas");
    ship_.add(k);
    law_opt_ = LawArgs::add_law_flag(k, law_.law);
    law_.add(k, false);
    k->add_option("--compare", compare_,
                  "'NAME: --law L OPTIONS', repeatable: laws compared on the same seas (NAME: the row's key)");
    k->add_option("--seeds", seeds_, "seeded seas: the --sea seed and the N - 1 after it")->capture_default_str();
    k->add_option("--setpoint", setpoint_, "course to keep [deg]")->capture_default_str();
    k->add_option("--duration", duration_, "ship time of each run [s]")->capture_default_str();
    k->add_option("--dt", dt_, "control period [s]")->capture_default_str();
    k->add_option("--skip", skip_, "settling time left out of the statistics [s]")->capture_default_str();
    k->add_option("--json", json_, "write runs and summary as JSON here ('-': stdout)")->check(output_file());
    add_progress_flag(k, progress_);
    return k;
  }

  int run() override {
    if (!(seeds_ >= 1 && seeds_ <= 10000)) throw CLI::ValidationError("--seeds", "must be in [1, 10000]");
    if (!(skip_ >= 0 && skip_ < duration_)) throw CLI::ValidationError("--skip", "must be >= 0 and below --duration");
    const Ship ship = ship_.build();
    if (!ship.sea.any())
      std::fprintf(stderr, "keep: calm water (no --sea, --wind or --sensor-noise): the runs only hold the course\n");
    std::vector<NamedLaw> entries;
    if (law_opt_->count() > 0 || compare_.empty() || ship.pilot.given()) {
      bool from_ship = false;
      NamedLaw e;
      e.law = law_.resolve(ship, law_opt_->count() > 0, &from_ship);
      e.name = from_ship ? "pilot" : e.law.law;  // (the ship file's [pilot])
      e.law.make();
      entries.push_back(e);
    }
    for (const auto& c : compare_) entries.push_back(parse_named_law(c, "--compare"));
    for (size_t i = 0; i < entries.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (entries[i].name == entries[j].name)
          throw CLI::ValidationError("--compare", "two rows are named '" + entries[i].name + "'");
    const LoopOptions o = loop_options(dt_, duration_, setpoint_, setpoint_);

    struct Job {
      size_t entry;
      uint64_t seed;
      KeepMetrics m;
      std::string error;
      bool ran = false;
    };
    std::vector<Job> jobs;
    for (size_t e = 0; e < entries.size(); ++e)
      for (int s = 0; s < seeds_; ++s) jobs.push_back({e, ship.sea.seed + static_cast<uint64_t>(s), {}, ""});
    std::atomic<size_t> done{0};
    Progress bar("keep", progress_);
    // Ctrl-C: the runs under way end, no other starts; the table is over the finished runs, marked partial
    Interrupt interrupt("keep", true);
    parallel_for(jobs.size(), [&](size_t i) {  // (the process's one pool)
      Job& j = jobs[i];
      if (Interrupt::requested()) return;
      j.ran = true;
      try {
        Ship sj = ship;
        sj.sea.seed = j.seed;
        auto law = entries[j.entry].law.make();
        j.m = keep_run(sj, *law, o, skip_);
      } catch (const std::exception& ex) {
        j.error = ex.what();
      }
      bar.update(++done, jobs.size(), "runs, last law " + entries[j.entry].name + " seed " + std::to_string(j.seed));
    });
    bar.finish();
    for (const auto& j : jobs)
      if (!j.error.empty())
        throw std::runtime_error("law " + entries[j.entry].name + ", seed " + std::to_string(j.seed) + ": " + j.error);
    const bool partial = Interrupt::requested();
    if (partial) {
      jobs.erase(std::remove_if(jobs.begin(), jobs.end(), [](const Job& j) { return !j.ran; }), jobs.end());
      std::fprintf(stderr, "nomoto keep: interrupted after %zu of %zu runs: the table%s over the finished runs "
                           "alone, marked partial\n",
                   jobs.size(), static_cast<size_t>(seeds_) * entries.size(), json_.empty() ? " is" : " and the JSON are");
    }

    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s\n", ship.describe().c_str());
    std::fprintf(out, "course %g deg kept for %g s, %d seed%s from %llu, statistics after %g s\n", setpoint_,
                 duration_, seeds_, seeds_ > 1 ? "s" : "", static_cast<unsigned long long>(ship.sea.seed), skip_);
    if (partial) std::fprintf(out, "PARTIAL (interrupted): %zu runs finished; each row over its own finished runs\n", jobs.size());
    std::fprintf(out, "%-14s %12s %12s %11s %14s %13s %10s\n", "law", "RMS heading", "max heading", "RMS rudder",
                 "reversals/min", "travel deg/h", "at rate");
    nlohmann::json runs = nlohmann::json::array(), summary = nlohmann::json::object();
    for (size_t e = 0; e < entries.size(); ++e) {
      std::vector<KeepMetrics> ms;
      for (const auto& j : jobs)
        if (j.entry == e) {
          ms.push_back(j.m);
          nlohmann::json run = {{"law", entries[e].name}, {"seed", j.seed}};
          run.update(to_json(j.m));
          runs.push_back(run);
        }
      if (ms.empty()) {
        std::fprintf(out, "%-14s no run finished\n", entries[e].name.c_str());
        continue;
      }
      const KeepMetrics m = mean_metrics(ms);
      summary[entries[e].name] = to_json(m);
      std::fprintf(out, "%-14s %8.3f deg %8.3f deg %7.3f deg %14.2f %13.0f %9.1f %%\n", entries[e].name.c_str(),
                   m.rms_heading_deg, m.max_heading_deg, m.rms_rudder_deg, m.reversals_per_min,
                   m.rudder_travel_deg_per_h, 100 * m.rate_limited_frac);
      std::fprintf(out, "%-14s %s\n", "", entries[e].law.describe().c_str());
    }
    if (!json_.empty()) {
      nlohmann::json j;
      j["runs"] = runs;
      j["summary"] = summary;
      if (partial) j["partial"] = true;  // (interrupted: the runs that finished)
      write_json(j, json_);
    }
    return partial ? Interrupt::exit_code() : 0;
  }

 private:
  ShipArgs ship_;
  LawArgs law_;
  CLI::Option* law_opt_ = nullptr;
  std::vector<std::string> compare_;
  int seeds_ = 1;
  double setpoint_ = 0.0, duration_ = 3600.0, dt_ = 0.1, skip_ = 60.0;
  std::string json_;
  bool progress_ = false;
};

}  // namespace

NOMOTO_REGISTER_VERB(keep, 75, KeepVerb);

}  // namespace nomoto::cli
