// Kempf's zigzag with a residual helm (Nomoto 1957 sec 2.4), label `hidden`:
// the correction must hold for the kind, not one case. Ships across Nomoto's
// Table I range, three zigzags, a residual helm of either sign and three
// sizes, noise-free and first order (where the lines are exact): the
// recommended K and T within 5 % of the truth (the tolerance). A
// second-order ship with a helm must give the indices its unbiased zigzag
// gives, within 5 %.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {
TimeSeries zigzag(const Ship& s, double delta, double psi, double duration = 700) {
  Hysteresis law(delta * kRad, psi * kRad);
  LoopOptions o;
  o.duration_s = duration;
  o.switching = Switching::kContinuous;
  o.heading0_deg = 12.0;
  return run_law(s, law, o).series;
}
std::string num(double v) { return std::to_string(v); }
}  // namespace

TEST(HiddenZigzagHelm, EitherSignOfHelmOnAFirstOrderShipGivesKAndTWithin5Percent) {
  int cases = 0, warned = 0;
  for (const auto& [K, T] : {std::pair{0.0527, 46.0}, {0.05, 30.0}, {0.09, 41.0}, {0.15, 14.0}}) {
    for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}, {15.0, 5.0}}) {
      for (double b : {-1.2, -0.8, -0.4, 0.4, 0.8, 1.2}) {
        Ship s = ship_from_args("nomoto1+rudder_bias", {"K=" + num(K), "T=" + num(T), "rudder_bias.bias_deg=" + num(b)});
        const auto z = analyse_zigzag(zigzag(s, d, p));
        const std::string what = "K " + num(K) + " T " + num(T) + " zigzag " + num(d) + "/" + num(p) + " helm " +
                                 num(b) + " deg\n" + z.report();
        EXPECT_NEAR(z.K, K, 0.05 * K) << what;
        EXPECT_NEAR(z.T, T, 0.05 * T) << what;
        EXPECT_TRUE(z.residual_detected) << what;
        EXPECT_NEAR(z.residual_helm_deg, b, 0.05 * std::abs(b)) << what;
        EXPECT_GT(z.residual_rate_degps * b, 0.0) << what;  // the hidden turning on the helm's side
        // a correction that changes K's sign or T by 2x says so, with both
        const bool big = z.K * z.K_te <= 0 || std::abs(std::log(z.T / z.T_te)) > std::log(2.0);
        EXPECT_EQ(!z.correction_warning.empty(), big) << what;
        if (big) EXPECT_NE(z.report().find("uncorrected K = "), std::string::npos) << what;
        warned += big;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 72);
  std::printf("%d of %d cases changed K's sign or T by more than 2x, with a warning\n", warned, cases);
}

TEST(HiddenZigzagHelm, NoHelmIsNotDetectedAndChangesNothing) {
  for (const auto& [K, T] : {std::pair{0.0527, 46.0}, {0.15, 14.0}}) {
    Ship s = ship_from_args("nomoto1", {"K=" + num(K), "T=" + num(T)});
    const auto z = analyse_zigzag(zigzag(s, 10, 10));
    EXPECT_FALSE(z.residual_detected) << z.report();
    EXPECT_NEAR(z.residual_helm_deg, 0.0, 0.01) << z.report();
    EXPECT_EQ(z.K, z.K_te);
  }
}

TEST(HiddenZigzagHelm, ASecondOrderShipWithAHelmGivesTheIndicesOfItsUnbiasedZigzag) {
  // The Fig. 2 freighter (second order) with a residual helm of either sign,
  // noisy as a trial (seeded): its first-order K, T are those of its zigzag
  // without the helm, within 5 %; never a negative K.
  Ship clean = load_ship(test::ship_path("nomoto_freighter.toml"));
  const auto z0 = analyse_zigzag(zigzag(clean, 10, 10, 500));
  std::mt19937 gen(5);
  for (double b : {-0.8, 0.8, 1.5}) {
    Ship s = load_ship(test::ship_path("nomoto_freighter.toml"));
    s = ship_from_args("nomoto2+rudder_bias", {"K=0.09", "T1=45", "T2=6", "T3=10", "rudder_bias.bias_deg=" + num(b)});
    TimeSeries ts = zigzag(s, 10, 10, 500);
    add_instrument_noise(ts, {0.05, 0.02, false}, gen);
    const auto z = analyse_zigzag(ts);
    const std::string what = "helm " + num(b) + "\n" + z.report() + "unbiased:\n" + z0.report();
    EXPECT_GT(z.K, 0.0) << what;
    EXPECT_NEAR(z.K, z0.K, 0.05 * z0.K) << what;
    EXPECT_NEAR(z.T, z0.T, 0.05 * z0.T) << what;
    EXPECT_NEAR(z.residual_helm_deg, b, 0.15 * std::abs(b)) << what;
  }
}
