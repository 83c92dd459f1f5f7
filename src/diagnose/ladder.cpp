#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cmath>
#include <functional>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "nomoto/core/format.hpp"
#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/ident/recording_check.hpp"
#include "nomoto/model/model.hpp"
#include "rule.hpp"

namespace nomoto {
namespace {
using namespace diagnose_detail;



/// The parent's estimate as start values of the bigger model, by name
/// (nomoto1.K -> nomoto2.K and nomoto1.T -> nomoto2.T1 when second_order is added).
std::vector<std::pair<std::string, double>> nested_start(const FitResult& parent, const Model& child) {
  std::vector<std::pair<std::string, double>> s;
  for (size_t i = 0; i < parent.names.size(); ++i) {
    std::string n = parent.names[i];
    if (child.second_order() && n == "nomoto1.K") n = "nomoto2.K";
    if (child.second_order() && n == "nomoto1.T") n = "nomoto2.T1";
    if (child.find_param(n)) s.push_back({n, parent.params[i]});
  }
  return s;
}

/// A candidate's validation error in words: "at least X (k of n held-out
/// files: it cannot pass)" where its held-out fits were stopped.
std::string validation_in_words(const Evaluation& c, size_t n, const std::string& so = "it cannot pass") {
  if (!c.validation_stopped) return fmt(c.validation_rms_heading_deg, 3) + " deg";
  return "at least " + fmt(c.validation_rms_heading_deg, 3) + " deg (from " + std::to_string(c.validation_files_done) + " of " +
         std::to_string(n) + " held-out files: " + so + ", the rest were not fitted)";
}

/// A fit that may be ranked on its whole run (single shooting, or segments
/// joined by continuity) and whose whole run is finite; costs of other
/// criteria do not compare.
bool rankable(const FitResult& x) {
  return std::isfinite(x.sim_rms_heading_deg) && x.whole_run();
}

struct Ladder {
  const std::vector<TimeSeries>& files;
  const DiagnoseOptions& opt;
  DataSummary summary;
  mutable std::mutex say_mutex{};

  void say(const std::string& line) const {
    std::lock_guard<std::mutex> lock(say_mutex);
    if (opt.progress) opt.progress(line);
  }

  /// The error the rule judges on, in words: with one file nothing is held
  /// out, and the "validation" error is the fit's own.
  std::string judged() const { return files.size() < 2 ? "in-sample" : "validation"; }

  /// Fits done, and planned: this step's candidates at the fits a candidate
  /// took in the last step (later steps are not known until this one ends).
  mutable std::atomic<size_t> fits_done{0}, fits_planned{0};

  /// One more fit (or evaluation) of candidate e.
  void count_fit(Evaluation& e) const {
    ++e.fits;
    const size_t d = ++fits_done;
    size_t p = fits_planned.load();
    while (p <= d && !fits_planned.compare_exchange_weak(p, d + 1)) {
    }
    if (!opt.on_fit) return;
    std::lock_guard<std::mutex> lock(say_mutex);
    opt.on_fit(d, std::max(p, d + 1), e.label);
  }

  /// Options of a fit from `start`; with `states`, each file's initial state
  /// and per-file values start from that fit's (leaving out file `skip`,
  /// the one held out).
  FitOptions options_for(const std::vector<std::string>& per_file,
                         const std::vector<std::pair<std::string, double>>& start,
                         const FitResult* states = nullptr, size_t skip = SIZE_MAX) const {
    FitOptions o = opt.fit;
    o.per_file = per_file;
    o.start = start;
    if (states) {
      for (size_t j = 0; j < states->files.size(); ++j) {
        const auto& f = states->files[j];
        if (j != skip) o.start_states.push_back({f.psi0_deg, f.r0_degps, f.rdot0_degps2});
      }
      for (size_t k = 0; k < states->per_file.size(); ++k) {
        // (a parameter the candidate holds shared starts from its mean, in `start`)
        if (std::find(per_file.begin(), per_file.end(), states->per_file[k]) == per_file.end()) continue;
        std::vector<double> v;
        for (size_t j = 0; j < states->files.size(); ++j)
          if (j != skip) v.push_back(states->files[j].per_file_values[k]);
        o.start_per_file.push_back({states->per_file[k], v});
      }
    }
    o.progress = nullptr;
    return o;
  }

  /// Fits e's model to all files from the nested start, from the base start
  /// the effect implies and from each of its further starts; keeps the fit
  /// with the lowest whole-run error among those that may be ranked.
  FitResult fit_from_starts(Evaluation* e, const std::vector<std::pair<std::string, double>>& start,
                            const Effect* effect, const FitResult* parent) const {
    FitResult best = fit_model(files, e->model, options_for(e->per_file, start, parent));
    count_fit(*e);
    if (!effect) return best;
    auto more = effect->more_starts(summary);
    const auto ps = effect->params();
    // the base model's start the effect implies (a cubic's Norrbin regression
    // may say the ship is course-unstable, where the parent's estimate is stable)
    double K = NAN, T = NAN;
    effect->base_start(summary, &K, &T);
    const Model model = Model::parse(e->model);
    const std::string kname = model.second_order() ? "nomoto2.K" : "nomoto1.K";
    const std::string tname = model.second_order() ? "nomoto2.T1" : "nomoto1.T";
    // (a fit of its own even on the parent's side of the marginal ship: the
    // regression with the cubic starts nearer than the linear parent's
    // estimate where the nonlinearity is strong, Fujino's unstable ship)
    const bool base_alt = std::isfinite(K) && std::isfinite(T);
    if (base_alt) {
      std::vector<double> own(ps.size());
      effect->start(summary, own.data());
      more.insert(more.begin(), own);
    }
    for (const auto& alt : more) {
      auto s = start;
      auto put = [&](const std::string& n, double v) {
        s.erase(std::remove_if(s.begin(), s.end(), [&](const auto& x) { return x.first == n; }), s.end());
        s.push_back({n, v});
      };
      for (size_t j = 0; j < alt.size() && j < ps.size(); ++j) put(effect->name() + "." + ps[j].name, alt[j]);
      if (base_alt) put(kname, K), put(tname, T);
      FitResult r = fit_model(files, e->model, options_for(e->per_file, s, base_alt ? nullptr : parent));
      count_fit(*e);
      if (rankable(r) && (!rankable(best) || r.sim_rms_heading_deg < best.sim_rms_heading_deg)) best = r;
    }
    // A second order in the parent with a zero in the right half plane
    // (T3 < 0) or a T2 on its bound is a delay's signature (first-order
    // Pade: e^(-s tau) ~ (1 - s tau/2) / (1 + s tau/2), T2 = -T3 = tau/2),
    // not a ship's: a delay added to it starts where it would be if the
    // second order had not absorbed it, at the delays the Pade relation
    // gives, with T2 = T3 (the second order's zero cancelling its pole).
    if (parent && model.second_order() && has_delay(*effect)) {
      const double T1p = value_of(*parent, "nomoto2.T1"), T2p = value_of(*parent, "nomoto2.T2"),
                   T3p = value_of(*parent, "nomoto2.T3");
      const bool t2_on_bound = at_bound_of(*parent, "nomoto2.T2");
      if (std::isfinite(T2p) && std::isfinite(T3p) && (T3p < 0 || t2_on_bound)) {
        const double lag = std::max(T2p - T3p, 2 * summary.sample_s);
        const double cancel = std::max(std::abs(T2p), 0.05 * std::abs(T1p));
        for (double tau : {lag, 2 * lag, -2 * T3p}) {
          if (!(tau > 0)) continue;
          auto s = start;
          auto put = [&](const std::string& n, double v) {
            s.erase(std::remove_if(s.begin(), s.end(), [&](const auto& x) { return x.first == n; }), s.end());
            s.push_back({n, v});
          };
          put(effect->name() + "." + ps[0].name, tau);  // (has_delay: its one parameter is the delay)
          put("nomoto2.T2", cancel);
          put("nomoto2.T3", cancel);
          FitResult r = fit_model(files, e->model, options_for(e->per_file, s, parent));
          count_fit(*e);
          if (rankable(r) && (!rankable(best) || r.sim_rms_heading_deg < best.sim_rms_heading_deg)) best = r;
        }
      }
    }
    return best;
  }

  /// The effect delays the measurements (its sensor_delay_s hook is not 0).
  static bool has_delay(const Effect& e) {
    const auto ps = e.params();
    if (ps.size() != 1) return false;
    const double one = 1.0;
    return e.sensor_delay_s(&one) > 0;
  }
  static double value_of(const FitResult& f, const std::string& name) {
    for (size_t i = 0; i < f.names.size(); ++i)
      if (f.names[i] == name) return f.params[i];
    return NAN;
  }
  static bool at_bound_of(const FitResult& f, const std::string& name) {
    for (size_t i = 0; i < f.names.size() && i < f.at_bound.size(); ++i)
      if (f.names[i] == name) return f.at_bound[i];
    return false;
  }

  /// Leave-one-manoeuvre-out: fit to the other files (from the all-files
  /// estimate), simulate the held-out file with those parameters fixed.
  /// The held-out files run on the pool two at a time, those the candidate
  /// fits worst first; once the pooled error of the files done (over every
  /// file's samples: a lower bound of the whole) exceeds `stop_above`, the
  /// candidate cannot pass the rule and the rest are not fitted
  /// (e->validation_stopped; the error is that lower bound). Rounds and
  /// order are fixed, so the result is the same on every run and machine.
  void validate(Evaluation* e, double stop_above = INFINITY) const {
    if (!opt.stop_early) stop_above = INFINITY;
    const size_t n = files.size();
    e->validation_file_rms_deg.assign(n, NAN);
    if (n < 2) {  // nothing to hold out: the fit's own error
      e->validation_rms_heading_deg = e->rms_heading_deg;
      e->validation_file_rms_deg[0] = e->rms_heading_deg;
      return;
    }
    std::vector<std::pair<std::string, double>> start;
    for (size_t i = 0; i < e->fit.names.size(); ++i) start.push_back({e->fit.names[i], e->fit.params[i]});
    std::vector<size_t> order(n);
    for (size_t k = 0; k < n; ++k) order[k] = k;
    auto in_sample = [&](size_t k) { return k < e->fit.files.size() ? e->fit.files[k].sim_rms_heading_deg : 0.0; };
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return in_sample(a) > in_sample(b); });
    double all = 0;  // every file's samples
    for (const auto& f : files) all += static_cast<double>(f.t_s.size());
    std::vector<double> rms(n, NAN), samples(n, 0.0);
    auto one = [&](size_t k) {
      std::vector<TimeSeries> train;
      for (size_t j = 0; j < n; ++j)
        if (j != k) train.push_back(files[j]);
      FitOptions to = options_for(e->per_file, start, &e->fit, k);
      to.standard_errors = false;  // only its estimate is used, on the held-out file
      // fitted as the candidate was on all files (no fallback to another criterion)
      to.shooting = e->fit.shooting == Shooting::kContinuity ? Shooting::kContinuity : Shooting::kSingle;
      FitResult t = fit_model(train, e->model, to);
      count_fit(*e);
      if (!std::isfinite(t.cost)) {
        rms[k] = INFINITY;
        return;
      }
      FitOptions vo = options_for(e->per_file, {});
      for (size_t q = 0; q < t.per_file.size(); ++q)
        for (const auto& tf : t.files) vo.per_file_starts.push_back({t.per_file[q], tf.per_file_values[q]});
      FitResult v = evaluate_model({files[k]}, e->model, t.params, vo);
      count_fit(*e);
      rms[k] = v.files.empty() ? NAN : v.files[0].sim_rms_heading_deg;
      if (!v.files.empty()) samples[k] = static_cast<double>(v.files[0].samples);
    };
    // (two at a time, on any machine: the same files done, so the same
    // numbers, everywhere; the candidates of a step fill the other cores)
    const size_t width = 2;
    double ss = 0, count = 0;
    for (size_t at = 0; at < n; at += width) {
      const size_t m = std::min(width, n - at);
      parallel_for(m, [&](size_t i) { one(order[at + i]); });
      for (size_t i = 0; i < m; ++i) {
        const size_t k = order[at + i];
        if (!std::isfinite(rms[k])) {
          e->validation_rms_heading_deg = INFINITY;
          e->validation_file_rms_deg[k] = INFINITY;
          return;
        }
        e->validation_file_rms_deg[k] = rms[k];
        ss += rms[k] * rms[k] * samples[k];
        count += samples[k];
      }
      if (at + m < n && std::sqrt(ss / std::max(all, count)) > stop_above) {
        e->validation_rms_heading_deg = std::sqrt(ss / std::max(all, count));
        e->validation_stopped = true;
        e->validation_files_done = at + m;
        return;
      }
    }
    e->validation_files_done = n;
    e->validation_rms_heading_deg = std::sqrt(ss / count);
  }

  /// The Wald test of `effect_name`'s parameters in e's fit against the
  /// values where the effect vanishes (sets e.wald, e.wald_threshold,
  /// e.significant, e.vanishes).
  void judge_significance(Evaluation& e, const Model& model, const Effect& effect,
                          const std::string& effect_name) const {
    const auto ps = effect.params();
    {
      double w = 0;
      double dof = 0;
      bool vanished = true;  // every parameter with a null value sits on it (a bound)
      for (const auto& p : ps) {
        if (!std::isfinite(p.null_value)) continue;
        const std::string full = effect_name + "." + p.name;
        const auto pf = std::find(e.fit.per_file.begin(), e.fit.per_file.end(), full);
        if (pf != e.fit.per_file.end()) {
          const size_t k = pf - e.fit.per_file.begin();
          for (const auto& ff : e.fit.files) {
            const double se = ff.per_file_stderr[k];
            if (se > 0 && std::isfinite(se)) {
              const double z = (ff.per_file_values[k] - p.null_value) / se;
              w += z * z;
              dof += 1;
            }
          }
          continue;
        }
        const size_t i = *model.find_param(full);
        const bool on_null = e.fit.at_bound[i] && std::abs(e.fit.params[i] - p.null_value) <= 1e-9 * std::max(1.0, std::abs(p.null_value));
        vanished = vanished && on_null;
        if (e.fit.at_bound[i] || !(e.fit.stderr_[i] > 0)) continue;  // on a bound: validation alone
        // against 0 in the coordinates the fit estimated it in (Norrbin's p/T for a cubic)
        const bool fitted = p.null_value == 0.0 && i < e.fit.fitted_z.size() && std::isfinite(e.fit.fitted_z[i]);
        const double z = fitted ? e.fit.fitted_z[i] : (e.fit.params[i] - p.null_value) / e.fit.stderr_[i];
        w += z * z;
        dof += 1;
      }
      if (vanished && dof == 0 && std::any_of(ps.begin(), ps.end(), [](const ParamInfo& q) { return std::isfinite(q.null_value); })) {
        // the effect sits where it vanishes: the model is its parent's, and a
        // lower error is the fit escaping the parent's local minimum, not the effect
        e.significant = false;
        e.vanishes = true;
      } else if (dof > 0) {
        e.wald = w;
        e.wald_threshold = chi2_quantile(opt.confidence, dof);
        e.significant = w >= e.wald_threshold;
      } else {
        e.significant = true;  // no parameter with a null value: validation alone
      }
    }
  }

  /// Fits and judges one model; parent: the model it extends (null for the base).
  /// evaluate_candidate, or, where the fit throws, the candidate as not
  /// ranked with the reason (every candidate pool of the ladder: a step, the
  /// pairs, the backward step).
  Evaluation try_candidate(const std::string& spec, const std::string& effect_name, bool per_file_form,
                           const Evaluation* parent, bool shared_from, double stop_above) const {
    try {
      return evaluate_candidate(spec, effect_name, per_file_form, parent, shared_from, stop_above);
    } catch (const std::exception& ex) {
      Evaluation c;
      c.model = c.label = spec;
      c.effect = effect_name;
      c.valid = false;
      c.status = std::string("could not be fitted: ") + ex.what();
      c.status_kind = FitStatus::kNotFitted;
      c.validation_rms_heading_deg = INFINITY;
      return c;
    }
  }

  /// `shared_from`: the backward step, `parent`'s own model with effect
  /// `effect_name` made one value for every file (a smaller model: it may fit
  /// worse, which is its result).
  /// `stop_above`: the validation error above which it cannot pass (the
  /// held-out fits stop there; see validate).
  Evaluation evaluate_candidate(const std::string& spec, const std::string& effect_name, bool per_file_form,
                                const Evaluation* parent, bool shared_from = false,
                                double stop_above = INFINITY) const {
    Evaluation e;
    e.model = spec;
    e.effect = effect_name;
    const Model model = Model::parse(spec);
    const Effect* effect = nullptr;
    for (const auto& x : model.effects())
      if (x->name() == effect_name) effect = x.get();
    if (parent)  // (those of an effect this candidate replaces leave with it)
      for (const auto& n : parent->per_file)
        if (model.find_param(n) && !(shared_from && n.rfind(effect_name + ".", 0) == 0)) e.per_file.push_back(n);
    if (per_file_form && effect) {
      e.form = "per file";
      for (const auto& p : effect->params())
        if (p.per_file) e.per_file.push_back(effect_name + "." + p.name);
    }
    e.label = spec;
    for (size_t i = 0; i < e.per_file.size(); ++i)
      e.label += (i ? ", " : " (per file: ") + e.per_file[i] + (i + 1 == e.per_file.size() ? ")" : "");
    e.added_parameters = effect ? (per_file_form ? effect->added_parameters() * files.size()
                                                 : effect->added_parameters())
                                : 0;
    const auto nested = parent ? nested_start(parent->fit, model) : std::vector<std::pair<std::string, double>>{};
    // the effect's own start, from what the diagnosis knows (the residual's line)
    const auto ps = effect ? effect->params() : std::vector<ParamInfo>{};
    std::vector<double> s0(ps.size());
    if (effect) effect->start(summary, s0.data());
    auto start = nested;
    if (!shared_from)  // (made shared, it starts from its mean over the files: in `nested`)
      for (size_t j = 0; j < ps.size(); ++j) start.push_back({effect_name + "." + ps[j].name, s0[j]});
    e.fit = fit_from_starts(&e, start, effect, parent ? &parent->fit : nullptr);
    // (an effect that does not hold its parent as a special case may fit worse: a result)
    bool extends = !effect || effect->extends_parent();
    if (effect && parent)  // (or it replaces its own special case, which the parent holds)
      for (const auto& g : effect->generalises())
        extends = extends || Model::parse(parent->model).has_effect(g);
    // (1 %: the fits' own stopping tolerance is a fraction of that)
    auto worse = [&](const FitResult& f) {
      return !(f.sim_rms_heading_deg <= parent->rms_heading_deg * 1.01 + 1e-9);
    };
    if (parent && effect && extends && !shared_from && worse(e.fit)) {
      // Refitted from the model it extends itself: the effect's parameters
      // where it vanishes (a rate limit at its largest rate; a second order
      // with T3 = T2, its zero cancelling its pole), so the fit starts at the
      // parent's error; only if that fails too is it a failed fit.
      auto strict = nested;
      for (size_t j = 0; j < ps.size(); ++j)
        strict.push_back({effect_name + "." + ps[j].name,
                          std::isfinite(ps[j].null_value) ? ps[j].null_value
                                                          : std::isfinite(ps[j].upper) ? ps[j].upper : s0[j]});
      if (effect->makes_second_order() && model.find_param("nomoto2.T1")) {
        double T1 = 0;
        for (const auto& [n, v] : strict)
          if (n == "nomoto2.T1") T1 = v;
        const double t2 = 0.1 * std::max(std::abs(T1), 1.0);
        strict.push_back({"nomoto2.T2", t2});
        strict.push_back({"nomoto2.T3", t2});
      }
      FitResult r = fit_model(files, e.model, options_for(e.per_file, strict, &parent->fit));
      count_fit(e);
      if (rankable(r) && r.converged && r.sim_rms_heading_deg < e.fit.sim_rms_heading_deg) e.fit = r;
    }
    e.rms_heading_deg = e.fit.sim_rms_heading_deg;

    // may it be ranked?
    e.valid = true;
    e.status = "ok";
    e.status_kind = FitStatus::kOk;
    auto invalid = [&](FitStatus kind, const std::string& why) {
      if (e.valid) e.status = why, e.status_kind = kind;
      e.valid = false;
    };
    if (!e.fit.converged) invalid(FitStatus::kFailedFit, "failed fit: " + e.fit.termination);
    // (continuity: multiple shooting joined by penalties, judged on the whole run like single shooting)
    if (!e.fit.whole_run())
      invalid(FitStatus::kMultipleShooting, "the fit switched to multiple shooting (the whole-run simulation collapses or diverges): "
              "not ranked on its segment-wise error");
    if (!std::isfinite(e.fit.sim_rms_heading_deg)) invalid(FitStatus::kDiverges, "the whole-run simulation diverges");
    for (size_t i = 0; i < e.fit.names.size(); ++i)
      if (!e.fit.fixed[i] && !std::isfinite(e.fit.stderr_[i]))
        invalid(FitStatus::kUnboundedError, "unbounded standard error of " + e.fit.names[i] + ": the data do not determine it");
    if (parent && e.valid && extends && !shared_from && worse(e.fit))
      invalid(FitStatus::kFitsWorse, "fits worse than the model it extends (" + fmt(e.rms_heading_deg, 3) + " against " +
              fmt(parent->rms_heading_deg, 3) + " deg): a failed fit, not a result");
    if (e.valid) validate(&e, stop_above);
    else e.validation_rms_heading_deg = INFINITY;

    // significance of the effect's own parameters against their null values
    if (effect && e.valid) judge_significance(e, model, *effect, effect_name);
    return e;
  }
};

/// The model with `effect` added; the effects it holds as special cases
/// (generalises()) leave the model, since it replaces them.
std::string spec_plus(const std::string& spec, const std::string& effect) {
  const auto added = make_effect(effect);
  std::string out, part;
  std::istringstream in(spec);
  while (std::getline(in, part, '+'))
    if (!holds_special_case(*added, part)) out += (out.empty() ? "" : "+") + part;
  return out + "+" + effect;
}

}  // namespace

void check_campaign(const std::vector<TimeSeries>& files) {
  if (files.empty()) throw std::invalid_argument("diagnose needs at least one file");
  bool any_helm = false;
  for (const auto& ts : files) {
    const std::string name = ts.source.empty() ? "series" : ts.source;
    if (ts.size() < 50)
      throw std::invalid_argument(name + ": " + std::to_string(ts.size()) +
                                  " samples; a diagnosis needs at least 50 per file");
    if (!ts.has_rudder() && !ts.has_rudder_cmd())
      throw std::invalid_argument(name + ": neither rudder_deg nor rudder_cmd_deg: nothing drives the model");
    for (size_t i = 0; i < ts.size(); ++i) {
      const int line = static_cast<int>(i) + 2;  // header is line 1
      auto bad = [&](double v) { return !std::isfinite(v); };
      if (bad(ts.t_s[i]) || bad(ts.heading_deg[i]) || (ts.has_rudder() && bad(ts.rudder_deg[i])) ||
          (ts.has_rudder_cmd() && !ts.has_rudder() && bad(ts.rudder_cmd_deg[i])) || (ts.has_yaw_rate() && bad(ts.yaw_rate_degps[i])) ||
          (ts.has_speed() && bad(ts.speed_mps[i])))
        throw std::invalid_argument(name + ": line " + std::to_string(line) + ": a value is not a finite number");
      if (i > 0 && !(ts.t_s[i] > ts.t_s[i - 1]))
        throw std::invalid_argument(name + ": line " + std::to_string(line) + ": time " + fmt(ts.t_s[i], 9) +
                                    " s does not increase (previous " + fmt(ts.t_s[i - 1], 9) + " s)");
    }
    const auto& d = ts.rudder_cmd_complete() || !ts.has_rudder() ? ts.rudder_cmd_deg : ts.rudder_deg;
    const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    if (*hi - *lo > 0.5) any_helm = true;
    // units and signs (a heading in radians, a yaw rate in rad/s or of the
    // wrong sign): the check every verb that reads a recording makes
    check_recording_units(ts);
  }
  if (!any_helm)
    throw std::invalid_argument("the rudder never moves (by more than 0.5 deg) in any file: "
                                "the campaign does not excite the steering dynamics");
}

Diagnosis diagnose(const std::vector<TimeSeries>& files, const DiagnoseOptions& opt) {
  check_campaign(files);
  if (opt.base != "nomoto1" && opt.base != "nomoto2")
    throw std::invalid_argument("base model must be nomoto1 or nomoto2 (got '" + opt.base + "')");
  if (!(opt.margin > 0 && opt.margin < 1)) throw std::invalid_argument("margin must be in (0, 1)");
  Diagnosis D;
  for (const auto& f : files) D.inputs.push_back(f.source);
  Ladder L{files, opt, summarise_data(files)};
  D.rule = "accept the candidate with the lowest leave-one-manoeuvre-out validation error (whole-run simulation "
           "of each held-out file, parameters fixed, initial state estimated) if it is at least " +
           fmt(100 * opt.margin, 3) + " % below the current model's, the heading error it explains (sqrt of the difference of the squared "
           "validation errors) is at least the heading noise estimated from the data, and the Wald statistic of its parameters "
           "(against the values at which the effect vanishes; standard errors scaled by the residual's "
           "autocorrelation) exceeds the chi-square quantile at " + fmt(100 * opt.confidence, 4) +
           " %; candidates within that margin of the best cannot be told apart and the one adding fewer "
           "parameters wins; repeat until nothing is accepted";
  D.stderr_method = "standard errors from the Jacobian, scaled by sqrt(N / N_eff) with N / N_eff = 1 + 2 sum "
                    "rho_k of the heading residual's autocorrelation (effective sample size)";

  std::vector<std::string> catalog = opt.effects.empty() ? effect_names() : opt.effects;
  for (const auto& name : catalog) make_effect(name);  // unknown names fail here, with the known ones
  // what the data cannot test, once
  std::vector<std::string> testable;
  for (const auto& name : catalog) {
    if (opt.base == "nomoto2" && name == "second_order") continue;
    const auto e = make_effect(name);
    const std::string why = e->untestable(L.summary);
    if (!why.empty()) D.untestable.push_back({name, why});
    else testable.push_back(name);
  }

  L.say("diagnose: fitting " + opt.base + " to " + std::to_string(files.size()) + " files");
  // the base: one fit, and a fit and an evaluation per held-out file
  L.fits_planned = 1 + (files.size() > 1 ? 2 * files.size() : 0);
  Evaluation current = L.evaluate_candidate(opt.base, "", false, nullptr);
  if (!current.valid)
    L.say("diagnose: the base model " + opt.base + " is not a sound fit: " + current.status);
  current.accepted = true;
  current.verdict = "base model";
  current.verdict_class = VerdictClass::kBase;
  D.base = current;
  D.accepted_path.push_back(current);
  std::vector<std::string> in_model;

  bool analysed = false;  // D holds the residual analysis of `current`
  for (int step = 0; step < opt.max_steps; ++step) {
    // what the current model leaves (its line starts a periodic effect)
    analyse_residuals(files, current.fit, &D);
    analysed = true;
    L.summary.residual_period_s = NAN;
    L.summary.residual_amplitude_deg = NAN;
    for (const auto& u : D.unexplained)
      if (u.kind == "periodic") L.summary.residual_period_s = u.period_s, L.summary.residual_amplitude_deg = u.amplitude_deg;
    LadderStep S;
    S.from = current.label;
    S.from_validation_rms_deg = current.validation_rms_heading_deg;
    std::vector<std::pair<std::string, bool>> jobs;  // effect, per-file form
    for (const auto& name : testable) {
      if (std::find(in_model.begin(), in_model.end(), name) != in_model.end()) continue;
      // (an effect that one in the model holds as a special case is in it already)
      bool held = false;
      for (const auto& m : in_model) held = held || holds_special_case(*make_effect(m), name);
      if (held) continue;
      const auto eff = make_effect(name);
      bool has_pf = false;
      for (const auto& p : eff->params()) has_pf = has_pf || p.per_file;
      for (int form = 0; form < (has_pf && files.size() > 1 ? 2 : 1); ++form) jobs.push_back({name, form == 1});
    }
    // the candidates are independent: fit them on the machine's cores (the
    // result does not depend on the order they finish in)
    S.candidates.resize(jobs.size());
    {  // the plan: each candidate as many fits as the last step's took on average
      double per = static_cast<double>(D.base.fits);
      if (!D.steps.empty() && !D.steps.back().candidates.empty()) {
        double sum = 0;
        for (const auto& c : D.steps.back().candidates) sum += c.fits;
        per = sum / static_cast<double>(D.steps.back().candidates.size());
      }
      L.fits_planned = L.fits_done + static_cast<size_t>(std::ceil(per * static_cast<double>(jobs.size())));
    }
    // a validation error above this fails the rule (10 % below the current
    // model's, explaining at least the noise): the held-out fits stop there
    const double pass_below = pass_below_deg(current.validation_rms_heading_deg, D.noise_deg, opt.margin);
    parallel_for(jobs.size(), [&](size_t j) {
      {
        Evaluation c = L.try_candidate(spec_plus(current.model, jobs[j].first), jobs[j].first, jobs[j].second,
                                       &current, false, pass_below);
        L.say("diagnose: step " + std::to_string(step + 1) + ": " + c.label + ": RMS " + fmt(c.rms_heading_deg, 3) +
              " deg, validation " + validation_in_words(c, files.size()) +
              (c.valid ? std::string() : " (" + c.status + ")"));
        S.candidates[j] = std::move(c);
      }
    });
    // the rule
    const double cur = current.validation_rms_heading_deg;
    const double noise = D.noise_deg;
    std::vector<int> pass;
    for (size_t i = 0; i < S.candidates.size(); ++i) {
      auto& c = S.candidates[i];
      c.verdict_class = judge(c, cur, noise, opt.margin);
      switch (c.verdict_class) {
        case VerdictClass::kNotRanked:
          c.verdict = "not ranked: " + c.status;
          if (c.status_kind == FitStatus::kUnboundedError) {
            bool listed = false;
            for (const auto& u : D.untestable) listed = listed || u.effect == c.effect;
            if (!listed) D.untestable.push_back({c.effect, "the campaign does not excite it (" + c.status + ")"});
          }
          break;
        case VerdictClass::kNotBetter:
          c.verdict = L.judged() + " error " + validation_in_words(c, files.size()) + " is not " +
                      fmt(100 * opt.margin, 3) + " % below " + fmt(cur, 3) + " deg";
          break;
        case VerdictClass::kBelowNoise:
          c.verdict = "explains a heading error of " + std::string(c.validation_stopped ? "at most " : "") +
                      fmt(explained_deg(cur, c.validation_rms_heading_deg), 3) +
                      " deg RMS, less than the heading noise " + fmt(noise, 3) +
                      " deg: statistically visible, physically negligible";
          break;
        case VerdictClass::kVanishes:
          c.verdict = "its parameters sit where the effect vanishes: the same model as " + current.label +
                      ", a lower error only from a different local minimum of the fit";
          break;
        case VerdictClass::kNotSignificant:
          c.verdict = "not significant: Wald " + fmt(c.wald, 3) + " below the chi-square threshold " +
                      fmt(c.wald_threshold, 3);
          break;
        default:
          c.verdict_class = VerdictClass::kNone;  // (set below: accepted, outranked or tied)
          pass.push_back(static_cast<int>(i));
      }
    }
    if (pass.empty()) {
      // A pair that only together explains the data: the best candidate that
      // passes the rule but for its significance (its standard errors come
      // from the coloured residual the missing partner leaves) is tried with
      // each other effect; the pair is accepted when it passes the whole rule
      // and both effects' parameters are significant in it.
      int lone = -1;
      for (size_t i = 0; i < S.candidates.size(); ++i) {
        const auto& c = S.candidates[i];
        if (fails_only_on_significance(c, cur, noise, opt.margin) &&
            (lone < 0 || c.validation_rms_heading_deg < S.candidates[lone].validation_rms_heading_deg))
          lone = static_cast<int>(i);
      }
      if (lone >= 0) {
        const Evaluation A = S.candidates[lone];
        std::vector<std::pair<std::string, bool>> partners;
        for (const auto& j : jobs)
          if (j.first != A.effect && !holds_special_case(*make_effect(A.effect), j.first) &&
              !holds_special_case(*make_effect(j.first), A.effect))
            partners.push_back(j);
        std::vector<Evaluation> pairs(partners.size());
        parallel_for(partners.size(), [&](size_t j) {
          pairs[j] = L.try_candidate(spec_plus(A.model, partners[j].first), partners[j].first, partners[j].second, &A,
                                     false, pass_below);
        });
        std::vector<int> together;  // the pairs that pass the whole rule
        for (size_t j = 0; j < pairs.size(); ++j) {
          auto& P = pairs[j];
          Evaluation withA = P;  // A's parameters in the pair's fit
          if (P.valid) L.judge_significance(withA, Model::parse(P.model), *make_effect(A.effect), A.effect);
          P.verdict_class = judge_pair(P, withA, cur, noise, opt.margin);
          switch (P.verdict_class) {
            case VerdictClass::kNotRanked:
              P.verdict = "not ranked: " + P.status;
              break;
            case VerdictClass::kNotBetter:
              P.verdict = "together with " + A.effect + ": " + L.judged() + " error " +
                          validation_in_words(P, files.size()) + " is not " + fmt(100 * opt.margin, 3) +
                          " % below " + fmt(cur, 3) + " deg";
              break;
            case VerdictClass::kVanishes:
              P.verdict = "together with " + A.effect + ": an effect sits where it vanishes";
              break;
            case VerdictClass::kNotSignificant:
              P.verdict = "together with " + A.effect + ": not significant (Wald " + fmt(withA.wald, 3) + " and " +
                          fmt(P.wald, 3) + ")";
              break;
            default:  // passes the whole rule together
              together.push_back(static_cast<int>(j));
              P.verdict = "accepted together with " + A.effect + ": " + L.judged() + " " + fmt(cur, 3) + " -> " +
                          fmt(P.validation_rms_heading_deg, 3) + " deg, Wald " + fmt(withA.wald, 3) + " (" +
                          A.effect + ") and " + fmt(P.wald, 3) + " (" + P.effect + ") >= " + fmt(P.wald_threshold, 3);
          }
        }
        // ties, as in a step: within the margin of the best pair, the one adding fewer parameters
        const int paired = choose(pairs, together, opt.margin).chosen;
        for (int j : together)
          if (j != paired) {
            pairs[j].verdict_class = VerdictClass::kOutranked;
            pairs[j].verdict = "passes the rule together with " + A.effect + ", but " + pairs[paired].label +
                               (pairs[j].added_parameters > pairs[paired].added_parameters
                                    ? " is as good with fewer parameters"
                                    : " validates better");
          }
        if (paired >= 0) {
          S.candidates[lone].verdict += "; alone, but with a partner it is accepted below";
          const size_t at = S.candidates.size();
          for (auto& P : pairs) S.candidates.push_back(std::move(P));
          auto& c = S.candidates[at + paired];
          c.accepted = true;
          c.verdict_class = VerdictClass::kAccepted;
          c.added_parameters += A.added_parameters;
          S.accepted = static_cast<int>(at + paired);
          L.say("diagnose: accepted " + c.label);
          for (const std::string& e : {A.effect, c.effect}) {
            for (const auto& g : make_effect(e)->generalises()) {
              if (std::find(in_model.begin(), in_model.end(), g) == in_model.end()) continue;
              in_model.erase(std::remove(in_model.begin(), in_model.end(), g), in_model.end());
              D.missing_effects.erase(std::remove(D.missing_effects.begin(), D.missing_effects.end(), g),
                                      D.missing_effects.end());
            }
            D.missing_effects.push_back(e);
            in_model.push_back(e);
          }
          current = c;
          analysed = false;
          D.accepted_path.push_back(c);
          D.steps.push_back(std::move(S));
          continue;
        }
        for (auto& P : pairs) S.candidates.push_back(std::move(P));
      }
      D.steps.push_back(std::move(S));
      break;
    }
    const Choice choice = choose(S.candidates, pass, opt.margin);
    const int chosen = choice.chosen;
    const std::vector<int>& tied = choice.tied;
    for (int i : tied) {
      if (i == chosen || S.candidates[i].effect == S.candidates[chosen].effect) continue;
      Indistinguishable x{S.candidates[chosen].label, S.candidates[i].label, ""};
      for (const auto& [other, why] : make_effect(S.candidates[chosen].effect)->look_alikes())
        if (other == S.candidates[i].effect) x.reason = why;
      if (x.reason.empty())
        for (const auto& [other, why] : make_effect(S.candidates[i].effect)->look_alikes())
          if (other == S.candidates[chosen].effect) x.reason = why;
      if (!x.reason.empty()) x.reason += "; ";
      x.reason += L.judged() + " errors " + fmt(S.candidates[chosen].validation_rms_heading_deg, 3) + " and " +
                  fmt(S.candidates[i].validation_rms_heading_deg, 3) + " deg differ by less than " +
                  fmt(100 * opt.margin, 3) + " %: the one adding fewer parameters (" +
                  std::to_string(S.candidates[chosen].added_parameters) + " against " +
                  std::to_string(S.candidates[i].added_parameters) + ") is kept";
      D.indistinguishable.push_back(x);
      S.candidates[i].verdict_class = VerdictClass::kTiedMoreParameters;
      S.candidates[i].verdict = "as good as " + S.candidates[chosen].label + " but adds more parameters";
    }
    for (int i : pass)
      if (i != chosen && S.candidates[i].verdict_class == VerdictClass::kNone)
        S.candidates[i].verdict_class = VerdictClass::kOutranked, S.candidates[i].verdict = "passes the rule, but " + S.candidates[chosen].label + (L.files.size() < 2 ? " fits better" : " validates better");
    auto& c = S.candidates[chosen];
    c.accepted = true;
    c.verdict_class = VerdictClass::kAccepted;
    c.verdict = "accepted: " + L.judged() + " " + fmt(cur, 3) + " -> " + fmt(c.validation_rms_heading_deg, 3) + " deg" +
                (std::isfinite(c.wald) ? ", Wald " + fmt(c.wald, 3) + " >= " + fmt(c.wald_threshold, 3) : std::string(", no parameter to test: " + L.judged() + " alone"));
    S.accepted = chosen;
    L.say("diagnose: accepted " + c.label);
    // an effect it holds as a special case leaves the model (and the named ones)
    for (const auto& g : make_effect(c.effect)->generalises()) {
      if (std::find(in_model.begin(), in_model.end(), g) == in_model.end()) continue;
      c.verdict += "; it replaces " + g + ", its special case";
      in_model.erase(std::remove(in_model.begin(), in_model.end(), g), in_model.end());
      D.missing_effects.erase(std::remove(D.missing_effects.begin(), D.missing_effects.end(), g), D.missing_effects.end());
    }
    D.missing_effects.push_back(c.effect);
    in_model.push_back(c.effect);
    current = c;
    analysed = false;
    D.accepted_path.push_back(c);
    D.steps.push_back(std::move(S));
  }
  // The backward step: is every choice still needed now that the later
  // effects are in? Each per-file effect made one value for every file, and
  // each accepted effect left out, is judged against the final model by the
  // same margin: where the bigger model does not validate 10 % better, the
  // smaller is kept (the smallest model the data support). One pass; the
  // best smaller model wins.
  if (!D.missing_effects.empty()) {
    LadderStep B;
    B.backward = true;
    B.from = current.label;
    B.from_validation_rms_deg = current.validation_rms_heading_deg;
    std::vector<std::pair<std::string, std::string>> smaller;  // spec, effect made shared ("" : left out)
    std::vector<std::string> effects_pf;
    for (const auto& n : current.per_file) {
      const std::string e = n.substr(0, n.find('.'));
      if (std::find(effects_pf.begin(), effects_pf.end(), e) == effects_pf.end()) effects_pf.push_back(e);
    }
    for (const auto& e : effects_pf) smaller.push_back({current.model, e});
    std::vector<std::string> left_out;
    for (const auto& e : D.missing_effects) {
      std::string spec, part;
      std::istringstream in(current.model);
      while (std::getline(in, part, '+'))
        if (part != e) spec += (spec.empty() ? "" : "+") + part;
      if (spec != current.model) smaller.push_back({spec, ""}), left_out.push_back(e);
    }
    B.candidates.resize(smaller.size());
    parallel_for(smaller.size(), [&](size_t j) {
      // (above this the bigger model validates 10 % better: still needed)
      B.candidates[j] = L.try_candidate(smaller[j].first, smaller[j].second, false, &current, true,
                                        current.validation_rms_heading_deg / (1.0 - opt.margin));
    });
    size_t k = 0;  // the left-out effects, in order
    int keep = -1;
    for (size_t j = 0; j < B.candidates.size(); ++j) {
      auto& c = B.candidates[j];
      const std::string what = smaller[j].second.empty() ? "without " + left_out[k++]
                                                         : smaller[j].second + " one value for every file";
      c.effect = smaller[j].second.empty() ? left_out[k - 1] : smaller[j].second;
      c.form = smaller[j].second.empty() ? "left out" : "shared";
      if (!c.valid) {
        c.verdict_class = VerdictClass::kNotRanked;
        c.verdict = what + ": not ranked: " + c.status;
        continue;
      }
      const double cur = current.validation_rms_heading_deg;
      if (still_needed(cur, c.validation_rms_heading_deg, opt.margin)) {
        c.verdict_class = VerdictClass::kStillNeeded;
        c.verdict = what + ": " + current.label + " validates 10 % better (" + fmt(cur, 3) + " deg against " +
                    validation_in_words(c, files.size(), "it is worse either way") + "): still needed";
        continue;
      }
      c.verdict_class = VerdictClass::kNotWorse;
      c.verdict = what + ": not 10 % worse than " + current.label + " (" + fmt(cur, 3) + " deg)";
      if (keep < 0 || c.validation_rms_heading_deg < B.candidates[keep].validation_rms_heading_deg)
        keep = static_cast<int>(j);
    }
    if (keep >= 0) {
      auto& c = B.candidates[keep];
      c.accepted = true;
      c.verdict_class = VerdictClass::kAccepted;
      c.verdict += ": the smaller model is kept";
      B.accepted = keep;
      if (c.form == "left out")
        D.missing_effects.erase(std::remove(D.missing_effects.begin(), D.missing_effects.end(), c.effect),
                                D.missing_effects.end());
      D.indistinguishable.push_back({c.label, current.label,
                                     "the backward step: " + current.label + " does not validate 10 % better than " +
                                         c.label + " (" + fmt(current.validation_rms_heading_deg, 3) + " against " +
                                         fmt(c.validation_rms_heading_deg, 3) + " deg): the smaller is kept"});
      L.say("diagnose: backward step keeps " + c.label);
      current = c;
      analysed = false;
      D.accepted_path.push_back(c);
    }
    D.steps.push_back(std::move(B));
  }
  D.final = current;
  if (!analysed) analyse_residuals(files, current.fit, &D);
  // An effect found untestable in one step (an unbounded error from one
  // parent) but accepted in a later one was testable after all.
  D.untestable.erase(std::remove_if(D.untestable.begin(), D.untestable.end(),
                                    [&](const Untestable& u) {
                                      return std::find(D.missing_effects.begin(), D.missing_effects.end(),
                                                       u.effect) != D.missing_effects.end();
                                    }),
                     D.untestable.end());
  // Where the speed fell by a quarter or more and the speed-scaled indices were tried (or are in
  // the model) but the error stays, the manoeuvre is beyond a Nomoto model.
  bool speed_in_model = false;
  std::string speed_effects;  // those in the model, else those tried
  const Model final_model = Model::parse(current.model);
  for (const auto& x : final_model.effects())
    if (x->needs_speed()) {
      speed_in_model = true;
      speed_effects += (speed_effects.empty() ? "" : ", ") + x->name();
    }
  bool speed_tried = speed_in_model;
  if (!speed_in_model)
    for (const auto& name : testable)
      if (make_effect(name)->needs_speed()) speed_effects += (speed_effects.empty() ? "" : ", ") + name;
  for (const auto& s : D.steps)
    for (const auto& c : s.candidates) speed_tried = speed_tried || (!c.effect.empty() && make_effect(c.effect)->needs_speed());
  for (auto& u : D.unexplained)
    if (u.kind == "window" && speed_tried && u.speed_loss >= 0.25)
      u.hint = "speed falls " + fmt(100 * u.speed_loss, 2) + " % here" +
               (u.segment.empty() ? std::string() : " (" + u.segment + ")") +
               " and the speed-scaled indices (" + speed_effects + ", " +
               (speed_in_model ? "in the model" : "tried, not accepted") +
               ") do not follow it: with a quarter of the speed lost the drift angle and "
               "the flow change beyond what speed-scaled indices hold; a manoeuvre beyond a Nomoto model, or "
               "one the other manoeuvres pull the model away from: diagnose it apart to tell";
  // Each segment's verdict on the final model: at the noise; beyond a Nomoto
  // model where the speed has halved (Nomoto's indices linearise about the
  // approach speed; a tight turn that halves it has drift angles far outside
  // that) and the speed-scaled indices were tried; else what the model misses.
  for (auto& R : D.residuals) {
    const double noise = std::max(R.noise_deg, D.noise_deg);
    for (auto& seg : R.segments) {
      if (!std::isfinite(seg.rms_heading_deg)) continue;
      const std::string rms = fmt(seg.rms_heading_deg, 3) + " deg";
      if (seg.rms_heading_deg <= 3.0 * noise) {
        seg.verdict = "explained: " + rms + ", at the noise (" + fmt(noise, 2) + " deg)";
      } else if (std::isfinite(seg.speed_loss) && seg.speed_loss >= 0.5 && speed_tried) {
        seg.verdict = "beyond a Nomoto model: " + rms + " with the speed down " + fmt(100 * seg.speed_loss, 2) +
                      " %; speed-scaled indices (" + speed_effects + (speed_in_model ? ", in the model" : ", tried") +
                      ") do not hold the drift angle and the flow of so slow a turn";
      } else if (seg.kind == "rudder released") {
        seg.verdict = "not explained: " + rms + " after the rudder was brought back: the ship's own stability "
                      "(course-unstable: it keeps turning, a spiral loop) differs from the model's";
      } else {
        seg.verdict = "not explained: " + rms + ", " + fmt(seg.rms_heading_deg / noise, 2) + " times the noise";
      }
    }
  }
  // Segments beyond a Nomoto model pull the shared indices away from the others.
  bool any_beyond = false;
  for (const auto& R : D.residuals)
    for (const auto& seg : R.segments) any_beyond = any_beyond || seg.verdict.rfind("beyond", 0) == 0;
  if (any_beyond)
    for (auto& R : D.residuals)
      for (auto& seg : R.segments)
        if (seg.verdict.rfind("not explained", 0) == 0)
          seg.verdict += "; the segments beyond a Nomoto model pull the shared indices away from this one: "
                         "diagnose the files without them apart";
  D.in_sample = files.size() < 2;
  D.fits = D.base.fits;
  for (const auto& s : D.steps)
    for (const auto& c : s.candidates) D.fits += c.fits;
  return D;
}

}  // namespace nomoto
