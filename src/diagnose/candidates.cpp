// The model ladder's candidates (ladder.hpp): each fitted from its starts
// (the parent's estimate, the effect's own, the Pade relation for a delay
// behind a second order), refitted from where the effect vanishes when it
// fits worse than the model it extends, validated by leaving one manoeuvre
// out, and its parameters tested against their null values.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "ladder.hpp"
#include "rule.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/core/stats.hpp"

namespace nomoto::diagnose_detail {
namespace {

/// The parent's estimate as start values of the bigger model, by name, and
/// where second_order is added, by role (nomoto1's K and T become nomoto2's
/// K and T1). (A smaller model without the second order, in the backward
/// step, starts from the data's K and T, not the parent's.)
std::vector<std::pair<std::string, double>> nested_start(const FitResult& parent, const Model& child) {
  std::vector<std::pair<std::string, double>> s;
  const Model from = Model::parse(parent.model);
  for (size_t i = 0; i < parent.names.size(); ++i) {
    std::string n = parent.names[i];
    const ParamRole role = i < from.num_params() ? from.param_info(i).role : ParamRole::kNone;
    if (!child.find_param(n) && role != ParamRole::kNone && child.second_order() && !from.second_order())
      n = child.role_name(role);
    if (!n.empty() && child.find_param(n)) s.push_back({n, parent.params[i]});
  }
  return s;
}

/// A fit that may be ranked on its whole run (single shooting, or segments
/// joined by continuity) and whose whole run is finite; costs of other
/// criteria do not compare.
bool rankable(const FitResult& x) {
  return std::isfinite(x.sim_rms_heading_deg) && x.whole_run();
}

}  // namespace

std::string validation_in_words(const Evaluation& c, size_t n, const std::string& so) {
  if (!c.validation_stopped) return fmt(c.validation_rms_heading_deg, 3) + " deg";
  return "at least " + fmt(c.validation_rms_heading_deg, 3) + " deg (from " + std::to_string(c.validation_files_done) + " of " +
         std::to_string(n) + " held-out files: " + so + ", the rest were not fitted)";
}

std::string spec_plus(const std::string& spec, const std::string& effect) {
  const auto added = make_effect(effect);
  std::string out, part;
  std::istringstream in(spec);
  while (std::getline(in, part, '+'))
    if (!holds_special_case(*added, part)) out += (out.empty() ? "" : "+") + part;
  return out + "+" + effect;
}


void Ladder::say(const std::string& line) const {
  std::lock_guard<std::mutex> lock(say_mutex);
  if (opt.progress) opt.progress(line);
}

/// One more fit (or evaluation) of candidate e.
void Ladder::count_fit(Evaluation& e) const {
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
FitOptions Ladder::options_for(const std::vector<std::string>& per_file,
                       const std::vector<std::pair<std::string, double>>& start,
                       const FitResult* states, size_t skip) const {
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
FitResult Ladder::fit_from_starts(Evaluation* e, const std::vector<std::pair<std::string, double>>& start,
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
  const std::string kname = model.role_name(ParamRole::kGain), tname = model.role_name(ParamRole::kTimeConstant);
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
    const Model pm = Model::parse(parent->model);
    const double T1p = value_of(*parent, pm, ParamRole::kTimeConstant),
                 T2p = value_of(*parent, pm, ParamRole::kSecondTimeConstant),
                 T3p = value_of(*parent, pm, ParamRole::kLeadTime);
    const bool t2_on_bound = at_bound_of(*parent, pm, ParamRole::kSecondTimeConstant);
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
        put(model.role_name(ParamRole::kSecondTimeConstant), cancel);
        put(model.role_name(ParamRole::kLeadTime), cancel);
        FitResult r = fit_model(files, e->model, options_for(e->per_file, s, parent));
        count_fit(*e);
        if (rankable(r) && (!rankable(best) || r.sim_rms_heading_deg < best.sim_rms_heading_deg)) best = r;
      }
    }
  }
  return best;
}

/// The effect delays the measurements (its sensor_delay_s hook is not 0).
bool Ladder::has_delay(const Effect& e) {
  const auto ps = e.params();
  if (ps.size() != 1) return false;
  const double one = 1.0;
  return e.sensor_delay_s(&one) > 0;
}

double Ladder::value_of(const FitResult& f, const Model& m, ParamRole role) {
  const auto i = m.find_role(role);
  return i && *i < f.params.size() ? f.params[*i] : NAN;
}

bool Ladder::at_bound_of(const FitResult& f, const Model& m, ParamRole role) {
  const auto i = m.find_role(role);
  return i && *i < f.at_bound.size() && f.at_bound[*i];
}

/// Leave-one-manoeuvre-out: fit to the other files (from the all-files
/// estimate), simulate the held-out file with those parameters fixed.
/// The held-out files run on the pool two at a time, those the candidate
/// fits worst first; once the pooled error of the files done (over every
/// file's samples: a lower bound of the whole) exceeds `stop_above`, the
/// candidate cannot pass the rule and the rest are not fitted
/// (e->validation_stopped; the error is that lower bound). Rounds and
/// order are fixed, so the result is the same on every run and machine.
void Ladder::validate(Evaluation* e, double stop_above) const {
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
    vo.standard_errors = false;  // (only its error on the held-out file is used)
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
void Ladder::judge_significance(Evaluation& e, const Model& model, const Effect& effect,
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
Evaluation Ladder::try_candidate(const std::string& spec, const std::string& effect_name, bool per_file_form,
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
Evaluation Ladder::evaluate_candidate(const std::string& spec, const std::string& effect_name, bool per_file_form,
                              const Evaluation* parent, bool shared_from,
                              double stop_above) const {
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
    if (effect->makes_second_order() && model.find_role(ParamRole::kSecondTimeConstant)) {
      double T1 = 0;
      for (const auto& [n, v] : strict)
        if (n == model.role_name(ParamRole::kTimeConstant)) T1 = v;
      const double t2 = 0.1 * std::max(std::abs(T1), 1.0);
      strict.push_back({model.role_name(ParamRole::kSecondTimeConstant), t2});
      strict.push_back({model.role_name(ParamRole::kLeadTime), t2});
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
  if (e.valid) {
    const std::string why = not_identified(e.fit, Model::parse(e.model));
    if (!why.empty()) invalid(FitStatus::kUnboundedError, why);
  }
  if (parent && e.valid && extends && !shared_from && worse(e.fit))
    invalid(FitStatus::kFitsWorse, "fits worse than the model it extends (" + fmt(e.rms_heading_deg, 3) + " against " +
            fmt(parent->rms_heading_deg, 3) + " deg): a failed fit, not a result");
  if (e.valid) validate(&e, stop_above);
  else e.validation_rms_heading_deg = INFINITY;

  // significance of the effect's own parameters against their null values
  if (effect && e.valid) judge_significance(e, model, *effect, effect_name);
  return e;
}

}  // namespace nomoto::diagnose_detail
