// The model ladder (nomoto/diagnose/diagnose.hpp): the campaign checked,
// the base fitted, then step by step every effect not yet in the model tried
// as a candidate (candidates.cpp) and the one the rule (rule.hpp) accepts
// added; a pair where a lone effect fails only on significance; the
// backward step, the branches at look-alike ties and the end of a path
// (paths.cpp); and the verdicts on what is left (verdicts.cpp).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nomoto/core/format.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/core/units.hpp"
#include "rule.hpp"
#include "search.hpp"
#include "verdicts.hpp"

namespace nomoto {
namespace diagnose_detail {

/// The residual of `current` analysed; its strongest line starts a periodic effect.
void Search::analyse_current() {
  analyse_residuals(files, current.fit, &D);
  analysed = true;
  L.summary.residual_period_s = NAN;
  L.summary.residual_amplitude_deg = NAN;
  for (const auto& u : D.unexplained)
    if (u.kind == FindingKind::kPeriodic)
      L.summary.residual_period_s = u.period_s, L.summary.residual_amplitude_deg = u.amplitude_deg;
}

/// A step's candidates: each testable effect not in the model (nor held as
/// a special case by one in it), shared and, where it may be, per file.
std::vector<std::pair<std::string, bool>> Search::step_candidates() const {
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
  return jobs;
}

/// The plan: each candidate as many fits as the last step's took on average.
void Search::plan(size_t n) {
  double per = static_cast<double>(D.base.fits);
  if (!D.steps.empty() && !D.steps.back().candidates.empty()) {
    double sum = 0;
    for (const auto& c : D.steps.back().candidates) sum += c.fits;
    per = sum / static_cast<double>(D.steps.back().candidates.size());
  }
  L.fits_planned = L.fits_done + static_cast<size_t>(std::ceil(per * static_cast<double>(n)));
}

/// The rule on each candidate of S (its verdict); the indices that pass.
std::vector<int> Search::judge_step(LadderStep& S) {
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
  return pass;
}

/// `effects` are in the model now; those they hold as special cases leave
/// it (and the named ones), which c's verdict says where `say` is set.
void Search::take(Evaluation* c, const std::vector<std::string>& effects, bool say) {
  for (const std::string& e : effects) {
    for (const auto& g : make_effect(e)->generalises()) {
      if (std::find(in_model.begin(), in_model.end(), g) == in_model.end()) continue;
      if (say) c->verdict += "; it replaces " + g + ", its special case";
      in_model.erase(std::remove(in_model.begin(), in_model.end(), g), in_model.end());
      D.missing_effects.erase(std::remove(D.missing_effects.begin(), D.missing_effects.end(), g),
                              D.missing_effects.end());
    }
    D.missing_effects.push_back(e);
    in_model.push_back(e);
  }
  current = *c;
  analysed = false;
  D.accepted_path.push_back(*c);
}

/// Where no candidate passes: a pair that only together explains the
/// data. The best candidate that passes the rule but for its significance
/// (its standard errors come from the coloured residual the missing
/// partner leaves) is tried with each other effect; the pair is accepted
/// when it passes the whole rule and both effects' parameters are
/// significant in it. True when a pair is accepted (S then holds it).
bool Search::pair_step(LadderStep& S, const std::vector<std::pair<std::string, bool>>& jobs, double pass_below) {
  const double cur = current.validation_rms_heading_deg;
  const double noise = D.noise_deg;
  int lone = -1;
  for (size_t i = 0; i < S.candidates.size(); ++i) {
    const auto& c = S.candidates[i];
    if (fails_only_on_significance(c, cur, noise, opt.margin) &&
        (lone < 0 || c.validation_rms_heading_deg < S.candidates[lone].validation_rms_heading_deg))
      lone = static_cast<int>(i);
  }
  if (lone < 0) return false;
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
  if (paired < 0) {
    for (auto& P : pairs) S.candidates.push_back(std::move(P));
    return false;
  }
  S.candidates[lone].verdict += "; alone, but with a partner it is accepted below";
  const size_t at = S.candidates.size();
  for (auto& P : pairs) S.candidates.push_back(std::move(P));
  auto& c = S.candidates[at + paired];
  c.accepted = true;
  c.verdict_class = VerdictClass::kAccepted;
  c.added_parameters += A.added_parameters;
  S.accepted = static_cast<int>(at + paired);
  L.say("diagnose: accepted " + c.label);
  take(&c, {A.effect, c.effect}, false);
  return true;
}

/// The passing candidate the rule chooses is accepted; look-alikes within
/// the margin are reported indistinguishable.
void Search::accept_best(LadderStep& S, const std::vector<int>& pass) {
  const double cur = current.validation_rms_heading_deg;
  const Choice choice = choose(S.candidates, pass, opt.margin);
  const int chosen = choice.chosen;
  const std::vector<int>& tied = choice.tied;
  // look-alike ties (another effect within the margin) are explored later
  // as paths of their own, from the search as it stands now
  std::vector<Pending> ties;
  for (int i : tied) {
    if (i == chosen || S.candidates[i].effect == S.candidates[chosen].effect) continue;
    const bool explored = pending && static_cast<int>(pending->size() + ties.size()) < opt.max_branches;
    if (explored) ties.push_back(Pending{D, in_model, current, LadderStep{}, i, chosen, step_no, ""});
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
    S.candidates[i].verdict_class = VerdictClass::kTiedMoreParameters;
    S.candidates[i].verdict = "as good as " + S.candidates[chosen].label + " but adds more parameters";
    if (explored) {  // (the whole paths decide: diagnose() reports them)
      ties.back().look_alike = x.reason.substr(0, x.reason.find("; "));
      S.candidates[i].verdict += "; explored as a branch of its own (see the branches)";
    } else {
      D.indistinguishable.push_back(x);
    }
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
  for (auto& p : ties) {
    p.S = S;
    pending->push_back(std::move(p));
  }
  take(&c, {c.effect}, true);
}

/// One step from `current`; false when it accepts nothing (the ladder ends).
bool Search::step(int step) {
  step_no = step;
  analyse_current();
  LadderStep S;
  S.from = current.label;
  S.from_validation_rms_deg = current.validation_rms_heading_deg;
  const auto jobs = step_candidates();
  // the candidates are independent: fit them on the machine's cores (the
  // result does not depend on the order they finish in)
  S.candidates.resize(jobs.size());
  plan(jobs.size());
  // a validation error above this fails the rule (10 % below the current
  // model's, explaining at least the noise): the held-out fits stop there
  const double pass_below = pass_below_deg(current.validation_rms_heading_deg, D.noise_deg, opt.margin);
  parallel_for(jobs.size(), [&](size_t j) {
    Evaluation c = L.try_candidate(spec_plus(current.model, jobs[j].first), jobs[j].first, jobs[j].second,
                                   &current, false, pass_below);
    L.say("diagnose: step " + std::to_string(step + 1) + ": " + c.label + ": RMS " + fmt(c.rms_heading_deg, 3) +
          " deg, validation " + validation_in_words(c, files.size()) +
          (c.valid ? std::string() : " (" + c.status + ")"));
    S.candidates[j] = std::move(c);
  });
  const std::vector<int> pass = judge_step(S);
  if (pass.empty()) {
    const bool paired = pair_step(S, jobs, pass_below);
    D.steps.push_back(std::move(S));
    return paired;
  }
  accept_best(S, pass);
  D.steps.push_back(std::move(S));
  return true;
}

}  // namespace diagnose_detail

using namespace diagnose_detail;

namespace {
/// The reported final model first, then each other final model once; and
/// the trial that tells them apart.
Diagnosis with_finalists(Diagnosis D, const std::vector<TimeSeries>& files) {
  std::vector<Evaluation> f = {D.final};
  for (auto& e : D.finalists) {
    bool seen = false;
    for (const auto& g : f) seen = seen || g.label == e.label;
    if (!seen && e.valid) f.push_back(std::move(e));
  }
  D.finalists = std::move(f);
  if (D.finalists.size() > 1) {
    D.next_trial = recommend_trial(D.finalists, files, D.noise_deg);
  } else if (!D.rudder_measured && !D.final.fit.model.empty()) {
    // a delay behind a command-only rudder: the lag may be the gear's
    const Model m = Model::parse(D.final.fit.model);
    for (const auto& e : m.effects())
      if (Ladder::has_delay(*e))
        D.next_trial = {"record the measured rudder angle (rudder_deg): the response lags the commanded rudder, and "
                        "without the rudder's own angle a lag in the gear cannot be told from a delay of the sensors",
                        NAN, NAN, {D.final.label}};
  }
  return D;
}
}  // namespace

Diagnosis diagnose(const std::vector<TimeSeries>& files, const DiagnoseOptions& opt) {
  check_campaign(files);
  if (opt.base != "nomoto1" && opt.base != "nomoto2")
    throw std::invalid_argument("base model must be nomoto1 or nomoto2 (got '" + opt.base + "')");
  if (!(opt.margin > 0 && opt.margin < 1)) throw std::invalid_argument("margin must be in (0, 1)");
  Diagnosis D;
  for (const auto& f : files) D.inputs.push_back(f.source);
  Ladder L{files, opt, summarise_data(files)};
  D.max_abs_rudder_deg = L.summary.max_abs_rudder_rad * kDeg;
  D.max_abs_yaw_rate_degps = L.summary.max_abs_yaw_rate_radps * kDeg;
  D.rudder_measured = L.summary.rudder_measured;
  D.rule = "accept the candidate with the lowest leave-one-manoeuvre-out validation error (whole-run simulation "
           "of each held-out file, parameters fixed, initial state estimated) if it is at least " +
           fmt(100 * opt.margin, 3) + " % below the current model's, the heading error it explains (sqrt of the difference of the squared "
           "validation errors) is at least the heading noise estimated from the data, and the Wald statistic of its parameters "
           "(against the values at which the effect vanishes; standard errors scaled by the residual's "
           "autocorrelation) exceeds the chi-square quantile at " + fmt(100 * opt.confidence, 4) +
           " %; candidates within that margin of the best cannot be told apart and the one adding fewer "
           "parameters wins (where they are different effects, each is followed to the ladder's end and the whole paths' "
           "final models compared by the same margin); repeat until nothing is accepted";
  D.stderr_method = "standard errors from the Jacobian, scaled by sqrt(N / N_eff) with N / N_eff = 1 + 2 sum "
                    "rho_k of the heading residual's autocorrelation (effective sample size)";

  std::vector<std::string> catalog = opt.effects.empty() ? effect_names() : opt.effects;
  for (const auto& name : catalog) make_effect(name);  // unknown names fail here, with the known ones
  // what the data cannot test, once
  std::vector<std::string> testable;
  for (const auto& name : catalog) {
    const auto e = make_effect(name);
    if (opt.base == "nomoto2" && e->makes_second_order()) continue;  // (the base is the second order)
    const std::string why = e->untestable(L.summary);
    if (!why.empty()) D.untestable.push_back({name, why});
    else testable.push_back(name);
  }

  Search search{files, opt, L, D};
  search.testable = testable;
  std::vector<Search::Pending> pending;
  search.pending = &pending;
  Evaluation& current = search.current;
  L.say("diagnose: fitting " + opt.base + " to " + std::to_string(files.size()) + " files");
  // the base: one fit, and a fit and an evaluation per held-out file
  L.fits_planned = 1 + (files.size() > 1 ? 2 * files.size() : 0);
  current = L.evaluate_candidate(opt.base, "", false, nullptr);
  if (!current.valid)
    L.say("diagnose: the base model " + opt.base + " is not a sound fit: " + current.status);
  current.accepted = true;
  current.verdict = "base model";
  current.verdict_class = VerdictClass::kBase;
  D.base = current;
  D.accepted_path.push_back(current);
  search.run(0);
  if (pending.empty()) return with_finalists(std::move(D), files);

  // each look-alike tie's branch, run to its end; the whole paths decide
  std::vector<PathEnd> ends;
  for (auto& p : pending) {
    PathEnd e;
    e.step = p.step + 1;
    e.took = p.S.candidates[p.alt].label;
    e.instead_of = p.S.candidates[p.chosen].label;
    e.look_alike = p.look_alike;
    e.shared_fits = Search::fits_of(p.D);
    e.D = search.branch(p);
    ends.push_back(std::move(e));
  }
  return with_finalists(choose_path(std::move(D), std::move(ends), files.size(), opt.margin, L.judged()), files);
}

}  // namespace nomoto
