// The diagnosis's acceptance rule as the README states it (src/diagnose/rule.hpp),
// one test per clause, on evaluations made by hand: no fit runs here.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../src/diagnose/rule.hpp"

namespace nomoto::diagnose_detail {
namespace {

constexpr double kMargin = 0.10;

/// A candidate that passes every clause against a current model at 10 deg
/// with 0.05 deg of noise, unless a test changes one thing.
Evaluation passing(double validation_deg = 5.0, size_t added = 1) {
  Evaluation e;
  e.valid = true;
  e.validation_rms_heading_deg = validation_deg;
  e.significant = true;
  e.wald = 50, e.wald_threshold = 10.8;
  e.added_parameters = added;
  return e;
}

TEST(Rule, APassingCandidateIsAccepted) {
  EXPECT_EQ(judge(passing(), 10.0, 0.05, kMargin), VerdictClass::kAccepted);
}

TEST(Rule, AFitThatMayNotBeRankedIsNotRanked) {
  Evaluation e = passing();
  e.valid = false;  // (a failed fit, multiple shooting, an unbounded error: FitStatus)
  EXPECT_EQ(judge(e, 10.0, 0.05, kMargin), VerdictClass::kNotRanked);
}

// Clause 1: at least `margin` (10 %) below the current model's validation error.
TEST(Rule, Clause1TheValidationErrorMustFallByTheMargin) {
  EXPECT_EQ(judge(passing(9.01), 10.0, 0.05, kMargin), VerdictClass::kNotBetter);
  EXPECT_EQ(judge(passing(9.0), 10.0, 0.05, kMargin), VerdictClass::kNotBetter);  // (strictly below)
  EXPECT_EQ(judge(passing(8.99), 10.0, 0.05, kMargin), VerdictClass::kAccepted);
  EXPECT_EQ(judge(passing(INFINITY), 10.0, 0.05, kMargin), VerdictClass::kNotBetter);
  EXPECT_EQ(judge(passing(NAN), 10.0, 0.05, kMargin), VerdictClass::kNotBetter);
}

// Clause 2: the heading error it explains, sqrt(cur^2 - new^2), is at least the noise.
TEST(Rule, Clause2ItMustExplainAtLeastTheNoise) {
  // 0.10 -> 0.08 deg is 20 % lower but explains 0.06 deg: below 0.07 deg of noise
  EXPECT_NEAR(explained_deg(0.10, 0.08), 0.06, 1e-12);
  EXPECT_EQ(judge(passing(0.08), 0.10, 0.07, kMargin), VerdictClass::kBelowNoise);
  EXPECT_EQ(judge(passing(0.08), 0.10, 0.06, kMargin), VerdictClass::kAccepted);
  EXPECT_EQ(explained_deg(1.0, 2.0), 0.0);
}

TEST(Rule, AnEffectSittingWhereItVanishesIsItsParent) {
  Evaluation e = passing();
  e.vanishes = true;
  EXPECT_EQ(judge(e, 10.0, 0.05, kMargin), VerdictClass::kVanishes);
}

// Clause 3: the Wald statistic of its parameters exceeds the chi-square quantile.
TEST(Rule, Clause3ItsParametersMustBeSignificant) {
  Evaluation e = passing();
  e.significant = false;
  e.wald = 3.0;
  EXPECT_EQ(judge(e, 10.0, 0.05, kMargin), VerdictClass::kNotSignificant);
  EXPECT_TRUE(fails_only_on_significance(e, 10.0, 0.05, kMargin));
  // failing another clause too, it is not a candidate for a partner
  e.validation_rms_heading_deg = 9.5;
  EXPECT_FALSE(fails_only_on_significance(e, 10.0, 0.05, kMargin));
  // no Wald statistic (no parameter with a null value): judged on validation alone
  Evaluation v = passing();
  v.significant = false;
  v.wald = NAN;
  EXPECT_FALSE(fails_only_on_significance(v, 10.0, 0.05, kMargin));
}

TEST(Rule, TheHeldOutFitsStopWhereNoCandidateCanPass) {
  // 10 % below the current model's, or where it explains the noise, whichever is lower
  EXPECT_DOUBLE_EQ(pass_below_deg(10.0, 0.05, kMargin), 9.0);
  EXPECT_NEAR(pass_below_deg(0.10, 0.08, kMargin), 0.06, 1e-12);
}

// Ties: within the margin of the best, the one adding fewer parameters wins.
TEST(Rule, CandidatesWithinTheMarginOfTheBestAreTiedAndParsimonyDecides) {
  std::vector<Evaluation> c{passing(5.0, 4), passing(5.4, 1), passing(5.3, 1), passing(7.0, 0)};
  const Choice x = choose(c, {0, 1, 2, 3}, kMargin);
  EXPECT_EQ(x.tied, (std::vector<int>{0, 1, 2}));  // 7.0 * 0.9 > 5.0: not tied
  EXPECT_EQ(x.chosen, 2);  // one parameter, and of those the lower error
  // beyond the margin the better one wins whatever it adds
  std::vector<Evaluation> d{passing(5.0, 4), passing(6.0, 1)};
  EXPECT_EQ(choose(d, {0, 1}, kMargin).chosen, 0);
  EXPECT_EQ(choose(d, {}, kMargin).chosen, -1);
}

TEST(Rule, APairPassesOnlyWithBothEffectsSignificantInIt) {
  Evaluation pair = passing(5.0, 2), first = pair;
  EXPECT_EQ(judge_pair(pair, first, 10.0, 0.05, kMargin), VerdictClass::kAccepted);
  first.significant = false;
  EXPECT_EQ(judge_pair(pair, first, 10.0, 0.05, kMargin), VerdictClass::kNotSignificant);
  first.vanishes = true;
  EXPECT_EQ(judge_pair(pair, first, 10.0, 0.05, kMargin), VerdictClass::kVanishes);
  EXPECT_EQ(judge_pair(passing(9.5, 2), passing(9.5, 2), 10.0, 0.05, kMargin), VerdictClass::kNotBetter);
}

// The backward step: the smaller model is kept unless the bigger validates 10 % better.
TEST(Rule, TheBackwardStepKeepsTheSmallerModelUnlessTheBiggerIsTenPercentBetter) {
  EXPECT_TRUE(still_needed(6.58, 7.87, kMargin));
  EXPECT_FALSE(still_needed(0.60, 0.62, kMargin));
  EXPECT_FALSE(still_needed(0.90, 1.0, kMargin));  // (strictly: 0.9 is not below 0.9)
}

}  // namespace
}  // namespace nomoto::diagnose_detail
