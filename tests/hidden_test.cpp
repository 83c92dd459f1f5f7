// Diagnosis of campaigns with a hidden effect (label `hidden`).
//
// Each campaign is made by the project's own simulator with fixed seeds (one
// or two effects switched on, measurement noise 0.05 deg on the heading and
// 0.02 deg/s on the yaw rate); only the time series go to diagnose(). The
// checks: the hidden effect named first, its parameter within tolerance, the
// validation error falling by >= 70 % once the named effects are in, nothing
// claimed on a clean campaign, a periodic disturbance found with its period
// within 10 %. Four more campaigns come from a different simulator
// (tests/data/hidden_other_simulator, cases.json says what is hidden).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/model/plugin.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

/// Measurement noise (seeded) and, with `compass`, the heading wrapped to [0, 360).
void measure(TimeSeries& ts, std::mt19937& gen, bool compass = false) {
  add_instrument_noise(ts, {0.05, 0.02, compass}, gen);
}

struct Manoeuvre {
  double delta_deg, psi_deg;  ///< zigzag delta*/psi*
  double duration_s = 400;
};

/// A campaign of zigzags of `ship` (one per manoeuvre), seeded.
std::vector<TimeSeries> zigzags(const Ship& ship, unsigned seed, const std::vector<Manoeuvre>& ms,
                                bool commands_only = false, double heading0 = 0.0, bool compass = false) {
  std::mt19937 gen(seed);
  std::vector<TimeSeries> out;
  for (const auto& m : ms) {
    Hysteresis law(m.delta_deg * kRad, m.psi_deg * kRad);
    LoopOptions o;
    o.duration_s = m.duration_s;
    o.heading0_deg = heading0;
    TimeSeries ts = run_law(ship, law, o).series;
    measure(ts, gen, compass);
    if (commands_only) ts.rudder_deg.clear();
    ts.source = "zz" + std::to_string(static_cast<int>(m.delta_deg)) + "_" + std::to_string(static_cast<int>(m.psi_deg)) + ".csv";
    out.push_back(ts);
  }
  return out;
}

const std::vector<Manoeuvre> kCampaign = {{10, 10}, {20, 20}, {15, 5}, {5, 5}};

const Evaluation* named(const Diagnosis& d, const std::string& effect) {
  for (const auto& e : d.accepted_path)
    if (e.effect == effect) return &e;
  return nullptr;
}

double param(const Evaluation& e, const std::string& name) { return e.fit.param(name); }

std::string summary(const Diagnosis& d) {
  std::string s = "missing:";
  for (const auto& m : d.missing_effects) s += " " + m;
  for (const auto& st : d.steps)
    for (const auto& c : st.candidates)
      s += "\n  " + c.label + ": val " + std::to_string(c.validation_rms_heading_deg) + " " + c.verdict;
  for (const auto& u : d.unexplained) s += std::string("\n  unexplained ") + to_string(u.kind) + " " + u.hint;
  return s;
}

/// The fall of the validation error from the base to the final model.
double fall(const Diagnosis& d) {
  return 1.0 - d.final.validation_rms_heading_deg / d.base.validation_rms_heading_deg;
}

/// The checks of a campaign with one hidden effect: named first, `name`
/// within `tol` of `value`, the validation error falling by >= 70 %.
void expect_found(const Diagnosis& d, const std::string& effect, const std::string& name, double value, double tol) {
  ASSERT_FALSE(d.missing_effects.empty()) << summary(d);
  EXPECT_EQ(d.missing_effects[0], effect) << summary(d);
  EXPECT_NEAR(param(d.final, name), value, tol) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

DiagnoseOptions builtin() {
  DiagnoseOptions o;
  o.effects = builtin_effect_names();
  return o;
}

}  // namespace

TEST(Hidden, CleanCampaignClaimsNothing) {
  const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  const Diagnosis d = diagnose(zigzags(s, 11, kCampaign), builtin());
  EXPECT_TRUE(d.missing_effects.empty()) << summary(d);
  EXPECT_TRUE(d.unexplained.empty()) << summary(d);
  EXPECT_NEAR(d.final.fit.param("nomoto1.K"), 0.06, 0.002);
  EXPECT_NEAR(d.final.fit.param("nomoto1.T"), 25.0, 1.0);
}

TEST(Hidden, RudderBias) {
  const Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=0.8"});
  const Diagnosis d = diagnose(zigzags(s, 12, kCampaign), builtin());
  expect_found(d, "rudder_bias", "rudder_bias.bias_deg", 0.8, 0.1);
}

TEST(Hidden, RudderBiasDifferentInEachRunIsFoundPerFile) {
  // runs in different wind: each its own neutral rudder
  std::vector<TimeSeries> files;
  const double biases[] = {1.0, -0.6, 0.3, -1.2};
  for (size_t i = 0; i < kCampaign.size(); ++i) {
    const Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=" + std::to_string(biases[i])});
    auto f = zigzags(s, 20 + static_cast<unsigned>(i), {kCampaign[i]});
    files.push_back(f[0]);
  }
  const Diagnosis d = diagnose(files, builtin());
  ASSERT_FALSE(d.missing_effects.empty()) << summary(d);
  EXPECT_EQ(d.missing_effects[0], "rudder_bias") << summary(d);
  const Evaluation* e = named(d, "rudder_bias");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->form, "per file") << summary(d);
  ASSERT_EQ(e->fit.per_file.size(), 1u);
  for (size_t i = 0; i < files.size(); ++i) EXPECT_NEAR(e->fit.files[i].per_file_values[0], biases[i], 0.1);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

TEST(Hidden, CubicYaw) {
  const Ship s = ship_from_args("nomoto1+cubic_yaw", {"K=0.08", "T=15", "cubic_yaw.p=1500"});
  const Diagnosis d = diagnose(zigzags(s, 13, kCampaign), builtin());
  expect_found(d, "cubic_yaw", "cubic_yaw.p", 1500.0, 150.0);
}

// A course-unstable ship (Norrbin's T r' - r + n3 r^3 = K delta with T 40 s,
// K 0.05 1/s, n3 82,000 s^2: a spiral loop of +-0.2 deg/s), in nomoto's
// names K, T and p all negative. The linear regression and the stable
// parent's estimate both say "stable"; the cubic candidate starts from the
// Norrbin regression, whose sign of the linear term is the data's, and is
// fitted in Norrbin's coordinates (1/T, K/T, p/T). Before, the candidate
// fell to multiple shooting and nothing was named (nomoto1 alone, 7.4 deg).
TEST(Hidden, ACourseUnstableShipIsNamedUnstableWithItsSpiralLoop) {
  const Ship s = ship_from_args("nomoto1+cubic_yaw",
                                {"K=-0.05", "T=-40", "cubic_yaw.p=-82000", "allow_unstable=true"});
  const Diagnosis d = diagnose(zigzags(s, 19, kCampaign), builtin());
  expect_found(d, "cubic_yaw", "cubic_yaw.p", -82000.0, 2000.0);
  EXPECT_NEAR(d.final.fit.param("nomoto1.K"), -0.05, 0.002) << summary(d);
  EXPECT_NEAR(d.final.fit.param("nomoto1.T"), -40.0, 1.5) << summary(d);
  EXPECT_TRUE(d.final.fit.norrbin);
  EXPECT_LT(d.final.validation_rms_heading_deg, 0.06) << summary(d);  // at the 0.05 deg noise
}

// Fujino & Motora's unstable nonlinear ship (sec 2.2: T1' = -11.78, T2' =
// 0.484, T3' = 0.895, K' = -6.20, p' = -20; L/U = 39.8 s): so close to marginal
// (T1 = -469 s) that a first-order fit ran to T -> infinity; in Norrbin's
// coordinates it passes through the marginal ship. Before: the ladder stopped
// at a stable nomoto1 + per-file bias (K 0.074, T 168 s, 1.9 deg).
TEST(Hidden, FujinosUnstableNonlinearShipIsFoundSecondOrderAndUnstable) {
  const Ship s = load_ship(nomoto::test::ship_path("fujino_unstable_nonlinear.toml"));
  const Diagnosis d = diagnose(zigzags(s, 20, kCampaign), builtin());
  ASSERT_GE(d.missing_effects.size(), 2u) << summary(d);
  EXPECT_EQ(d.missing_effects[0], "cubic_yaw") << summary(d);
  EXPECT_NE(std::find(d.missing_effects.begin(), d.missing_effects.end(), "second_order"), d.missing_effects.end())
      << summary(d);
  const double LU = 307.0 / 7.7166667;
  EXPECT_NEAR(d.final.fit.param("nomoto2.K"), -6.20 / LU, 0.01 * 6.20 / LU) << summary(d);
  EXPECT_NEAR(d.final.fit.param("nomoto2.T1"), -11.78 * LU, 0.03 * 11.78 * LU) << summary(d);
  EXPECT_NEAR(d.final.fit.param("cubic_yaw.p"), -20.0 * LU * LU, 0.03 * 20.0 * LU * LU) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

TEST(Hidden, ARudderWhoseLiftBendsOverAtLargeAngles) {
  // delta (1 - c delta^2/6) with c = 1.5: at 35 deg the rudder gives 31.7;
  // at 10 deg 9.9. The steady turns alone could take it for a cubic yaw
  // damping; the transients at four rudder angles tell them apart.
  const Ship s = ship_from_args("nomoto1+nonlinear_rudder", {"K=0.08", "T=20", "nonlinear_rudder.c=1.5"});
  const Diagnosis d = diagnose(zigzags(s, 19, {{20, 20}, {30, 30}, {35, 10}, {10, 10}}), builtin());
  expect_found(d, "nonlinear_rudder", "nonlinear_rudder.c", 1.5, 0.15);
  EXPECT_EQ(std::count(d.missing_effects.begin(), d.missing_effects.end(), "cubic_yaw"), 0) << summary(d);
}

TEST(Hidden, SensorDelay) {
  const Ship s = ship_from_args("nomoto1+sensor_delay", {"K=0.05", "T=20", "sensor_delay.delay_s=2"});
  const Diagnosis d = diagnose(zigzags(s, 14, kCampaign), builtin());
  expect_found(d, "sensor_delay", "sensor_delay.delay_s", 2.0, 0.2);
}

TEST(Hidden, ALookAlikePairIsExploredOnBothPathsAndReportedNotNamedAsCertain) {
  // A 1 s compass delay on a first-order ship: nomoto2 with T3 = -T2 (the
  // delay's Pade form) fits as well, so the first step cannot tell the two
  // apart. Both paths are run to their ends; they end within the margin,
  // and the diagnosis says so (naming both final models) and keeps the one
  // with fewer parameters, the delay. The ladder used to follow the
  // smaller candidate alone and never look at the other path.
  const Ship s = ship_from_args("nomoto1+sensor_delay", {"K=0.05", "T=20", "sensor_delay.delay_s=1"});
  const Diagnosis d = diagnose(zigzags(s, 23, kCampaign), builtin());
  expect_found(d, "sensor_delay", "sensor_delay.delay_s", 1.0, 0.2);
  ASSERT_EQ(d.branches.size(), 1u) << summary(d);
  const Branch& b = d.branches[0];
  EXPECT_EQ(b.step, 1);
  EXPECT_EQ(b.took, "nomoto1+second_order");
  EXPECT_EQ(b.instead_of, "nomoto1+sensor_delay");
  EXPECT_FALSE(b.chosen) << b.why;
  EXPECT_GT(b.fits, 0);
  EXPECT_EQ(b.free_parameters, 4);  // K, T1, T2, T3 against K, T, tau
  EXPECT_NEAR(b.final_validation_rms_deg, d.final.validation_rms_heading_deg, 0.1 * d.final.validation_rms_heading_deg);
  bool reported = false;
  for (const auto& x : d.indistinguishable)
    reported = reported || (x.a == d.final.label && x.b == b.final_label);
  EXPECT_TRUE(reported) << summary(d);
  // the branch ends where it went: at the second order
  EXPECT_NE(b.final_label.find("second_order"), std::string::npos);
}

/// A heading sensor's delay on a second-order ship: the ladder's first step
/// takes the second order, which absorbs the delay with a zero in the right
/// half plane (T3 < 0, a delay's Pade signature); the delay is then tried from
/// the Pade relation with the second order's zero cancelling its pole, and
/// found. It used to be missed (the delay candidate sat at its null) and the
/// residual's line at the 3rd harmonic of a zigzag was reported as waves.
void expect_delay_on_second_order(const Ship& s, unsigned seed, double delay) {
  const Diagnosis d = diagnose(zigzags(s, seed, {{10, 10}, {20, 20}, {15, 5}}), builtin());
  const auto has = [&](const std::string& e) {
    return std::count(d.missing_effects.begin(), d.missing_effects.end(), e) == 1;
  };
  EXPECT_TRUE(has("sensor_delay")) << summary(d);
  EXPECT_TRUE(has("second_order")) << summary(d);
  EXPECT_NEAR(param(d.final, "sensor_delay.delay_s"), delay, 0.2) << summary(d);
  EXPECT_GT(param(d.final, "nomoto2.T3"), 0.0) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
  for (const auto& u : d.unexplained) EXPECT_NE(u.kind, FindingKind::kPeriodic) << summary(d);
}

TEST(Hidden, AHeadingDelayOnASecondOrderShipIsNamedNotBlamedOnWaves) {
  // Nomoto's ship a (K 0.1, T1 5.9, T2 1.1, T3 2.9) with a 2 s compass delay
  expect_delay_on_second_order(ship_from_args("nomoto2+sensor_delay",
                                              {"K=0.10", "T1=5.9", "T2=1.1", "T3=2.9", "sensor_delay.delay_s=2"}),
                               21, 2.0);
}

TEST(Hidden, ALongerDelayOnTheSlowerFreighter) {
  // Nomoto's Fig. 2 freighter (K 0.09, T1 45, T2 6, T3 10) with a 3 s delay
  expect_delay_on_second_order(ship_from_args("nomoto2+sensor_delay",
                                              {"K=0.09", "T1=45", "T2=6", "T3=10", "sensor_delay.delay_s=3"}),
                               22, 3.0);
}

TEST(Hidden, ALineAtAZigzagsHarmonicIsTheManoeuvreNotAWave) {
  // The delay left out of the catalog: the second order cannot hold it, and
  // the residual keeps a line at a harmonic of one zigzag's period. It is the
  // model's misfit to the helm (manoeuvre_harmonic), never "periodic" (waves);
  // and, as every line, reported only where its amplitude is at least the
  // heading noise (here the misfit is about the noise: a line, if any, says
  // so). tests/hidden_periodic_test.cpp holds clear lines of each kind.
  const Ship s = ship_from_args("nomoto2+sensor_delay",
                                {"K=0.10", "T1=5.9", "T2=1.1", "T3=2.9", "sensor_delay.delay_s=2"});
  DiagnoseOptions o;
  for (const auto& e : builtin_effect_names())
    if (e != "sensor_delay") o.effects.push_back(e);
  const Diagnosis d = diagnose(zigzags(s, 21, {{10, 10}, {20, 20}, {15, 5}}), o);
  int harmonics = 0;
  for (const auto& u : d.unexplained) {
    EXPECT_NE(u.kind, FindingKind::kPeriodic) << summary(d);
    if (u.kind != FindingKind::kManoeuvreHarmonic) continue;
    ++harmonics;
    EXPECT_GE(u.harmonic, 1);
    EXPECT_NEAR(u.period_s * u.harmonic / u.manoeuvre_period_s, 1.0, 0.02) << summary(d);
    EXPECT_NE(u.hint.find("not waves"), std::string::npos) << u.hint;
    EXPECT_GE(u.amplitude_deg, d.noise_deg) << summary(d);
  }
  EXPECT_LE(harmonics, 1) << summary(d);
}

TEST(Hidden, SecondOrder) {
  const Ship s = ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"});
  const Diagnosis d = diagnose(zigzags(s, 15, kCampaign), builtin());
  expect_found(d, "second_order", "nomoto2.T2", 6.0, 1.5);
}

TEST(Hidden, RudderRateLimitFromACommandOnlyCampaign) {
  const Ship s = ship_from_args("nomoto1+rudder_rate_limit", {"K=0.05", "T=30", "rudder_rate_limit.rate_degps=1.5"});
  const auto files = zigzags(s, 16, kCampaign, /*commands_only=*/true);
  ASSERT_FALSE(files[0].has_rudder());
  const Diagnosis d = diagnose(files, builtin());
  expect_found(d, "rudder_rate_limit", "rudder_rate_limit.rate_degps", 1.5, 0.1);
}

TEST(Hidden, RateLimitIsUntestableWhereTheRudderIsMeasured) {
  const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  const Diagnosis d = diagnose(zigzags(s, 17, {{10, 10}, {20, 20}}), builtin());
  bool rate = false, speed = false;
  for (const auto& u : d.untestable) {
    rate = rate || u.effect == "rudder_rate_limit";
    speed = speed || u.effect == "speed_dependence";
  }
  EXPECT_TRUE(rate);
  EXPECT_TRUE(speed);  // the simulated ship holds its speed
}

TEST(Hidden, APairThatOnlyTogetherExplainsTheData) {
  const Ship s = ship_from_args("nomoto1+rudder_bias+cubic_yaw",
                                {"K=0.08", "T=15", "cubic_yaw.p=1500", "rudder_bias.bias_deg=1.0"});
  const Diagnosis d = diagnose(zigzags(s, 18, kCampaign), builtin());
  ASSERT_GE(d.missing_effects.size(), 2u) << summary(d);
  std::vector<std::string> first2(d.missing_effects.begin(), d.missing_effects.begin() + 2);
  std::sort(first2.begin(), first2.end());
  EXPECT_EQ(first2, (std::vector<std::string>{"cubic_yaw", "rudder_bias"})) << summary(d);
  EXPECT_NEAR(param(d.final, "cubic_yaw.p"), 1500.0, 150.0) << summary(d);
  EXPECT_NEAR(param(d.final, "rudder_bias.bias_deg"), 1.0, 0.15) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

TEST(Hidden, OneHelmInEveryRunEndsWithOneHelm) {
  // One residual helm, the same in every run, and a strong cubic: before the
  // cubic is in, one helm cannot fit every run, so step 1 takes the per-file
  // helm; once the cubic is in, the backward step finds one value for every
  // file as good and keeps the smaller model. It used to end with four helm
  // values of -0.598, -0.599, -0.599, -0.616 deg where one would do.
  const Ship s = ship_from_args("nomoto1+rudder_bias+cubic_yaw",
                                {"K=0.06", "T=25", "cubic_yaw.p=3000", "rudder_bias.bias_deg=-0.8"});
  const Diagnosis d = diagnose(zigzags(s, 31, kCampaign), builtin());
  EXPECT_TRUE(d.final.per_file.empty()) << summary(d);
  EXPECT_EQ(std::count(d.missing_effects.begin(), d.missing_effects.end(), "rudder_bias"), 1) << summary(d);
  EXPECT_EQ(std::count(d.missing_effects.begin(), d.missing_effects.end(), "cubic_yaw"), 1) << summary(d);
  EXPECT_NEAR(param(d.final, "rudder_bias.bias_deg"), -0.8, 0.1) << summary(d);
  EXPECT_NEAR(param(d.final, "cubic_yaw.p"), 3000, 300) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

TEST(Hidden, APairNeitherOfWhichIsSignificantAloneIsAcceptedTogether) {
  // A strong cubic with a helm: the cubic alone validates 38 % better but its
  // standard error, from the coloured residual the missing helm leaves, makes
  // it insignificant; the helm alone does not validate 10 % better. The ladder
  // used to stop at the base model ("the base model explains the data", with
  // a residual 45 times the noise); the pair is now tried and accepted, with
  // one helm, not one per file.
  const Ship s = ship_from_args("nomoto1+rudder_bias+cubic_yaw",
                                {"K=0.06", "T=25", "cubic_yaw.p=10000", "rudder_bias.bias_deg=-0.6"});
  const Diagnosis d = diagnose(zigzags(s, 32, kCampaign), builtin());
  ASSERT_GE(d.missing_effects.size(), 2u) << summary(d);
  EXPECT_TRUE(d.final.per_file.empty()) << summary(d);
  EXPECT_NEAR(param(d.final, "rudder_bias.bias_deg"), -0.6, 0.1) << summary(d);
  EXPECT_NEAR(param(d.final, "cubic_yaw.p"), 10000, 1000) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

TEST(Hidden, AWrappedCompassHeading) {
  const Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.06", "T=25", "rudder_bias.bias_deg=-0.7"});
  const auto files = zigzags(s, 19, kCampaign, false, /*heading0=*/350.0, /*compass=*/true);
  double lo = 360, hi = 0;
  for (double h : files[1].heading_deg) lo = std::min(lo, h), hi = std::max(hi, h);
  ASSERT_LT(lo, 20.0);  // the compass wraps through north
  ASSERT_GT(hi, 340.0);
  const Diagnosis d = diagnose(files, builtin());
  expect_found(d, "rudder_bias", "rudder_bias.bias_deg", -0.7, 0.1);
}

/// The closed loop holds the speed; the speed loss in turns is made here: the
/// recorded rudder of zigzags and a speed falling with the yaw rate squared
/// (by `loss` at the largest rate) drive `spec` with `params`, as the fit's
/// own simulator does (whole run, true initial state).
std::vector<TimeSeries> speed_loss_campaign(const std::string& spec, const std::vector<double>& params,
                                            double loss, unsigned seed) {
  const Ship s0 = ship_from_args("nomoto1", {"K=" + std::to_string(params[0]), "T=" + std::to_string(params[1])});
  std::mt19937 gen(seed);
  std::vector<TimeSeries> files;
  for (const auto& m : std::vector<Manoeuvre>{{20, 20}, {30, 30}, {25, 10}, {15, 15}}) {
    Hysteresis law(m.delta_deg * kRad, m.psi_deg * kRad);
    LoopOptions o;
    o.duration_s = 400;
    TimeSeries ts = run_law(s0, law, o).series;
    ts.speed_mps.resize(ts.size());
    for (size_t i = 0; i < ts.size(); ++i) {
      const double q = ts.yaw_rate_degps[i] / 1.5;  // deg/s of the largest turn
      ts.speed_mps[i] = 8.0 * (1.0 - loss * std::min(1.0, q * q));
    }
    for (size_t i = 0; i < 100; ++i) ts.speed_mps[i] = 8.0;  // approach at U0
    FitOptions fo;
    fo.estimate_initial_state = false;
    fo.use_yaw_rate = false;
    ts.yaw_rate_degps.clear();
    const FitResult r = evaluate_model({ts}, spec, params, fo);
    EXPECT_EQ(r.files.size(), 1u);
    ts.heading_deg = r.files.at(0).model_heading_deg;
    measure(ts, gen);
    ts.source = "zz" + std::to_string(static_cast<int>(m.delta_deg)) + ".csv";
    files.push_back(ts);
  }
  return files;
}

TEST(Hidden, SpeedDependenceDrivenByTheMeasuredSpeed) {
  const Diagnosis d = diagnose(speed_loss_campaign("nomoto1+speed_dependence", {0.08, 20.0}, 0.4, 21), builtin());
  ASSERT_FALSE(d.missing_effects.empty()) << summary(d);
  EXPECT_EQ(d.missing_effects[0], "speed_dependence") << summary(d);
  // (the propeller race, which holds it at a = 0, is tried and not needed)
  EXPECT_EQ(std::count(d.missing_effects.begin(), d.missing_effects.end(), "propeller_race"), 0) << summary(d);
  EXPECT_NEAR(d.final.fit.param("nomoto1.K"), 0.08, 0.004) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
}

TEST(Hidden, SpeedScaledIndicesThatFitWorseAreAResultNotAFailedFit) {
  // Constant indices, though the speed falls by 40 %: speed-scaled indices
  // are another model, not an extension (no parameter gives the constant
  // ones back), so fitting worse is what they do here, ranked and rejected,
  // not a failed fit.
  const Diagnosis d = diagnose(speed_loss_campaign("nomoto1", {0.08, 20.0}, 0.4, 23), builtin());
  EXPECT_TRUE(d.missing_effects.empty()) << summary(d);
  ASSERT_FALSE(d.steps.empty());
  size_t seen = 0;
  for (const auto& c : d.steps[0].candidates)
    if (c.effect == "speed_dependence" || c.effect == "propeller_race") {
      ++seen;
      EXPECT_TRUE(c.valid) << c.label << ": " << c.status;
      EXPECT_GT(c.rms_heading_deg, d.base.rms_heading_deg) << c.label;
      EXPECT_GT(c.validation_rms_heading_deg, d.base.validation_rms_heading_deg) << c.label;
      EXPECT_FALSE(c.accepted);
    }
  EXPECT_EQ(seen, 2u) << summary(d);
}

TEST(Hidden, ThePropellerRaceKeepsTheRudderWorkingAsTheShipSlows) {
  // 60 % of the speed lost at the largest rate, a third of the rudder's inflow
  // from the race: speed-scaled indices alone under-predict the turns.
  const auto files = speed_loss_campaign("nomoto1+propeller_race", {0.08, 20.0, 0.3}, 0.6, 22);
  const Diagnosis d = diagnose(files, builtin());
  ASSERT_FALSE(d.missing_effects.empty()) << summary(d);
  EXPECT_EQ(d.missing_effects[0], "propeller_race") << summary(d);
  EXPECT_EQ(d.final.model.find("speed_dependence"), std::string::npos) << summary(d);
  EXPECT_NEAR(d.final.fit.param("propeller_race.a"), 0.3, 0.03) << summary(d);
  EXPECT_NEAR(d.final.fit.param("nomoto1.K"), 0.08, 0.004) << summary(d);
  EXPECT_GE(fall(d), 0.7) << summary(d);
  // Each segment's verdict: with the race every one is explained; without it
  // in the catalog, the half-cycles that halve the speed are beyond the speed-scaled indices.
  size_t slow = 0, beyond = 0;
  for (const auto& r : d.residuals)
    for (const auto& seg : r.segments) EXPECT_EQ(seg.verdict.rfind("explained", 0), 0u) << r.file << " " << seg.verdict;
  DiagnoseOptions without = builtin();
  without.effects.erase(std::remove(without.effects.begin(), without.effects.end(), "propeller_race"), without.effects.end());
  const Diagnosis w = diagnose(files, without);
  for (const auto& r : w.residuals)
    for (const auto& seg : r.segments) {
      if (seg.speed_loss < 0.5 || seg.rms_heading_deg < 3 * w.noise_deg) continue;
      ++slow;
      if (seg.verdict.rfind("beyond a Nomoto model", 0) == 0) ++beyond;
    }
  EXPECT_GT(slow, 0u) << summary(w);
  EXPECT_EQ(beyond, slow) << summary(w);
}

TEST(Hidden, APeriodicDisturbanceOutsideTheCatalogIsUnexplainedThenThePluginExplainsIt) {
  load_plugin(NOMOTO_WAVE_PLUGIN);
  std::vector<TimeSeries> files;
  for (size_t i = 0; i < kCampaign.size(); ++i) {
    const Ship s = ship_from_args("nomoto1+wave_yaw", {"K=0.06", "T=25", "wave_yaw.amplitude_deg=20", "wave_yaw.period_s=15",
                                                       "wave_yaw.phase_deg=" + std::to_string(60 + 85 * i)});
    files.push_back(zigzags(s, 30 + static_cast<unsigned>(i), {kCampaign[i]})[0]);
  }
  const Diagnosis d = diagnose(files, builtin());  // the built-in catalog: no wave effect
  EXPECT_TRUE(d.missing_effects.empty()) << summary(d);
  const Finding* line = nullptr;
  for (const auto& u : d.unexplained)
    if (u.kind == FindingKind::kPeriodic) line = &u;
  ASSERT_NE(line, nullptr) << summary(d);
  EXPECT_NEAR(line->period_s, 15.0, 1.5);

  DiagnoseOptions with = builtin();
  with.effects.push_back("wave_yaw");
  const Diagnosis w = diagnose(files, with);
  ASSERT_FALSE(w.missing_effects.empty()) << summary(w);
  EXPECT_EQ(w.missing_effects[0], "wave_yaw") << summary(w);
  EXPECT_NEAR(param(w.final, "wave_yaw.period_s"), 15.0, 0.1);
  EXPECT_NEAR(std::abs(param(w.final, "wave_yaw.amplitude_deg")), 20.0, 2.0);
  EXPECT_LT(w.final.validation_rms_heading_deg, 0.7 * w.base.validation_rms_heading_deg) << summary(w);
  for (const auto& u : w.unexplained) EXPECT_NE(u.kind, FindingKind::kPeriodic) << summary(w);
  // the phase is an angle (ParamInfo::period 360): each file's wrapped to
  // [0, 360), near its own (modulo the half turn a negative amplitude makes),
  // and the value over the files their circular mean, in [0, 360) too (one
  // file's phase used to be stored as 420 and the mean printed as 277)
  const auto& f = w.final.fit;
  const auto k = std::find(f.per_file.begin(), f.per_file.end(), "wave_yaw.phase_deg") - f.per_file.begin();
  ASSERT_LT(static_cast<size_t>(k), f.per_file.size()) << summary(w);
  for (size_t i = 0; i < f.files.size(); ++i) {
    const double v = f.files[i].per_file_values[k];
    EXPECT_GE(v, 0.0);
    EXPECT_LT(v, 360.0);
    const double off = std::fmod(v - (60 + 85 * i) + 720.0, 180.0);
    EXPECT_LT(std::min(off, 180.0 - off), 10.0) << "file " << i << ": " << v;
  }
  const double mean = param(w.final, "wave_yaw.phase_deg");
  EXPECT_GE(mean, 0.0);
  EXPECT_LT(mean, 360.0);
}

// --- the campaigns of a different simulator ---------------------------------

class OtherSimulator : public ::testing::TestWithParam<std::string> {};

TEST_P(OtherSimulator, NamesWhatIsHidden) {
  std::ifstream in(nomoto::test::data_path("hidden_other_simulator/cases.json"));
  const auto cases = nlohmann::json::parse(in);
  const auto& c = cases.at(GetParam());
  std::vector<TimeSeries> files;
  for (const auto& f : c["files"]) files.push_back(read_csv(nomoto::test::data_path("hidden_other_simulator/" + f.get<std::string>())));
  const Diagnosis d = diagnose(files, builtin());
  const auto& missing = c["expect"]["missing"];
  if (missing.empty()) {
    EXPECT_TRUE(d.missing_effects.empty()) << summary(d);
  } else {
    ASSERT_FALSE(d.missing_effects.empty()) << summary(d);
    EXPECT_EQ(d.missing_effects[0], missing[0].get<std::string>()) << summary(d);
    EXPECT_GE(fall(d), 0.7) << summary(d);
  }
  for (const auto& [name, tol] : c["expect"]["params"].items())
    EXPECT_NEAR(param(d.final, name), tol[0].get<double>(), tol[1].get<double>()) << summary(d);
}

INSTANTIATE_TEST_SUITE_P(Cases, OtherSimulator, ::testing::Values("d01", "d02", "d03", "d04"));

TEST(Hidden, ACandidateThatCannotPassStopsItsHeldOutFitsWithTheSameAnswer) {
  // The rule needs a validation error 10 % below the current model's: once
  // the held-out files done already pool above that (over every file's
  // samples, a lower bound), the rest cannot save it. Stopped there, the
  // diagnosis must reach the same answer with fewer fits, and every number
  // it reports for a stopped candidate must be a true lower bound.
  const Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=0.8"});
  const auto files = zigzags(s, 12, kCampaign);
  DiagnoseOptions all = builtin();
  all.stop_early = false;
  const Diagnosis full = diagnose(files, all), quick = diagnose(files, builtin());
  EXPECT_EQ(quick.missing_effects, full.missing_effects) << summary(quick);
  EXPECT_EQ(quick.final.label, full.final.label);
  EXPECT_DOUBLE_EQ(quick.final.validation_rms_heading_deg, full.final.validation_rms_heading_deg);
  EXPECT_LT(quick.fits, full.fits);
  ASSERT_EQ(quick.steps.size(), full.steps.size());
  size_t stopped = 0;
  for (size_t k = 0; k < quick.steps.size(); ++k) {
    ASSERT_EQ(quick.steps[k].candidates.size(), full.steps[k].candidates.size());
    EXPECT_EQ(quick.steps[k].accepted, full.steps[k].accepted);
    for (size_t i = 0; i < quick.steps[k].candidates.size(); ++i) {
      const auto& q = quick.steps[k].candidates[i];
      const auto& f = full.steps[k].candidates[i];
      EXPECT_FALSE(f.validation_stopped);
      if (!q.validation_stopped) {
        if (q.valid) EXPECT_DOUBLE_EQ(q.validation_rms_heading_deg, f.validation_rms_heading_deg) << q.label;
        continue;
      }
      ++stopped;
      EXPECT_FALSE(q.accepted);
      EXPECT_LT(q.validation_files_done, files.size());
      EXPECT_LE(q.validation_rms_heading_deg, f.validation_rms_heading_deg * (1 + 1e-12)) << q.label;
      EXPECT_TRUE(q.verdict.find("at least") != std::string::npos || q.verdict.find("at most") != std::string::npos)
          << q.verdict;  // (said as a bound)
    }
  }
  EXPECT_GT(stopped, 0u) << summary(quick);
}
