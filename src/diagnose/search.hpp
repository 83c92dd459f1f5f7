#pragma once
// The ladder's search, private to src/diagnose/: its state between steps
// (the model so far, the effects in it, the diagnosis being written), the
// steps (ladder.cpp), and the backward step, the end of a path and the
// branches at look-alike ties (paths.cpp).
#include <string>
#include <utility>
#include <vector>

#include "ladder.hpp"

namespace nomoto::diagnose_detail {

/// The search's state between its steps: the model so far, the effects in
/// it, and the diagnosis being written.
struct Search {
  const std::vector<TimeSeries>& files;
  const DiagnoseOptions& opt;
  Ladder& L;
  Diagnosis& D;
  std::vector<std::string> testable{};  ///< the catalog's effects the data can test
  std::vector<std::string> in_model{};  ///< accepted, in order
  Evaluation current{};
  bool analysed = false;  ///< D holds the residual analysis of `current`
  int step_no = 0;        ///< the step being taken (0-based)

  /// A look-alike tie left for later: the search as it stood before the
  /// step accepted `chosen`, and the step, from which a branch accepts
  /// `alt` instead and runs on.
  struct Pending {
    Diagnosis D;
    std::vector<std::string> in_model;
    Evaluation current;
    LadderStep S;
    int alt = -1, chosen = -1, step = 0;
    std::string look_alike;  ///< the effects' own word on the pair (may be empty)
  };
  /// Where the main path leaves its look-alike ties (null: a branch, which
  /// does not branch again).
  std::vector<Pending>* pending = nullptr;

  /// The residual of `current` analysed; its strongest line starts a periodic effect.
  void analyse_current();
  /// A step's candidates: each testable effect not in the model (nor held as
  /// a special case by one in it), shared and, where it may be, per file.
  std::vector<std::pair<std::string, bool>> step_candidates() const;
  /// The plan: each candidate as many fits as the last step's took on average.
  void plan(size_t n);
  /// The rule on each candidate of S (its verdict); the indices that pass.
  std::vector<int> judge_step(LadderStep& S);
  /// `effects` are in the model now; those they hold as special cases leave
  /// it (and the named ones), which c's verdict says where `say` is set.
  void take(Evaluation* c, const std::vector<std::string>& effects, bool say);
  /// Where no candidate passes: a pair that only together explains the
  /// data. The best candidate that passes the rule but for its significance
  /// (its standard errors come from the coloured residual the missing
  /// partner leaves) is tried with each other effect; the pair is accepted
  /// when it passes the whole rule and both effects' parameters are
  /// significant in it. True when a pair is accepted (S then holds it).
  bool pair_step(LadderStep& S, const std::vector<std::pair<std::string, bool>>& jobs, double pass_below);
  /// The passing candidate the rule chooses is accepted; look-alikes within
  /// the margin are reported indistinguishable.
  void accept_best(LadderStep& S, const std::vector<int>& pass);
  /// One step from `current`; false when it accepts nothing (the ladder ends).
  bool step(int step);
  /// The backward step: is every choice still needed now that the later
  /// effects are in? Each per-file effect made one value for every file, and
  /// each accepted effect left out, is judged against the final model by the
  /// same margin: where the bigger model does not validate 10 % better, the
  /// smaller is kept (the smallest model the data support). One pass; the
  /// best smaller model wins.
  void backward();
  /// The look-alike check of the final model, on the last step's candidates
  /// (which extend it where that step accepted nothing): an effect in it may have absorbed a look-alike (a second order's T3
  /// shrunk around a delay); the model with that look-alike added, where its
  /// parameters are significant and it validates within the margin, is a
  /// finalist, reported indistinguishable.
  void lookalike_check();
  /// The ladder's steps from `first` on, the backward step, and what is
  /// left of the final model.
  void run(int first);
  static int fits_of(const Diagnosis& d);
  /// The branch of a look-alike tie: `alt` accepted instead, the ladder run
  /// on from there to its end; the diagnosis it reaches.
  Diagnosis branch(Pending& p);
};

/// The number of free parameters of a final model (a per-file one once per file).
int free_parameters(const Evaluation& e, size_t files);

/// A branch run to its end, with where it branched.
struct PathEnd {
  Diagnosis D;
  int step = 0;                   ///< 1-based
  std::string took, instead_of;   ///< the candidates' labels
  std::string look_alike;         ///< the effects' own word on the pair
  int shared_fits = 0;            ///< fits of the steps it shares with the greedy path
};

/// The reported diagnosis among the greedy path's and its branches': a
/// final model that validates `margin` better wins; within the margin the
/// one with fewer free parameters (the greedy one where they have as
/// many), and the two are reported indistinguishable. Its `branches` say
/// which paths were run and why one was chosen; its `fits` count them all.
/// The trial that separates the finalists most (Diagnosis::next_trial):
/// each finalist's fitted model simulated through the standard trials with
/// the campaign's gear; where none separates them by the noise, the missing
/// measurement that would.
NextTrial recommend_trial(const std::vector<Evaluation>& finalists, const std::vector<TimeSeries>& files,
                          double noise_deg);

Diagnosis choose_path(Diagnosis greedy, std::vector<PathEnd> branches, size_t files, double margin,
                      const std::string& judged);

}  // namespace nomoto::diagnose_detail
