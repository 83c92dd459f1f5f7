#pragma once
// The model ladder's candidates, private to src/diagnose/: how one candidate
// model is fitted (from its starts), validated (leave one manoeuvre out,
// stopped where it cannot pass) and judged for significance. The search
// over candidates is ladder.cpp; the rule it applies is rule.hpp.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto::diagnose_detail {

/// What a step knows while it fits its candidates: the files, the options,
/// the data's summary (with the current residual's line), the progress.
struct Ladder {
  const std::vector<TimeSeries>& files;
  const DiagnoseOptions& opt;
  DataSummary summary;
  mutable std::mutex say_mutex{};

  void say(const std::string& line) const;

  /// The error the rule judges on, in words: with one file nothing is held
  /// out, and the "validation" error is the fit's own.
  std::string judged() const { return files.size() < 2 ? "in-sample" : "validation"; }

  /// Fits done, and planned: this step's candidates at the fits a candidate
  /// took in the last step (later steps are not known until this one ends).
  mutable std::atomic<size_t> fits_done{0}, fits_planned{0};

  /// One more fit (or evaluation) of candidate e.
  void count_fit(Evaluation& e) const;

  /// Options of a fit from `start`; with `states`, each file's initial state
  /// and per-file values start from that fit's (leaving out file `skip`,
  /// the one held out).
  FitOptions options_for(const std::vector<std::string>& per_file,
                         const std::vector<std::pair<std::string, double>>& start,
                         const FitResult* states = nullptr, size_t skip = SIZE_MAX) const;

  /// Fits e's model to all files from the nested start, from the base start
  /// the effect implies and from each of its further starts; keeps the fit
  /// with the lowest whole-run error among those that may be ranked.
  FitResult fit_from_starts(Evaluation* e, const std::vector<std::pair<std::string, double>>& start,
                            const Effect* effect, const FitResult* parent) const;

  /// The effect delays the measurements (its sensor_delay_s hook is not 0).
  static bool has_delay(const Effect& e);
  /// The value of f's parameter with `role` in f's model m (NaN: m has none);
  /// whether it sits on its bound.
  static double value_of(const FitResult& f, const Model& m, ParamRole role);
  static bool at_bound_of(const FitResult& f, const Model& m, ParamRole role);

  /// Leave-one-manoeuvre-out: fit to the other files (from the all-files
  /// estimate), simulate the held-out file with those parameters fixed.
  /// The held-out files run on the pool two at a time, those the candidate
  /// fits worst first; once the pooled error of the files done (over every
  /// file's samples: a lower bound of the whole) exceeds `stop_above`, the
  /// candidate cannot pass the rule and the rest are not fitted
  /// (e->validation_stopped; the error is that lower bound). Rounds and
  /// order are fixed, so the result is the same on every run and machine.
  void validate(Evaluation* e, double stop_above = INFINITY) const;

  /// The Wald test of `effect_name`'s parameters in e's fit against the
  /// values where the effect vanishes (sets e.wald, e.wald_threshold,
  /// e.significant, e.vanishes).
  void judge_significance(Evaluation& e, const Model& model, const Effect& effect,
                          const std::string& effect_name) const;

  /// Fits and judges one model; parent: the model it extends (null for the base).
  /// evaluate_candidate, or, where the fit throws, the candidate as not
  /// ranked with the reason (every candidate pool of the ladder: a step, the
  /// pairs, the backward step).
  Evaluation try_candidate(const std::string& spec, const std::string& effect_name, bool per_file_form,
                           const Evaluation* parent, bool shared_from, double stop_above) const;

  /// `shared_from`: the backward step, `parent`'s own model with effect
  /// `effect_name` made one value for every file (a smaller model: it may fit
  /// worse, which is its result).
  /// `stop_above`: the validation error above which it cannot pass (the
  /// held-out fits stop there; see validate).
  Evaluation evaluate_candidate(const std::string& spec, const std::string& effect_name, bool per_file_form,
                                const Evaluation* parent, bool shared_from = false,
                                double stop_above = INFINITY) const;
};

/// A candidate's validation error in words: "at least X (k of n held-out
/// files: it cannot pass)" where its held-out fits were stopped.
std::string validation_in_words(const Evaluation& c, size_t n, const std::string& so = "it cannot pass");

/// The model with `effect` added; the effects it holds as special cases
/// (generalises()) leave the model, since it replaces them.
std::string spec_plus(const std::string& spec, const std::string& effect);

}  // namespace nomoto::diagnose_detail
