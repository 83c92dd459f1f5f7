#pragma once
// The diagnosis's acceptance rule, private to src/diagnose/: pure functions
// of the numbers a candidate's evaluation holds, so that each clause of the
// README's rule is a unit test (tests/rule_test.cpp) and the ladder only
// applies them.
#include <string>
#include <vector>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto::diagnose_detail {

/// The heading error a candidate explains over the current model:
/// sqrt(current^2 - candidate^2), 0 where the candidate is worse.
double explained_deg(double current_deg, double candidate_deg);

/// The validation error above which a candidate cannot pass: `margin` below
/// the current model's, and explaining at least the noise (the held-out fits
/// stop there).
double pass_below_deg(double current_deg, double noise_deg, double margin);

/// Clause 1 and 2: `margin` below the current model's validation error and
/// explaining at least the heading noise.
bool lowers_enough(double current_deg, double candidate_deg, double noise_deg, double margin);

/// The rule on one candidate against the current model, its clauses in
/// order: rankable, clause 1 (margin), clause 2 (the noise), the effect not
/// sitting where it vanishes, clause 3 (Wald). kAccepted: passes all.
VerdictClass judge(const Evaluation& c, double current_deg, double noise_deg, double margin);

/// A pair: `pair` the model with both effects, `first_in_pair` the same fit
/// judged for the first effect's parameters. The whole rule on the pair's
/// validation, and both effects not vanishing and significant in it.
VerdictClass judge_pair(const Evaluation& pair, const Evaluation& first_in_pair, double current_deg,
                        double noise_deg, double margin);

/// The rule but for clause 3: a candidate whose significance alone fails
/// (its partner's absence colours the residual), with a Wald statistic.
bool fails_only_on_significance(const Evaluation& c, double current_deg, double noise_deg, double margin);

/// Among `pass` (indices into c, each passing the rule): the one with the
/// lowest validation error, unless others within `margin` of it cannot be
/// told apart from it: then the one adding the fewest parameters (and of
/// those the lowest error). `tied`: every index within the margin of the best.
struct Choice {
  int chosen = -1;
  std::vector<int> tied;
};
Choice choose(const std::vector<Evaluation>& c, const std::vector<int>& pass, double margin);

/// Identifiability: "" where `fit` (model `m`) is determined, else why not:
/// a second order whose two time constants both have 95 % intervals reaching
/// past zero (two equal time constants that trade against each other: 38.7
/// +- 1470 s and 38.5 +- 1470 s), or a gear rate whose interval does. Such a
/// model is not one the data support. T2 alone near zero is a second order
/// that is nearly first order (a result); a model fitted in Norrbin's
/// coordinates is exempt (1/T is estimated there, and a nearly marginal ship
/// has T near infinity).
std::string not_identified(const FitResult& fit, const Model& m);

/// The backward step: the bigger model is still needed when it validates
/// `margin` better than the smaller one.
bool still_needed(double bigger_deg, double smaller_deg, double margin);

}  // namespace nomoto::diagnose_detail
