// The end of a path through the ladder (search.hpp): the backward step,
// the residual analysis of the final model, and the branches at look-alike
// ties, each run to its end, and the choice among the paths.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "nomoto/core/format.hpp"
#include "nomoto/core/parallel.hpp"
#include "rule.hpp"
#include "search.hpp"
#include "verdicts.hpp"

namespace nomoto::diagnose_detail {

/// The backward step: is every choice still needed now that the later
/// effects are in? Each per-file effect made one value for every file, and
/// each accepted effect left out, is judged against the final model by the
/// same margin: where the bigger model does not validate 10 % better, the
/// smaller is kept (the smallest model the data support). One pass; the
/// best smaller model wins.
void Search::backward() {
  if (D.missing_effects.empty()) return;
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
    D.finalists.push_back(current);
    current = c;
    analysed = false;
    D.accepted_path.push_back(c);
  }
  D.steps.push_back(std::move(B));
}

/// The ladder's steps from `first` on, the backward step, and what is
/// left of the final model.
void Search::run(int first) {
  for (int s = first; s < opt.max_steps; ++s)
    if (!step(s)) break;
  backward();
  lookalike_check();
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
  write_verdicts(testable, current.model, &D);
  D.in_sample = files.size() < 2;
  D.fits = fits_of(D);
}

int Search::fits_of(const Diagnosis& d) {
  int n = d.base.fits;
  for (const auto& s : d.steps)
    for (const auto& c : s.candidates) n += c.fits;
  return n;
}

/// The branch of a look-alike tie: `alt` accepted instead, the ladder run
/// on from there to its end; the diagnosis it reaches.
Diagnosis Search::branch(Pending& p) {
  Search b{files, opt, L, p.D};
  b.testable = testable;
  b.in_model = p.in_model;
  b.current = p.current;
  LadderStep S = p.S;
  auto& main = S.candidates[p.chosen];
  auto& c = S.candidates[p.alt];
  main.accepted = false;
  main.verdict_class = VerdictClass::kTiedMoreParameters;
  main.verdict = "as good as " + c.label + ": the greedy path takes it; this branch takes " + c.label;
  c.accepted = true;
  c.verdict_class = VerdictClass::kAccepted;
  c.verdict = "accepted on a branch: as good as " + main.label + " by the rule (" + L.judged() + " " +
              fmt(c.validation_rms_heading_deg, 3) + " against " + fmt(main.validation_rms_heading_deg, 3) +
              " deg); the path from it is run to its end";
  S.accepted = p.alt;
  L.say("diagnose: branch at step " + std::to_string(p.step + 1) + ": " + c.label + " instead of " + main.label);
  b.take(&c, {c.effect}, true);
  b.D.steps.push_back(std::move(S));
  b.run(p.step + 1);
  return std::move(b.D);
}

int free_parameters(const Evaluation& e, size_t files) {
  int n = 0;
  for (size_t i = 0; i < e.fit.names.size() && i < e.fit.fixed.size(); ++i) n += e.fit.fixed[i] ? 0 : 1;
  return n + static_cast<int>(e.fit.per_file.size() * (files > 0 ? files - 1 : 0));
}

Diagnosis choose_path(Diagnosis greedy, std::vector<PathEnd> ends, size_t files, double margin,
                      const std::string& judged) {
  // Each look-alike tie's branch, run to its end: the whole paths'
  // validation decides; where it cannot (their ends within the margin), the
  // final model with fewer free parameters is kept (the greedy one where
  // they have as many) and the two are reported indistinguishable.
  Diagnosis best = std::move(greedy);
  int total_fits = best.fits;
  const int greedy_fits = best.fits;
  int best_at = -1;  // the reported path's entry in `branches` (-1: the greedy path)
  std::vector<Branch> branches;
  std::vector<Indistinguishable> tied_paths;  // paths whose ends the margin cannot tell apart
  std::vector<Evaluation> others;              // and their final models beside the reported one
  for (auto& e : ends) {
    const int shared = e.shared_fits;
    Diagnosis& b = e.D;
    Branch x;
    x.step = e.step;
    x.took = e.took;
    x.instead_of = e.instead_of;
    x.final_label = b.final.label;
    x.final_validation_rms_deg = b.final.validation_rms_heading_deg;
    x.free_parameters = free_parameters(b.final, files);
    x.missing_effects = b.missing_effects;
    x.fits = b.fits - shared;
    total_fits += x.fits;
    const double vb = x.final_validation_rms_deg, vm = best.final.validation_rms_heading_deg;
    const int pm = free_parameters(best.final, files);
    const std::string words = judged + " " + fmt(vb, 3) + " against " + fmt(vm, 3) + " deg";
    bool wins = false;
    if (b.final.label == best.final.label) {
      x.why = "ends at the same model as the reported path (" + words + ")";
    } else if (still_needed(vb, vm, margin)) {
      wins = true;
      x.why = "its final model validates " + fmt(100 * margin, 3) + " % better than " + best.final.label +
              " (" + words + ")";
    } else if (still_needed(vm, vb, margin)) {
      x.why = "the reported path's final model " + best.final.label + " validates " + fmt(100 * margin, 3) +
              " % better (" + words + ")";
    } else {
      wins = x.free_parameters < pm;
      x.why = "the two paths end within " + fmt(100 * margin, 3) + " % of each other (" + words + "); " +
              (wins ? "this one has fewer free parameters (" + std::to_string(x.free_parameters) + " against " +
                          std::to_string(pm) + ")"
                    : x.free_parameters == pm ? "as many free parameters: the reported one is kept"
                                              : "the reported one has fewer free parameters (" +
                                                    std::to_string(pm) + " against " +
                                                    std::to_string(x.free_parameters) + ")");
      others.push_back(wins ? best.final : b.final);
      tied_paths.push_back(
          {wins ? b.final.label : best.final.label, wins ? best.final.label : b.final.label,
           (e.look_alike.empty() ? std::string() : e.look_alike + "; ") + "the paths that take " + x.took +
               " and " + x.instead_of + " at step " + std::to_string(x.step) + " end within the margin (" + words +
               "): these data cannot tell them apart"});
    }
    if (wins) {
      if (best_at < 0) {  // the greedy path, which is no longer the reported one
        Branch g;
        g.step = x.step;
        g.took = x.instead_of;
        g.instead_of = x.took;
        g.final_label = best.final.label;
        g.final_validation_rms_deg = vm;
        g.free_parameters = pm;
        g.missing_effects = best.missing_effects;
        g.fits = greedy_fits - shared;
        branches.push_back(g);
        best_at = static_cast<int>(branches.size()) - 1;
      }
      branches[best_at].chosen = false;
      branches[best_at].why = "the path that takes " + x.took + " at step " + std::to_string(x.step) + " " +
                              (still_needed(vb, vm, margin) ? "validates better" : "is as good and smaller") +
                              " (" + words + ")";
      best = std::move(b);
      x.chosen = true;
    }
    branches.push_back(x);
    if (wins) best_at = static_cast<int>(branches.size()) - 1;
  }
  best.indistinguishable.insert(best.indistinguishable.end(), tied_paths.begin(), tied_paths.end());
  best.finalists.insert(best.finalists.end(), others.begin(), others.end());
  best.branches = branches;
  best.fits = total_fits;
  return best;
}

}  // namespace nomoto::diagnose_detail
