// The IMO manoeuvring criteria (nomoto/analysis/imo.hpp): the limits' three
// regimes of L/V, the values of a first-order ship against an independent
// RK4 of the same manoeuvres, a course-unstable ship, and the coverage of
// the intervals drawn from a fit's covariance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "nomoto/analysis/imo.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "rk4_reference.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

const ImoCriterion& criterion(const ImoResult& r, const std::string& key) {
  for (const auto& c : r.criteria)
    if (c.key == key) return c;
  throw std::runtime_error("no criterion " + key);
}

/// An independent RK4 of a rudder step (rate-limited ramp to delta0) on
/// T r' + r = K delta at speed U: the distance run when the heading has
/// turned 10 deg, the advance at 90 deg and the transfer at 180 deg.
struct Rk4Turn {
  double run10 = NAN, advance = NAN, transfer = NAN;
};
Rk4Turn rk4_turn(double K, double T, double U, double delta0_deg, double rate_degps) {
  const double h = 0.01;
  double t = 0, psi = 0, r = 0, x = 0, y = 0;
  auto delta = [&](double tt) { return std::min(delta0_deg, rate_degps * tt) * kRad; };
  auto f = [&](double tt, const double* s, double* ds) {
    ds[0] = s[1];
    ds[1] = (K * delta(tt) - s[1]) / T;
    ds[2] = U * std::cos(s[0]);
    ds[3] = U * std::sin(s[0]);
  };
  Rk4Turn out;
  while (t < 3000 && !std::isfinite(out.transfer)) {
    double n[4] = {psi, r, x, y};
    nomoto::test::rk4_step<4>(f, t, h, n, t + h);
    const double a = psi / kRad, b = n[0] / kRad;
    if (!std::isfinite(out.run10) && a < 10 && b >= 10) out.run10 = U * (t + h * (10 - a) / (b - a));
    if (!std::isfinite(out.advance) && a < 90 && b >= 90) out.advance = x + (n[2] - x) * (90 - a) / (b - a);
    if (!std::isfinite(out.transfer) && a < 180 && b >= 180) out.transfer = y + (n[3] - y) * (180 - a) / (b - a);
    psi = n[0], r = n[1], x = n[2], y = n[3], t += h;
  }
  return out;
}

}  // namespace

TEST(Imo, TheOvershootLimitsInTheirThreeRegimesOfLOverV) {
  // MSC.137(76) 5.4.2: below L/V = 10 s, from 30 s, and linear between
  EXPECT_DOUBLE_EQ(imo_first_overshoot_limit_deg(5), 10.0);
  EXPECT_DOUBLE_EQ(imo_first_overshoot_limit_deg(10), 10.0);
  EXPECT_DOUBLE_EQ(imo_first_overshoot_limit_deg(20), 15.0);
  EXPECT_DOUBLE_EQ(imo_first_overshoot_limit_deg(30), 20.0);
  EXPECT_DOUBLE_EQ(imo_first_overshoot_limit_deg(45), 20.0);
  EXPECT_DOUBLE_EQ(imo_second_overshoot_limit_deg(5), 25.0);
  EXPECT_DOUBLE_EQ(imo_second_overshoot_limit_deg(10), 25.0);
  EXPECT_DOUBLE_EQ(imo_second_overshoot_limit_deg(20), 32.5);
  EXPECT_DOUBLE_EQ(imo_second_overshoot_limit_deg(30), 40.0);
  EXPECT_DOUBLE_EQ(imo_second_overshoot_limit_deg(45), 40.0);
}

TEST(Imo, AFirstOrderShipsTurnsAgreeWithAnIndependentRk4) {
  // K 0.05 1/s, T 30 s, L 150 m at 7.5 m/s (L/V 20 s), the default gear
  // (35 deg at 2.32 deg/s); the track at the approach speed.
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30"});
  ImoOptions o;
  o.length_m = 150, o.speed_mps = 7.5, o.draws = 0;
  const ImoResult r = imo_criteria(s, o);
  EXPECT_DOUBLE_EQ(r.L_over_V_s, 20.0);
  const double rate = s.gear.rate_degps;
  const Rk4Turn t10 = rk4_turn(0.05, 30, 7.5, 10, rate), t35 = rk4_turn(0.05, 30, 7.5, 35, rate);
  EXPECT_NEAR(criterion(r, "initial_turning_distance_L").value, t10.run10 / 150, 0.005 * t10.run10 / 150);
  EXPECT_NEAR(criterion(r, "advance_L").value, t35.advance / 150, 0.005 * t35.advance / 150);
  EXPECT_NEAR(criterion(r, "tactical_diameter_L").value, t35.transfer / 150, 0.005 * t35.transfer / 150);
  // the steady turn's diameter 2 U / (K delta) bounds the tactical diameter from below
  EXPECT_GT(criterion(r, "tactical_diameter_L").value, 2 * 7.5 / (0.05 * 35 * kRad) / 150);
  EXPECT_DOUBLE_EQ(criterion(r, "zigzag_10_10_first_overshoot_deg").limit, 15.0);
  EXPECT_FALSE(criterion(r, "stopping_track_reach_L").assessable);
}

TEST(Imo, TheFirstOvershootIsTheOneTheZigzagVerbMeasures) {
  // the 10/10 zigzag of the same model, analysed as `nomoto zigzag` does
  Ship s = ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"});
  ImoOptions o;
  o.length_m = 138, o.speed_mps = 7.7, o.draws = 0;
  const ImoResult r = imo_criteria(s, o);
  Hysteresis law(10 * kRad, 10 * kRad);
  LoopOptions lo;
  lo.duration_s = 1200;
  const ZigzagResult z = analyse_zigzag(run_law(s, law, lo).series);
  ASSERT_GE(z.overshoots_deg.size(), 2u);
  EXPECT_NEAR(criterion(r, "zigzag_10_10_first_overshoot_deg").value, z.overshoots_deg[0], 0.3);
  EXPECT_NEAR(criterion(r, "zigzag_10_10_second_overshoot_deg").value, z.overshoots_deg[1], 0.3);
}

TEST(Imo, ACourseUnstableShipWhoseLoopIsWiderThanTheRudderCannotBeZigzagged) {
  // Norrbin's T r' - r + n3 r^3 = K delta with a spiral loop to +-0.6 deg/s:
  // 10 deg of rudder (K delta = 0.17 deg/s of steady rate) cannot reverse it
  Ship s = ship_from_args("nomoto1+cubic_yaw", {"K=-0.01", "T=-60", "cubic_yaw.p=-9000", "allow_unstable=true"});
  ImoOptions o;
  o.length_m = 300, o.speed_mps = 7.5, o.draws = 0;
  const ImoResult r = imo_criteria(s, o);
  const auto& c = criterion(r, "zigzag_10_10_first_overshoot_deg");
  EXPECT_FALSE(c.assessable);
  EXPECT_NE(c.reason.find("does not answer 10 deg of rudder"), std::string::npos) << c.reason;
}

TEST(Imo, TheIntervalOfTheFirstOvershootHoldsTheTruthInNineteenOfTwentyCampaigns) {
  // 200 campaigns of a known first-order ship (one 10/10 and one 20/20
  // zigzag each, seeded instrument noise), each fitted; the 95 % interval of
  // the 10/10 first overshoot from 100 draws of its covariance holds the
  // true ship's in 90-99 % of them.
  const Ship truth = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  ImoOptions o;
  o.length_m = 150, o.speed_mps = 7.5, o.draws = 0;
  o.only = {"zigzag_10_10_first_overshoot_deg"};
  const double true_value = criterion(imo_criteria(truth, o), o.only[0]).value;
  ASSERT_TRUE(std::isfinite(true_value));
  int held = 0, counted = 0;
  for (unsigned c = 0; c < 200; ++c) {
    std::mt19937 gen(1000 + c);
    std::vector<TimeSeries> files;
    for (double d : {10.0, 20.0}) {
      Hysteresis law(d * kRad, d * kRad);
      LoopOptions lo;
      lo.duration_s = 300;
      TimeSeries ts = run_law(truth, law, lo).series;
      add_instrument_noise(ts, {0.5, 0.2, false}, gen);  // (noisy: the interval is a few tenths of a degree)
      ts.source = "zz" + std::to_string(static_cast<int>(d)) + ".csv";
      files.push_back(ts);
    }
    const FitResult f = fit_model(files, "nomoto1");
    ASSERT_EQ(f.covariance.size(), f.params.size() * f.params.size());
    Ship s = truth;
    s.params = f.params;
    ImoOptions od = o;
    od.draws = 100;
    od.seed = c + 1;
    od.covariance = f.covariance;
    const auto& k = criterion(imo_criteria(s, od), o.only[0]);
    if (!std::isfinite(k.ci_lo)) continue;
    ++counted;
    held += (k.ci_lo <= true_value && true_value <= k.ci_hi) ? 1 : 0;
  }
  ASSERT_GE(counted, 190);
  const double coverage = static_cast<double>(held) / counted;
  std::printf("coverage of the 95 %% interval: %d of %d campaigns\n", held, counted);
  EXPECT_GE(coverage, 0.90) << held << " of " << counted;
  EXPECT_LE(coverage, 0.99) << held << " of " << counted;
}

TEST(Imo, TheOvershootsPredictedWithTheZigzagHeldOutAreTheMeasuredOnes) {
  // A campaign of the Fig. 2 freighter with instrument noise: the model
  // fitted to the 20/20 and 15/5 zigzags predicts the 10/10 zigzag's
  // overshoots that `nomoto zigzag` measures in the recording it never saw.
  const Ship truth = ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"});
  std::mt19937 gen(31);
  auto zigzag_run = [&](double d, double p) {
    Hysteresis law(d * kRad, p * kRad);
    LoopOptions lo;
    lo.duration_s = 600;
    TimeSeries ts = run_law(truth, law, lo).series;
    add_instrument_noise(ts, {0.05, 0.02, false}, gen);
    ts.source = "zz" + std::to_string(static_cast<int>(d)) + "_" + std::to_string(static_cast<int>(p)) + ".csv";
    return ts;
  };
  const TimeSeries held_out = zigzag_run(10, 10);
  const FitResult f = fit_model({zigzag_run(20, 20), zigzag_run(15, 5)}, "nomoto2");
  Ship s = truth;
  s.params = f.params;
  ImoOptions o;
  o.length_m = 138, o.speed_mps = 8.23, o.draws = 0;
  const ImoResult r = imo_criteria(s, o);
  const ZigzagResult measured = analyse_zigzag(held_out);
  ASSERT_GE(measured.overshoots_deg.size(), 2u);
  EXPECT_NEAR(criterion(r, "zigzag_10_10_first_overshoot_deg").value, measured.overshoots_deg[0], 0.3);
  EXPECT_NEAR(criterion(r, "zigzag_10_10_second_overshoot_deg").value, measured.overshoots_deg[1], 0.3);
}
