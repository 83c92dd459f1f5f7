// Nomoto 1957 sec 2.4, Kempf's zigzag test, eqs. (10)-(15) (OCR-corrected and
// with the neglected exponentials kept; docs/paper-corrections.md).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {
TimeSeries zigzag(const Ship& s, double delta, double psi, Switching sw = Switching::kContinuous) {
  Hysteresis law(delta * kRad, psi * kRad);
  LoopOptions o;
  o.duration_s = 700;
  o.switching = sw;
  o.heading0_deg = 47.0;
  return run_law(s, law, o).series;
}
}  // namespace

TEST(PaperNomotoZigzag, Eqs10To15AreExactOnAFirstOrderShip) {
  // Every line of (10)/(11), (12)/(13), (14), (15) recovers K and T of a simulated
  // first-order ship (noise-free, relay switched at the exact crossing): 0.1 %.
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30"});
  const auto z = analyse_zigzag(zigzag(s, 10, 10));
  ASSERT_GE(z.lines.size(), 10u);
  EXPECT_FALSE(z.modified);
  EXPECT_NEAR(z.delta0_deg, 10.0, 1e-6);
  EXPECT_NEAR(z.times.t1, 10.0 / 2.32, 1e-6);
  for (const auto& l : z.lines) {
    if (std::isfinite(l.K)) EXPECT_NEAR(l.K, 0.05, 0.001 * 0.05) << "eq. " << l.eq;
    else EXPECT_NEAR(l.T, 30.0, 0.001 * 30.0) << "eq. " << l.eq;
  }
  EXPECT_NEAR(z.K, 0.05, 5e-5);
  EXPECT_NEAR(z.T, 30.0, 0.03);
  EXPECT_FALSE(z.residual_detected);
  EXPECT_EQ(z.lines[0].eq, "10.1");  // te >= t2 + 2 t1 for this ship
}

TEST(PaperNomotoZigzag, SampledRelayAndNoiseStayClose) {
  // As the LCM processes run it (relay at the 10 Hz ticks) and with sea-trial
  // noise (heading 0.05 deg, yaw rate 0.02 deg/s, rudder 0.05 deg; seeded): 1 %.
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30"});
  TimeSeries ts = zigzag(s, 10, 10, Switching::kSampled);
  std::mt19937 gen(11);
  std::normal_distribution<double> nh(0, 0.05), nr(0, 0.02), nd(0, 0.05);
  for (size_t i = 0; i < ts.size(); ++i) {
    ts.heading_deg[i] += nh(gen);
    ts.yaw_rate_degps[i] += nr(gen);
    ts.rudder_deg[i] += nd(gen);
  }
  const auto z = analyse_zigzag(ts);
  EXPECT_NEAR(z.K, 0.05, 0.01 * 0.05) << z.report();
  EXPECT_NEAR(z.T, 30.0, 0.01 * 30.0) << z.report();
}

TEST(PaperNomotoZigzag, Fig2FreighterWithinTheFirstOrderApproximation) {
  // The Fig. 2 freighter (second order) seen through the first-order analysis.
  // Nomoto sec 1.3: the T matching the ultimate phase is T1 + T2 - T3 = 41 s,
  // while the T that best simulates a zigzag is another (measured here: the
  // output-error first-order fit of this 10/10 zigzag gives K = 0.0789 1/s,
  // T = 34.5 s). The zigzag lines must agree with that best first-order fit of
  // the same run within 10 %, and lie within 20 % (K) and 25 % (T) of K and
  // T1 + T2 - T3.
  Ship s = load_ship(test::ship_path("nomoto_freighter.toml"));
  const TimeSeries ts = zigzag(s, 10, 10);
  const auto z = analyse_zigzag(ts);
  const auto f = fit_model({ts}, "nomoto1");
  EXPECT_NEAR(z.K, f.param("nomoto1.K"), 0.1 * f.param("nomoto1.K")) << z.report() << f.report();
  EXPECT_NEAR(z.T, f.param("nomoto1.T"), 0.1 * f.param("nomoto1.T")) << z.report() << f.report();
  EXPECT_NEAR(z.K, 0.090, 0.2 * 0.090) << z.report();
  EXPECT_NEAR(z.T, 41.0, 0.25 * 41.0) << z.report();
}

TEST(PaperNomotoZigzag, ResidualHelmCorrectionBeatsTheNaiveEstimate) {
  // A ship with 0.5 deg of residual helm: the hidden turning is detected and the
  // corrected K, T are closer to the truth than the naive ones (sec 2.4).
  Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=0.5"});
  const auto z = analyse_zigzag(zigzag(s, 10, 10));
  EXPECT_TRUE(z.residual_detected) << z.report();
  EXPECT_GT(z.residual_rate_degps, 0.0);  // to starboard, as the bias
  EXPECT_LT(std::abs(z.K_corrected - 0.05), std::abs(z.K_te - 0.05)) << z.report();
  EXPECT_LT(std::abs(z.T_corrected - 30.0), std::abs(z.T_te - 30.0)) << z.report();
  EXPECT_EQ(z.K, z.K_corrected);
}

TEST(PaperNomotoZigzag, ModifiedZigzagReportsKStarTStar) {
  // Fujino's (1, 5) modified zigzag of a first-order ship: K*, T* equal K, T.
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30"});
  const auto z = analyse_zigzag(zigzag(s, 5, 1));
  EXPECT_TRUE(z.modified);
  EXPECT_NEAR(z.psi_star_deg, 1.0, 1e-3);
  EXPECT_NEAR(z.K, 0.05, 0.002 * 0.05) << z.report();
  EXPECT_NEAR(z.T, 30.0, 0.002 * 30.0) << z.report();
}

TEST(PaperNomotoZigzag, NotAZigzagIsAClearError) {
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30"});
  StepProgramme step(10 * kRad, 10 / 2.32);
  LoopOptions o;
  o.duration_s = 100;
  EXPECT_THROW(analyse_zigzag(run_programme(s, step, o).series), std::invalid_argument);
  TimeSeries no_rudder = zigzag(s, 10, 10);
  no_rudder.rudder_deg.clear();
  EXPECT_THROW(analyse_zigzag(no_rudder), std::invalid_argument);
}

TEST(PaperFujinoKStar, TrendOfFigs5And6AndIndependenceOfDeltaStar) {
  // Fujino & Motora Figs. 5-6: for a linear stable ship, K* and T* from the
  // first-order analysis of a (psi*, delta*) zigzag grow with psi*/delta* and,
  // at a fixed ratio, do not depend on delta* (ideal relay: within 1 %).
  Ship s = load_ship(test::ship_path("fujino_table2_stable.toml"));
  auto kt = [&](double delta, double ratio) {
    Hysteresis law(delta * kRad, ratio * delta * kRad);
    LoopOptions o;
    o.duration_s = 3000;
    o.switching = Switching::kContinuous;
    return analyse_zigzag(run_law(s, law, o).series);
  };
  const auto a = kt(5, 0.2), b = kt(10, 0.2), c = kt(10, 0.5), d = kt(10, 1.0);
  EXPECT_NEAR(a.K, b.K, 0.01 * b.K);
  EXPECT_NEAR(a.T, b.T, 0.01 * b.T);
  EXPECT_LT(b.K, c.K);
  EXPECT_LT(c.K, d.K);
  EXPECT_LT(b.T, c.T);
  EXPECT_LT(c.T, d.T);
}
