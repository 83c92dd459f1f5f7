// The describing-function stability of nonlinear autopilot loops
// (analysis/stability.hpp): each element's describing function against its
// closed form, and the predicted self-excited oscillations against the
// time-domain simulation of the same loop.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "nomoto/core/units.hpp"
#include "nomoto/ident/frequency.hpp"
#include "nomoto/ident/limit_cycle.hpp"
#include "nomoto/analysis/stability.hpp"
#include "nomoto/io/ship_file.hpp"
#include "test_util.hpp"

using namespace nomoto;
using cd = std::complex<double>;

namespace {
/// The chain of `law` alone: a gear of unlimited travel and rate.
NonlinearLoop static_chain(const Law& law) {
  NonlinearLoop l;
  l.max_rad = 1e9;
  l.rate_radps = INFINITY;
  return with_law(l, law);
}
double f_sat(double x) {  // (2/pi)(asin x + x sqrt(1 - x^2)), the saturation's DF for x = limit / A <= 1
  return x >= 1 ? 1.0 : (2 / M_PI) * (std::asin(x) + x * std::sqrt(1 - x * x));
}
}  // namespace

// The laws' own elements (Law::element), not a copy of them: each against
// its closed form.
TEST(DescribingFunction, EachLawsElementMatchesItsClosedForm) {
  // tolerance 1e-3 relative: 1,024 samples a period of a discontinuous output
  const double w = 0.3;
  {  // relay with hysteresis (Gelb & Vander Velde): 4M/(pi A) (sqrt(1 - (h/A)^2) - j h/A)
    const double delta_star = 10 * kRad, psi_star = 2 * kRad;
    auto l = static_chain(Hysteresis(delta_star, psi_star, 0.5, 20.0));  // (its filter is its linear part)
    EXPECT_EQ(chain_threshold(l), psi_star);
    for (double A : {2.5 * kRad, 5 * kRad, 20 * kRad}) {
      const double r = psi_star / A;
      const cd want = 4 * delta_star / (M_PI * A) * cd(std::sqrt(1 - r * r), -r);
      const cd got = chain_describing_function(l, A, w);
      EXPECT_NEAR(std::abs(got - want) / std::abs(want), 0.0, 2e-3) << A;
    }
  }
  {  // dead zone of half-width b, gain k: k (1 - f(b/A))
    const double band = 1 * kRad;
    auto l = static_chain(Deadband(2.0, band, 20.0));  // (its low-pass is its linear part)
    for (double A : {1.2 * kRad, 3 * kRad, 10 * kRad}) {
      const double want = 2 * (1 - f_sat(band / A));
      const cd got = chain_describing_function(l, A, w);
      EXPECT_NEAR(got.real(), want, 2e-3 * want + 1e-4) << A;
      EXPECT_NEAR(got.imag(), 0.0, 1e-3);
    }
  }
  {  // saturation at the gear's travel (PID element): f(max/A)
    auto l = static_chain(Pid(1.5, 0.01, 30));  // (all of it is its linear part)
    l.max_rad = 35 * kRad;
    for (double A : {20 * kRad, 50 * kRad, 200 * kRad}) {
      const cd got = chain_describing_function(l, A, w);
      EXPECT_NEAR(got.real(), f_sat(l.max_rad / A), 2e-3) << A;
      EXPECT_NEAR(got.imag(), 0.0, 1e-3);
    }
  }
  {  // backlash of half-width b (unit slope): Re = 1/2 + (1/pi)(asin(1 - 2b/A) + (1 - 2b/A) sqrt(1 - (1 - 2b/A)^2)),
     // Im = -(4 b / (pi A)) (1 - b/A)
    auto l = static_chain(Pid(1.5, 0.01, 30));
    l.backlash_rad = 1 * kRad;
    for (double A : {1.5 * kRad, 3 * kRad, 10 * kRad}) {
      const double u = 1 - 2 * l.backlash_rad / A;
      const cd want(0.5 + (std::asin(u) + u * std::sqrt(1 - u * u)) / M_PI,
                    -4 * l.backlash_rad / (M_PI * A) * (1 - l.backlash_rad / A));
      const cd got = chain_describing_function(l, A, w);
      EXPECT_NEAR(std::abs(got - want), 0.0, 3e-3) << A;
    }
  }
}

TEST(DescribingFunction, ARateLimitedGearMakesItDependOnFrequency) {
  // a relay through a gear of rate R: the rudder a trapezoid whose ramps take
  // tau = 2 delta* / R; its fundamental is the relay's times sinc(w tau / 2),
  // delayed by tau / 2 (while the rudder reaches delta* within a half period)
  const double delta_star = 10 * kRad, psi_star = 2 * kRad;
  auto l = static_chain(Hysteresis(delta_star, psi_star));
  l.max_rad = 35 * kRad, l.rate_radps = 2.32 * kRad;
  const double tau = 2 * delta_star / l.rate_radps;  // 8.6 s
  const double A = 5 * kRad, r = psi_star / A;
  const cd relay = 4 * delta_star / (M_PI * A) * cd(std::sqrt(1 - r * r), -r);
  for (double w : {0.05, 0.1, 0.2}) {
    const double x = w * tau / 2;
    const cd want = relay * (std::sin(x) / x) * std::exp(cd(0, -x));
    const cd got = chain_describing_function(l, A, w);
    EXPECT_NEAR(std::abs(got - want) / std::abs(want), 0.0, 5e-3) << w;
  }
  EXPECT_GT(std::abs(chain_describing_function(l, A, 0.05)), 1.3 * std::abs(chain_describing_function(l, A, 0.3)));
}

namespace {
/// A law of the user's, not the library's: an ideal relay (no hysteresis)
/// that splits into no linear part and itself as the element.
class IdealRelay final : public Law {
 public:
  explicit IdealRelay(double d) : d_(d) {}
  std::string name() const override { return "ideal_relay"; }
  double update(const LawInput& in) override { return in.error > 0 ? -d_ : d_; }
  void reset() override {}
  std::unique_ptr<Law> clone() const override { return std::make_unique<IdealRelay>(*this); }
  std::unique_ptr<Law> element() const override { return clone(); }
 private:
  double d_;
};
/// And one that does not split at all.
class Opaque final : public Law {
 public:
  std::string name() const override { return "opaque"; }
  double update(const LawInput& in) override { return -in.error; }
  void reset() override {}
  std::unique_ptr<Law> clone() const override { return std::make_unique<Opaque>(*this); }
};
}  // namespace

TEST(DescribingFunction, ALawOfTheUsersIsAnalysedThroughItsOwnElement) {
  // the ideal relay's closed form 4 M / (pi A), from the law's own update()
  auto l = static_chain(IdealRelay(10 * kRad));
  for (double A : {1 * kRad, 5 * kRad}) {
    const cd got = chain_describing_function(l, A, 0.3);
    EXPECT_NEAR(got.real(), 4 * 10 * kRad / (M_PI * A), 2e-3 * 4 * 10 * kRad / (M_PI * A)) << A;
    EXPECT_NEAR(got.imag(), 0.0, 1e-3);
  }
  try {
    static_chain(Opaque());
    FAIL() << "a law with no element was analysed";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("opaque"), std::string::npos) << ex.what();
  }
}

namespace {
NonlinearLoop loop_of(const Ship& ship, const Law& law) { return with_law(loop_of_ship(ship, 0.1), law); }
void print(const char* what, const std::vector<PredictedCycle>& cs, const SimulatedOscillation& s) {
  for (const auto& c : cs)
    std::printf("%s: predicted %.3f deg, %.1f s, %s\n", what, c.amplitude_rad / kRad, c.period_s,
                c.stable ? "stable" : "unstable");
  std::printf("%s: simulated %.3f deg, %.1f s\n", what, s.amplitude_deg, s.period_s);
}
}  // namespace

TEST(Stability, KempfsZigzagIsTheRelaysStableCycle) {
  // Nomoto's Fig. 2 freighter, relay 10/10 through the 2.32 deg/s gear: one
  // stable cycle. Predicted 18.90 deg, 184.1 s; the simulation (sampled law,
  // dt 0.1 s) 19.26 deg, 185.8 s. Tolerance 5 % on both.
  const Ship ship = load_ship(test::ship_path("nomoto_freighter.toml"));
  NonlinearLoop l = loop_of(ship, Hysteresis(10 * kRad, 10 * kRad));
  const auto cs = predict_cycles(l);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_TRUE(cs[0].stable);
  Hysteresis law(10 * kRad, 10 * kRad);
  const auto sim = simulate_oscillation(ship, law, 0.1, 0.0, 20 * cs[0].period_s);
  print("relay 10/10", cs, sim);
  EXPECT_NEAR(cs[0].amplitude_rad / kRad / sim.amplitude_deg, 1.0, 0.05);
  EXPECT_NEAR(cs[0].period_s / sim.period_s, 1.0, 0.05);
}

TEST(Stability, ADeadBandHoldsACourseUnstableShipInASmallLimitCycle) {
  // Fujino's unstable ship (T1 < 0) under a 1 deg dead band, gain 1: the
  // band lets it drift, the helm pushes it back: a stable cycle of 2.09 deg,
  // 524 s (simulated 1.98 deg, 563 s), and beyond 105 deg a threshold past
  // which the loop cannot hold it. Tolerance 10 % on both.
  const Ship ship = load_ship(test::ship_path("fujino_table2_unstable.toml"));
  NonlinearLoop l = loop_of(ship, Deadband(1.0, 1 * kRad, 0.0));
  const auto cs = predict_cycles(l);
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_TRUE(cs[0].stable);
  EXPECT_FALSE(cs[1].stable);
  Deadband law(1.0, 1 * kRad, 0.0);
  const auto sim = simulate_oscillation(ship, law, 0.1, 1.2 * cs[0].amplitude_rad / kRad, 20 * cs[0].period_s);
  print("unstable ship, dead band", cs, sim);
  EXPECT_NEAR(cs[0].amplitude_rad / kRad / sim.amplitude_deg, 1.0, 0.10);
  EXPECT_NEAR(cs[0].period_s / sim.period_s, 1.0, 0.10);
}

TEST(Stability, AnUnstableCycleIsAThresholdTheSimulationConfirms) {
  // The freighter under a dead band of 1 deg, gain 3, with a 20 s low-pass:
  // an unstable cycle at 2.35 deg (period 162 s) and a stable one at 87 deg
  // (222 s; the gear's rate limit bounds it). Started inside the threshold
  // the loop settles; started outside it, it grows to the large cycle
  // (simulated 92.7 deg, 229 s: within 10 %).
  const Ship ship = load_ship(test::ship_path("nomoto_freighter.toml"));
  NonlinearLoop l = loop_of(ship, Deadband(3.0, 1 * kRad, 20.0));
  const auto cs = predict_cycles(l);
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_FALSE(cs[0].stable);
  EXPECT_TRUE(cs[1].stable);
  const double threshold = cs[0].amplitude_rad / kRad;
  Deadband inside(3.0, 1 * kRad, 20.0), outside(3.0, 1 * kRad, 20.0), big(3.0, 1 * kRad, 20.0);
  const auto settle = simulate_oscillation(ship, inside, 0.1, 0.7 * threshold, 4000);
  const auto grow = simulate_oscillation(ship, outside, 0.1, 1.5 * threshold, 6000);
  const auto cycle = simulate_oscillation(ship, big, 0.1, 1.2 * cs[1].amplitude_rad / kRad, 20 * cs[1].period_s);
  print("freighter, dead band with low-pass", cs, cycle);
  std::printf("  from %.2f deg: %.4f deg; from %.2f deg: %.2f deg\n", 0.7 * threshold, settle.amplitude_deg,
              1.5 * threshold, grow.amplitude_deg);
  EXPECT_LT(settle.amplitude_deg, 0.5 * threshold);
  EXPECT_GT(grow.amplitude_deg, 10 * threshold);
  EXPECT_NEAR(cs[1].amplitude_rad / kRad / cycle.amplitude_deg, 1.0, 0.10);
  EXPECT_NEAR(cs[1].period_s / cycle.period_s, 1.0, 0.10);
}

TEST(Stability, BacklashMakesAPidHunt) {
  // The freighter's PID (kp 1.5, ki 0.01 1/s, kd 30 s) through a gear with 1
  // deg of backlash: a small stable hunting cycle. Its amplitude comes out
  // (predicted 0.80 deg, simulated 0.79 deg: within 10 %); its period does
  // not (292 s against 400 s): the hunting waveform is far from a sine, the
  // describing function's assumption. Reported, asserted only loosely (50 %).
  Ship ship = load_ship(test::ship_path("nomoto_freighter.toml"));
  ship.gear.deadzone_deg = 1.0;
  NonlinearLoop l = loop_of(ship, Pid(1.5, 0.01, 30));
  const auto cs = predict_cycles(l);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_TRUE(cs[0].stable);
  Pid law(1.5, 0.01, 30);
  const auto sim = simulate_oscillation(ship, law, 0.1, 1.5 * cs[0].amplitude_rad / kRad, 20 * cs[0].period_s);
  print("pid with backlash", cs, sim);
  EXPECT_NEAR(cs[0].amplitude_rad / kRad / sim.amplitude_deg, 1.0, 0.10);
  EXPECT_NEAR(cs[0].period_s / sim.period_s, 1.0, 0.5);
}

TEST(Stability, ALinearPidLoopPredictsNothing) {
  // without backlash the freighter's PID loop only saturates at large
  // amplitude, and no crossing exists: no cycle; the simulation settles.
  const Ship ship = load_ship(test::ship_path("nomoto_freighter.toml"));
  NonlinearLoop l = loop_of(ship, Pid(1.5, 0.002, 30));
  EXPECT_TRUE(predict_cycles(l).empty());
  Pid law(1.5, 0.002, 30);
  const auto sim = simulate_oscillation(ship, law, 0.1, 10.0, 3000);
  EXPECT_LT(sim.amplitude_deg, 0.05);
}

TEST(Stability, FujinosTable2ShipsInTheModifiedZigzagHaveTheCycleLimitCycleAndTheSimulationFind) {
  // Fujino & Motora's Table 2 ships steered by modified zigzags: every one
  // has a limit cycle (Fujino's point). The loop's phase is flat within
  // 3 deg of -157 over a decade here, and the grid in omega at fixed A used
  // to step over the pair of crossings: `stability` printed "0 cycles" and
  // then a simulated 2.3 deg cycle. The prediction must find the cycle that
  // Fujino's describing function (`limit-cycle`) and the simulation find,
  // amplitude within 15 % of both. (Nearer the unstable ship's critical
  // ratio 0.174, at psi*/delta* = 0.16, the describing function's cycle is
  // 22 % above the simulated one: within its known accuracy, not within 15 %.)
  struct Case {
    const char* ship;
    double delta, psi;
  };
  for (const Case& c : {Case{"fujino_table2_stable.toml", 5, 1}, Case{"fujino_table2_stable.toml", 10, 2},
                        Case{"fujino_table2_unstable.toml", 5, 0.5}}) {
    const Ship ship = load_ship(test::ship_path(c.ship));
    NonlinearLoop l = loop_of(ship, Hysteresis(c.delta * kRad, c.psi * kRad));
    const auto cs = predict_cycles(l);
    const PredictedCycle* stable = nullptr;
    for (const auto& x : cs)
      if (x.stable && !stable) stable = &x;
    ASSERT_NE(stable, nullptr) << c.ship << " " << c.delta << "/" << c.psi;
    Hysteresis law(c.delta * kRad, c.psi * kRad);
    const auto sim = simulate_oscillation(ship, law, 0.1, 1.2 * stable->amplitude_rad / kRad, 20 * stable->period_s);
    print(c.ship, cs, sim);
    ASSERT_TRUE(std::isfinite(sim.period_s)) << c.ship;
    EXPECT_NEAR(stable->amplitude_rad / kRad / sim.amplitude_deg, 1.0, 0.15) << c.ship << " " << c.psi;
    EXPECT_TRUE(judge_prediction(cs, sim).agrees) << judge_prediction(cs, sim).reason;
    double p = 0;
    const auto roots = describing_function_roots(ship_indices(ship, &p), p, c.psi * kRad, c.delta * kRad);
    const DfRoot* fujino = nullptr;
    for (const auto& r : roots)
      if (r.stable && !fujino) fujino = &r;
    ASSERT_NE(fujino, nullptr) << c.ship;
    EXPECT_NEAR(stable->amplitude_rad / fujino->amplitude, 1.0, 0.15) << c.ship << " " << c.psi;
  }
}

TEST(Stability, APredictionTheSimulationContradictsIsFlagged) {
  // Fujino's unstable ship at psi*/delta* = 0.2, above its critical ratio:
  // no cycle predicted, yet started near the course the loop settles into a
  // 6 deg cycle. The verdict says they disagree, and why.
  const Ship ship = load_ship(test::ship_path("fujino_table2_unstable.toml"));
  NonlinearLoop l = loop_of(ship, Hysteresis(5 * kRad, 1 * kRad));
  const auto cs = predict_cycles(l);
  Hysteresis law(5 * kRad, 1 * kRad);
  const auto sim = simulate_oscillation(ship, law, 0.1, 1.5, 3000);
  ASSERT_TRUE(std::isfinite(sim.period_s));
  const Agreement a = judge_prediction(cs, sim);
  EXPECT_FALSE(a.agrees);
  EXPECT_NE(a.reason.find("predicts no limit cycle"), std::string::npos) << a.reason;
  // and a cycle the simulation confirms agrees
  SimulatedOscillation near;
  near.amplitude_deg = 2.3, near.period_s = 194;
  PredictedCycle c;
  c.amplitude_rad = 2.45 * kRad, c.period_s = 198.7, c.stable = true;
  EXPECT_TRUE(judge_prediction({c}, near).agrees);
  near.amplitude_deg = 1.5;  // 63 % off
  EXPECT_FALSE(judge_prediction({c}, near).agrees);
}
