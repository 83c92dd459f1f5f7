#include <gtest/gtest.h>

#include <cmath>

#include "nomoto/pilot/autopilot.hpp"
#include "nomoto/pilot/laws.hpp"
#include "test_util.hpp"

using nomoto::LawInput;
using nomoto::test::kDeg;
using nomoto::test::kRad;

namespace {
LawInput in(double e_deg, double dt = 0.1, bool limit = false, double r = 0.0) {
  LawInput i;
  i.error = e_deg * kRad;
  i.dt = dt;
  i.gear_at_limit = limit;
  i.yaw_rate = r;
  return i;
}
}  // namespace

TEST(Hysteresis, KempfSwitchingSequence) {
  nomoto::Hysteresis h(10 * kRad, 10 * kRad);
  // starts at +delta*, switches at +psi*, back at -psi*
  const double errors[] = {0, 5, 9.9, 10.0, 5, -5, -9.9, -10.0, -5, 9.99, 10.01};
  const double expect[] = {10, 10, 10, -10, -10, -10, -10, 10, 10, 10, -10};
  for (size_t i = 0; i < std::size(errors); ++i)
    EXPECT_NEAR(h.update(in(errors[i])) / kRad, expect[i], 1e-12) << "step " << i;
}

TEST(Hysteresis, ModifiedZigzagSwitchesEarly) {
  nomoto::Hysteresis h(5 * kRad, 1 * kRad);  // Fujino (psi*, delta*) = (1, 5)
  EXPECT_GT(h.update(in(0.9)), 0);
  EXPECT_LT(h.update(in(1.0)), 0);
  EXPECT_LT(h.update(in(-0.9)), 0);
  EXPECT_GT(h.update(in(-1.0)), 0);
}

TEST(Hysteresis, PhaseLeadFilterMatchesItsStepResponse) {
  // G_D(s) = gamma (1 + T_D s)/(1 + gamma T_D s): a unit step of e from rest
  // gives e_f(t) = 1 + (gamma - 1)(1 - e^{-t/(gamma T_D)}): 1 at once, gamma at the end.
  const double gamma = 0.25, TD = 4.0;
  nomoto::Hysteresis h(10 * kRad, 100 * kRad, gamma, TD);
  h.update(in(0.0, 0.0));
  for (int k = 1; k <= 50; ++k) {
    h.update(in(1.0, 0.1));
    // the step is seen held from tick 1: after k ticks the filter has been driven for (k-1) dt
    const double t = (k - 1) * 0.1;
    EXPECT_NEAR(h.filtered_error() / kRad, 1.0 + (gamma - 1.0) * (1.0 - std::exp(-t / (gamma * TD))) , 1e-12);
  }
}

TEST(Hysteresis, RejectsBadParameters) {
  EXPECT_THROW(nomoto::Hysteresis(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(nomoto::Hysteresis(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(nomoto::Hysteresis(1.0, 1.0, 1.5, 2.0), std::invalid_argument);
}

TEST(Pid, SteersAgainstTheErrorAndTheYawRate) {
  nomoto::Pid pid(2.0, 0.0, 10.0);
  EXPECT_NEAR(pid.update(in(1.0)) / kRad, -2.0, 1e-12);
  EXPECT_NEAR(pid.update(in(0.0, 0.1, false, 0.1 * kRad)) / kRad, -1.0, 1e-12);
}

TEST(Pid, AntiWindupWhileSaturated) {
  nomoto::Pid pid(1.0, 0.1, 0.0);
  for (int k = 0; k < 100; ++k) pid.update(in(10.0, 0.1, false));
  const double i_before = pid.integral();
  EXPECT_NEAR(i_before, 100 * 0.1 * 10 * kRad, 1e-12);
  for (int k = 0; k < 100; ++k) pid.update(in(10.0, 0.1, true));  // at the limit: no growth
  EXPECT_DOUBLE_EQ(pid.integral(), i_before);
  pid.update(in(-5.0, 0.1, true));  // ...but it may shrink
  EXPECT_NEAR(pid.integral(), i_before - 0.5 * kRad, 1e-12);
}

TEST(Deadband, NoHelmInsideTheBand) {
  nomoto::Deadband d(2.0, 1.0 * kRad);
  EXPECT_EQ(d.update(in(0.9)), 0.0);
  EXPECT_EQ(d.update(in(-1.0)), 0.0);
  EXPECT_NEAR(d.update(in(3.0)) / kRad, -4.0, 1e-12);
  EXPECT_NEAR(d.update(in(-3.0)) / kRad, 4.0, 1e-12);
}

TEST(Deadband, LowPassAheadDelaysTheResponse) {
  nomoto::Deadband d(1.0, 1.0 * kRad, 10.0);
  d.update(in(0.0, 0.0));
  EXPECT_EQ(d.update(in(5.0)), 0.0);  // the filter has not moved yet
  double last = 0;
  for (int k = 0; k < 200; ++k) last = d.update(in(5.0));
  EXPECT_LT(last, 0.0);
  EXPECT_NEAR(last / kRad, -(5.0 * (1 - std::exp(-2.0)) - 1.0), 1e-9);  // 200 ticks of dt/tau = 0.01
}

TEST(Wrap, HeadingErrorWrapsToPlusMinus180) {
  EXPECT_NEAR(nomoto::wrap_pi(350 * kRad) / kRad, -10.0, 1e-9);
  EXPECT_NEAR(nomoto::wrap_pi(-190 * kRad) / kRad, 170.0, 1e-9);
  EXPECT_NEAR(nomoto::wrap_pi(180 * kRad) / kRad, 180.0, 1e-9);
  EXPECT_NEAR(nomoto::wrap_pi(725 * kRad) / kRad, 5.0, 1e-9);
}

TEST(Autopilot, ClampsToTheGearWrapsTheErrorAndTimesItsSteps) {
  // A 120 deg course change by PID asks for far more than the gear's 35 deg:
  // the autopilot clamps its command and tells the law the gear is at its
  // limit, so the integral may not grow (anti-windup).
  nomoto::Autopilot ap(std::make_unique<nomoto::Pid>(1.5, 0.01, 0.0), 35 * kRad, 120 * kRad);
  const double c0 = ap.step(0.0, 0.0, 0.0, false);
  EXPECT_NEAR(c0 * kDeg, 35.0, 1e-12);
  EXPECT_TRUE(ap.clamped());
  EXPECT_NEAR(ap.error() * kDeg, -120.0, 1e-12);
  ap.step(0.1, 0.0, 0.0, false);
  ap.step(0.2, 0.0, 0.0, false);
  EXPECT_EQ(static_cast<nomoto::Pid&>(ap.law()).integral(), 0.0);  // no windup while clamped
  // heading 350 deg against a setpoint of 10 deg is an error of -20 deg, not 340
  nomoto::Autopilot ap2(std::make_unique<nomoto::Pid>(1.0, 0.0, 0.0), 35 * kRad, 10 * kRad);
  EXPECT_NEAR(ap2.step(0.0, 350 * kRad, 0.0, false) * kDeg, 20.0, 1e-9);
  // without a setpoint it holds the first heading it sees
  nomoto::Autopilot ap3(std::make_unique<nomoto::Pid>(1.0, 0.0, 0.0), 35 * kRad);
  EXPECT_EQ(ap3.step(0.0, 0.3, 0.0, false), 0.0);
  EXPECT_NEAR(ap3.setpoint(), 0.3, 0.0);
}
