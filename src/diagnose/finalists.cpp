// The finalists of a diagnosis (search.hpp): the look-alike check of the
// final model, and the next trial, the standard manoeuvre that separates the
// final models these data cannot tell apart (or the measurement that would).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "nomoto/core/format.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/pilot/programme.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "rule.hpp"
#include "search.hpp"

namespace nomoto::diagnose_detail {

void Search::lookalike_check() {
  // the last forward step's candidates extend the final model where it
  // accepted nothing and the backward step kept the model
  LadderStep* last = nullptr;
  for (auto it = D.steps.rbegin(); it != D.steps.rend(); ++it)
    if (!it->backward) {
      last = &*it;
      break;
    }
  if (!last || last->accepted >= 0 || last->from != current.label) return;
  // the effects in the final model (a base nomoto2 holds the second order)
  std::vector<std::string> present = in_model;
  if (Model::parse(current.model).second_order())
    for (const auto& e : effect_names())
      if (make_effect(e)->makes_second_order()) present.push_back(e);
  auto in = [&](const std::string& e) { return std::find(present.begin(), present.end(), e) != present.end(); };
  std::vector<std::string> looks;  // effects not in the model that look like one in it, either side saying so
  for (const auto& name : testable) {
    if (in(name)) continue;
    bool look = false;
    for (const auto& [o, why] : make_effect(name)->look_alikes()) look = look || in(o);
    for (const auto& e : present)
      for (const auto& [o, why] : make_effect(e)->look_alikes()) look = look || o == name;
    if (look) looks.push_back(name);
  }
  const double cur = current.validation_rms_heading_deg;
  for (auto& c : last->candidates) {
    if (std::find(looks.begin(), looks.end(), c.effect) == looks.end() || c.form != "shared") continue;
    if (!c.valid || c.vanishes || !c.significant || c.verdict_class != VerdictClass::kNotBetter) continue;
    Evaluation full = c;
    if (full.validation_stopped) L.validate(&full);  // (its error to the end: it may be within the margin)
    if (still_needed(cur, full.validation_rms_heading_deg, opt.margin)) continue;  // the final model is 10 % better
    const std::string why = "the final model " + current.label + " may hold " + c.effect + " in its own parameters: " +
                            c.label + " validates within " + fmt(100 * opt.margin, 3) + " % (" +
                            fmt(full.validation_rms_heading_deg, 3) + " against " + fmt(cur, 3) +
                            " deg) with its parameters significant (Wald " + fmt(c.wald, 3) + " >= " +
                            fmt(c.wald_threshold, 3) + "): these data cannot tell whether it is there";
    c.verdict += "; a look-alike of the final model, significant in it: a finalist beside it (indistinguishable)";
    D.indistinguishable.push_back({current.label, c.label, why});
    D.finalists.push_back(full);
  }
}

namespace {

/// The campaign's gear: the fastest rudder rate its measured rudders show
/// (the 99th percentile of each file's, the largest), else the default.
double campaign_rate_degps(const std::vector<TimeSeries>& files) {
  double best = 0.0;
  for (const auto& ts : files) {
    if (!ts.has_rudder() || ts.size() < 10) continue;
    std::vector<double> r;
    for (size_t i = 1; i < ts.size(); ++i)
      r.push_back(std::abs(ts.rudder_deg[i] - ts.rudder_deg[i - 1]) / (ts.t_s[i] - ts.t_s[i - 1]));
    best = std::max(best, order_statistic(r, static_cast<size_t>(0.99 * (r.size() - 1))));
  }
  return best > 0.5 && best < 20.0 ? best : GearParams{}.rate_degps;
}

struct Trial {
  std::string name;
  double duration_s;
  std::function<LoopResult(const Ship&, const LoopOptions&)> run;
};

std::vector<Trial> standard_trials(double rate) {
  std::vector<Trial> t;
  auto zigzag = [&](double d, double p, const std::string& name) {
    t.push_back({name + " " + fmt(d, 3) + "/" + fmt(p, 3), 600.0, [d, p](const Ship& s, const LoopOptions& o) {
                   Hysteresis law(d * kRad, p * kRad);
                   return run_law(s, law, o);
                 }});
  };
  zigzag(10, 10, "zigzag");
  zigzag(20, 20, "zigzag");
  zigzag(5, 1, "modified zigzag");
  zigzag(20, 5, "zigzag");
  for (double d : {20.0, 35.0})
    t.push_back({"turning circle " + fmt(d, 3) + " deg", 300.0, [d, rate](const Ship& s, const LoopOptions& o) {
                   return run_programme(s, StepProgramme(d * kRad, d / rate), o);
                 }});
  t.push_back({"pull-out 20 deg", 400.0, [rate](const Ship& s, const LoopOptions& o) {
                 return run_programme(s, TrapezoidProgramme(20 * kRad, 20 / rate, 120.0), o);
               }});
  for (double P : {20.0, 60.0, 120.0})
    t.push_back({"sine 10 deg " + fmt(P, 3) + " s", std::max(360.0, 3 * P), [P](const Ship& s, const LoopOptions& o) {
                   return run_programme(s, SineProgramme(10 * kRad, P), o);
                 }});
  return t;
}

}  // namespace

NextTrial recommend_trial(const std::vector<Evaluation>& finalists, const std::vector<TimeSeries>& files,
                          double noise_deg) {
  NextTrial out;
  for (const auto& f : finalists) out.models.push_back(f.label);
  const double rate = campaign_rate_degps(files);
  std::vector<Ship> ships;
  for (const auto& f : finalists) {
    Ship s;
    s.model = Model::parse(f.fit.model);
    if (f.fit.params.size() != s.model.num_params() || s.model.needs_speed()) return out;
    s.params = f.fit.params;
    s.allow_unstable = true;
    s.gear.rate_degps = rate;
    ships.push_back(std::move(s));
  }
  bool rudder = true, yaw = true;
  for (const auto& ts : files) rudder = rudder && ts.has_rudder(), yaw = yaw && ts.has_yaw_rate();
  const double noise = noise_deg > 0 ? noise_deg : 0.05;
  // A trial separates A from B where B, fitted to the campaign and to A's
  // response to the trial (as recorded: the campaign's columns), cannot
  // follow that response: B's error on the trial, in multiples of the noise.
  // Both ways (either may be the ship); the pair least apart decides.
  auto separation = [&](const Trial& trial, size_t a, size_t b) {
    LoopOptions o;
    o.duration_s = trial.duration_s;
    TimeSeries ts = trial.run(ships[a], o).series;
    ts.source = "next trial";
    if (!rudder) ts.rudder_deg.clear();
    if (!yaw) ts.yaw_rate_degps.clear();
    ts.speed_mps.clear();
    std::vector<TimeSeries> with = files;
    with.push_back(ts);
    FitOptions fo;
    for (size_t k = 0; k < finalists[b].fit.names.size(); ++k)
      fo.start.push_back({finalists[b].fit.names[k], finalists[b].fit.params[k]});
    fo.per_file = finalists[b].fit.per_file;
    const FitResult f = fit_model(with, finalists[b].fit.model, fo);
    const double e = f.files.empty() ? NAN : f.files.back().sim_rms_heading_deg;
    return std::isfinite(e) ? e / noise : 0.0;
  };
  double best = -1.0;
  for (const auto& trial : standard_trials(rate)) {
    double least = INFINITY;
    try {
      for (size_t i = 0; i < ships.size(); ++i)
        for (size_t j = 0; j < ships.size(); ++j)
          if (i != j) least = std::min(least, separation(trial, i, j));
    } catch (const std::exception&) {
      continue;  // (a finalist that diverges or cannot be fitted in this trial: not one to recommend)
    }
    if (least > best) best = least, out.manoeuvre = trial.name, out.duration_s = trial.duration_s;
  }
  out.separation_noise = best >= 0 ? best : NAN;
  // the simulated trial is noise-free: a model that follows it to within
  // twice the noise would not be told apart on a real one
  if (!(best >= 2.0)) {  // no manoeuvre separates them: the measurement that would
    bool delay = false;
    for (const auto& f : finalists) {
      const Model m = Model::parse(f.fit.model);
      for (const auto& e : m.effects()) delay = delay || Ladder::has_delay(*e);
    }
    out.manoeuvre = !rudder ? "record the measured rudder angle (rudder_deg): no manoeuvre separates a lag in the gear "
                              "from one in the ship when only the command is recorded"
                    : delay ? "compare the heading with a second heading sensor without its filter: no manoeuvre "
                              "separates a delay in the measurement from a lag in the ship"
                    : !yaw  ? "record the yaw rate (yaw_rate_degps): no manoeuvre separates them"
                            : "no standard trial separates them by twice the noise: longer or repeated runs";
    out.duration_s = NAN;
  }
  return out;
}

}  // namespace nomoto::diagnose_detail
