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
  g.command(100.0, -30 * kRad);  // 35 to -30 deg takes 28 s (the default gear, README "Ship files")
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

TEST(Gear, ACommandBeyondTheLimitIsAnOrderToGoHardOver) {
  SteeringGear g(GearParams{});
  EXPECT_TRUE(g.command(0.0, 100 * kRad));  // far beyond 35 deg: saturated, not refused
  EXPECT_NEAR(g.commanded() * kDeg, 35.0, 1e-12);
  EXPECT_TRUE(g.flags(1.0) & nomoto::kGearCommandClipped);
  EXPECT_NEAR(g.angle(100.0) * kDeg, 35.0, 1e-12);
  EXPECT_THROW(g.command(1.0, NAN), std::invalid_argument);
  EXPECT_FALSE(g.command(2.0, 100 * kRad));  // the command in force: nothing changes
}

TEST(Gear, AReplicaFollowingTheReportsMovesExactlyLikeTheGear) {
  // The ship process extrapolates each RUDDER_STATE with a replica of the
  // gear: with lag, dead zone and rate limit it must give the gear's angle
  // and limit flags exactly (bit for bit) between reports.
  GearParams p;
  p.lag_s = 2.0;
  p.deadzone_deg = 0.4;
  SteeringGear gear(p), replica(p);
  const double cmds_deg[] = {10, 10, -5, 0.2, 60, 60, -60, 3, 3.1};
  int changed = 0;
  for (int k = 0; k < 9; ++k) {
    const double t = 7.0 * k;
    gear.command(t, cmds_deg[k] * kRad);
    changed += replica.follow(gear.report(t));
    for (double s = 0.0; s < 7.0; s += 0.25) {
      EXPECT_EQ(replica.angle(t + s), gear.angle(t + s)) << t + s;
      EXPECT_EQ(replica.flags(t + s), gear.flags(t + s)) << t + s;
    }
  }
  EXPECT_LT(changed, 9);  // a repeated command changes nothing on the replica either
}

TEST(Gear, ANewCommandInsideTheDeadZoneKeepsTheMotion) {
  GearParams p;
  p.deadzone_deg = 1.0;
  SteeringGear g(p);
  g.command(0.0, 5 * kRad);
  const double rest = g.angle(10.0);
  EXPECT_NEAR(rest * kDeg, 4.0, 1e-12);
  EXPECT_FALSE(g.command(10.0, 4.5 * kRad));  // within 1 deg of the resting rudder
  EXPECT_EQ(g.angle(20.0), rest);
  EXPECT_TRUE(g.command(20.0, 8 * kRad));
}

TEST(Gear, TheFitsSmoothRateLimitIsTheGearsAsTauVanishes) {
  // The fit's differentiable gear, integrated (RK4, fine steps) against the
  // gear under the same command: within R tau of it, and closer as tau falls.
  GearParams p;  // 2.32 deg/s, no lag or dead zone
  const double R = p.rate_degps * kRad;
  for (double tau : {0.1, 0.01}) {
    SteeringGear g(p);
    double delta = 0.0, worst = 0.0;
    const double h = 1e-3;
    for (int k = 0; k < 20000; ++k) {
      const double t = k * h;
      const double cmd = k < 8000 ? 10 * kRad : -5 * kRad;
      g.command(t, cmd);  // a no-op while the command is unchanged
      auto f = [&](double d) { return nomoto::smooth_rate_limited_rate(cmd, d, R, tau); };
      const double k1 = f(delta), k2 = f(delta + 0.5 * h * k1), k3 = f(delta + 0.5 * h * k2), k4 = f(delta + h * k3);
      delta += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      worst = std::max(worst, std::abs(delta - g.angle(t + h)));
    }
    EXPECT_LT(worst, 1.5 * R * tau) << "tau " << tau;
  }
}
