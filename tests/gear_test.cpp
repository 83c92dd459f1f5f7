#include <gtest/gtest.h>

#include <cmath>

#include "nomoto/gear/steering_gear.hpp"
#include "test_util.hpp"

using nomoto::GearParams;
using nomoto::SteeringGear;
using nomoto::test::kDeg;
using nomoto::test::kRad;

TEST(Gear, RateLimitedRampThenHold) {
  SteeringGear g(GearParams{});  // 35 deg, 2.32 deg/s
  g.command(0.0, 10 * kRad);
  EXPECT_NEAR(g.angle(1.0) * kDeg, 2.32, 1e-12);
  EXPECT_NEAR(g.rate(1.0) * kDeg, 2.32, 1e-12);
  EXPECT_TRUE(g.flags(1.0) & nomoto::kGearRateLimited);
  const double t_arr = 10.0 / 2.32;
  EXPECT_NEAR(g.segment().t_break, t_arr, 1e-12);
  EXPECT_NEAR(g.angle(t_arr + 1.0) * kDeg, 10.0, 1e-12);
  EXPECT_EQ(g.rate(t_arr + 1.0), 0.0);
  EXPECT_EQ(g.flags(t_arr + 1.0), 0u);
}

TEST(Gear, SaturatesAtMax) {
  SteeringGear g(GearParams{});
  g.command(0.0, 50 * kRad);
  EXPECT_NEAR(g.commanded() * kDeg, 35.0, 1e-12);
  EXPECT_TRUE(g.flags(0.0) & nomoto::kGearSaturated);  // command clipped
  EXPECT_NEAR(g.angle(100.0) * kDeg, 35.0, 1e-12);
  g.command(100.0, -30 * kRad);  // 35 to -30 deg takes 28 s (DESIGN.md)
  EXPECT_NEAR(g.segment().t_break - 100.0, 65.0 / 2.32, 1e-9);
  EXPECT_EQ(g.flags(130.0), 0u);
}

TEST(Gear, ReversalMidTravelStartsFromTheCurrentAngle) {
  SteeringGear g(GearParams{});
  g.command(0.0, 20 * kRad);
  g.command(2.0, -20 * kRad);
  EXPECT_NEAR(g.angle(2.0) * kDeg, 4.64, 1e-12);
  EXPECT_NEAR(g.angle(3.0) * kDeg, 4.64 - 2.32, 1e-12);
}

TEST(Gear, FirstOrderLagWithRateLimit) {
  GearParams p;
  p.lag_s = 2.0;
  SteeringGear g(p);
  g.command(0.0, 10 * kRad);
  // full rate while (10 - delta)/lag > rate, i.e. until delta = 10 - 4.64 deg
  const double tb = (10.0 - 2.32 * 2.0) / 2.32;
  EXPECT_NEAR(g.segment().t_break, tb, 1e-12);
  EXPECT_NEAR(g.angle(tb) * kDeg, 10.0 - 4.64, 1e-12);
  EXPECT_NEAR(g.angle(tb + 2.0) * kDeg, 10.0 - 4.64 * std::exp(-1.0), 1e-12);
  // continuity of the rate at the break
  EXPECT_NEAR(g.rate(tb + 1e-9) * kDeg, 2.32, 1e-6);
  // small step: pure exponential
  SteeringGear h(p);
  h.command(0.0, 1 * kRad);
  EXPECT_NEAR(h.angle(2.0) * kDeg, 1.0 - std::exp(-1.0), 1e-12);
}

TEST(Gear, DeadZoneActsAsBacklash) {
  GearParams p;
  p.deadzone_deg = 0.5;
  SteeringGear g(p);
  g.command(0.0, 0.4 * kRad);  // inside the dead zone: no motion
  EXPECT_EQ(g.angle(10.0), 0.0);
  g.command(10.0, 5.0 * kRad);  // stops dead-zone short of the command
  EXPECT_NEAR(g.angle(100.0) * kDeg, 4.5, 1e-12);
  g.command(100.0, 4.2 * kRad);  // a small reversal is taken up by the play
  EXPECT_NEAR(g.angle(200.0) * kDeg, 4.5, 1e-12);
}

TEST(Gear, ResetPutsTheRudderAtRest) {
  SteeringGear g(GearParams{});
  g.reset(5.0, 3 * kRad);
  EXPECT_NEAR(g.angle(6.0) * kDeg, 3.0, 1e-12);
  EXPECT_EQ(g.rate(6.0), 0.0);
}
