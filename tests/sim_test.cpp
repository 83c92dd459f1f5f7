#include <gtest/gtest.h>

#include <cmath>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/ship_sim.hpp"
#include "rk4_reference.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kDeg;
using nomoto::test::kRad;

namespace {
struct ConstantRudder final : RudderSource {
  explicit ConstantRudder(double d) : d_(d) {}
  double angle(double) const override { return d_; }
  double next_breakpoint(double) const override { return 1e300; }
  double d_;
};

Ship first_order(double K, double T, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> p = {"K=" + std::to_string(K), "T=" + std::to_string(T)};
  p.insert(p.end(), extra.begin(), extra.end());
  return ship_from_args("nomoto1", p);
}
}  // namespace

TEST(ShipSimulator, FirstOrderStepResponseIsAnalytic) {
  // T r' + r = K delta, step delta0 at t = 0: r = K delta0 (1 - e^{-t/T}),
  // psi = K delta0 (t - T (1 - e^{-t/T})). Tolerance 1e-7 relative (rtol 1e-8).
  const double K = 0.05, T = 30.0, d0 = 10 * kRad;
  ShipSimulator sim(first_order(K, T));
  sim.start(0.0, 0.0, 0.0, 0.0, std::make_shared<ConstantRudder>(d0));
  for (double t = 1.0; t <= 300.0; t += 7.3) {
    sim.advance_to(t);
    const double r = K * d0 * (1 - std::exp(-t / T));
    const double psi = K * d0 * (t - T * (1 - std::exp(-t / T)));
    EXPECT_NEAR(sim.state().r, r, 1e-7 * K * d0) << t;
    EXPECT_NEAR(sim.state().psi, psi, 1e-7 * psi + 1e-12) << t;
  }
}

TEST(ShipSimulator, SecondOrderWithT3EqualT2IsFirstOrderWithT1) {
  // (1 + T3 s)/((1 + T1 s)(1 + T2 s)) = 1/(1 + T1 s) when T3 = T2 (Nomoto 1957 sec 1.3).
  Ship s2 = ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=6"});
  Ship s1 = first_order(0.09, 45);
  Hysteresis law1(10 * kRad, 10 * kRad), law2(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 800;
  auto a = run_law(s1, law1, o), b = run_law(s2, law2, o);
  ASSERT_EQ(a.series.size(), b.series.size());
  double worst = 0;
  for (size_t i = 0; i < a.series.size(); ++i)
    worst = std::max(worst, std::abs(a.series.heading_deg[i] - b.series.heading_deg[i]));
  EXPECT_LT(worst, 1e-5) << "max heading difference [deg]";
  EXPECT_EQ(a.stats.switch_times_s, b.stats.switch_times_s);
}

TEST(ClosedLoop, ZigzagStartsWithHelmToStarboardFromRest) {
  Ship s = first_order(0.05, 30);
  Hysteresis law(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 300;
  o.heading0_deg = 120;
  auto res = run_law(s, law, o);
  const auto& ts = res.series;
  EXPECT_EQ(ts.size(), 3001u);
  EXPECT_DOUBLE_EQ(ts.t_s[0], 0.0);
  EXPECT_DOUBLE_EQ(ts.rudder_cmd_deg[0], 10.0);
  EXPECT_DOUBLE_EQ(ts.rudder_deg[0], 0.0);
  EXPECT_DOUBLE_EQ(ts.heading_deg[0], 120.0);
  EXPECT_NEAR(ts.rudder_deg[10], 2.32, 1e-9);  // put over at the gear's rate
  EXPECT_GT(ts.heading_deg[300], 120.0);       // positive rudder turns the heading positive
  EXPECT_NEAR(ts.t_s[1234], 123.4, 1e-9);
  ASSERT_GE(res.stats.switch_times_s.size(), 2u);
  // each switch happens at the first tick where the error reached +-psi*
  const size_t k = std::lround(res.stats.switch_times_s[0] / 0.1);
  EXPECT_GE(ts.heading_deg[k] - 120.0, 10.0);
  EXPECT_LT(ts.heading_deg[k - 1] - 120.0, 10.0);
  EXPECT_DOUBLE_EQ(ts.rudder_cmd_deg[k], -10.0);
}

TEST(ClosedLoop, IsDeterministic) {
  Ship s = ship_from_args("nomoto2+cubic_yaw", {"K=0.09", "T1=45", "T2=6", "T3=10", "cubic_yaw.p=200"});
  Hysteresis a(10 * kRad, 10 * kRad), b(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 600;
  auto r1 = run_law(s, a, o), r2 = run_law(s, b, o);
  EXPECT_EQ(r1.series.heading_deg, r2.series.heading_deg);
  EXPECT_EQ(r1.series.yaw_rate_degps, r2.series.yaw_rate_degps);
}

TEST(ClosedLoop, AgreesWithAnIndependentRk4) {
  // Second implementation: fixed-step RK4 (h = 5 ms, split at the gear's kinks) in
  // the original variables with delta' from the gear. Same ticks, same law:
  // heading within 1e-5 deg (measured: 2.6e-7 deg at rtol 1e-8).
  Ship s = ship_from_args("nomoto2+cubic_yaw+rudder_bias",
                          {"K=0.09", "T1=45", "T2=6", "T3=10", "cubic_yaw.p=200", "rudder_bias.bias_deg=0.5"});
  Hysteresis a(10 * kRad, 10 * kRad), b(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 1200;
  auto res = run_law(s, a, o);
  auto ref = test::rk4_zigzag_heading({0.09, 45, 6, 10, 200, 0.5 * kRad, true}, s.gear, b, 0.1, 1200, 20);
  ASSERT_EQ(ref.size(), res.series.size());
  double worst = 0;
  for (size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] * kDeg - res.series.heading_deg[i]));
  EXPECT_LT(worst, 1e-5) << "max heading difference CVODE vs RK4 [deg]";
}

TEST(ClosedLoop, ContinuousSwitchingFindsTheExactCrossing) {
  Ship s = first_order(0.05, 30);
  Hysteresis a(10 * kRad, 10 * kRad), b(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 400;
  auto sampled = run_law(s, a, o);
  o.switching = Switching::kContinuous;
  auto cont = run_law(s, b, o);
  ASSERT_GE(cont.stats.switch_times_s.size(), 3u);
  // The first crossing: continuous time lies within the tick before the sampled switch.
  const double tc = cont.stats.switch_times_s[0], ts = sampled.stats.switch_times_s[0];
  EXPECT_LE(tc, ts);
  EXPECT_GT(tc, ts - 0.1);
  EXPECT_NE(std::fmod(tc, 0.1), 0.0);  // not on a tick
  // At the crossing the heading is exactly psi*: check by a first-order analytic
  // ramp-step response (the rudder ramps 0 -> 10 deg then holds until tc).
  const double K = 0.05, T = 30.0, rate = 2.32 * kRad, d0 = 10 * kRad, t1 = d0 / rate;
  const double A = K * rate;  // ramp slope of r's forcing
  auto psi_ramp = [&](double t) {  // response to K * rate * t ramp, from rest
    return A * (t * t / 2 - T * t + T * T * (1 - std::exp(-t / T)));
  };
  const double psi_tc = psi_ramp(tc) - psi_ramp(tc - t1);  // ramp minus delayed ramp = ramp-step
  EXPECT_NEAR(psi_tc * kDeg, 10.0, 1e-6);
}

TEST(ClosedLoop, PhaseLeadFilterRunsInBothModes) {
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30"});
  Hysteresis a(10 * kRad, 5 * kRad, 0.5, 10.0), b(10 * kRad, 5 * kRad, 0.5, 10.0);
  LoopOptions o;
  o.duration_s = 600;
  auto r1 = run_law(s, a, o);
  o.switching = Switching::kContinuous;
  auto r2 = run_law(s, b, o);
  ASSERT_GE(r1.stats.switch_times_s.size(), 3u);
  ASSERT_GE(r2.stats.switch_times_s.size(), 3u);
  for (size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(r1.stats.switch_times_s[i], r2.stats.switch_times_s[i], 0.5) << i;
}

TEST(ClosedLoop, PidCourseChangeSettlesWithinLimits) {
  Ship s = load_ship(test::ship_path("nomoto_freighter.toml"));
  Pid pid(1.5, 0.002, 30.0);
  LoopOptions o;
  o.duration_s = 900;
  o.setpoint_deg = 20.0;
  auto res = run_law(s, pid, o);
  const auto& ts = res.series;
  for (size_t i = 0; i < ts.size(); ++i) ASSERT_LE(std::abs(ts.rudder_deg[i]), 35.0 + 1e-9);
  for (size_t i = 6000; i < ts.size(); ++i) EXPECT_NEAR(ts.heading_deg[i], 20.0, 0.5) << ts.t_s[i];
}

TEST(ClosedLoop, HeadingErrorWrapsAcrossNorth) {
  Ship s = first_order(0.05, 30);
  Pid pid(1.0, 0.0, 20.0);
  LoopOptions o;
  o.duration_s = 600;
  o.heading0_deg = 350.0;
  o.setpoint_deg = 10.0;  // 20 deg to starboard, not 340 to port
  auto res = run_law(s, pid, o);
  EXPECT_NEAR(res.series.heading_deg.back(), 370.0, 0.5);
}

TEST(ClosedLoop, UncontrolledUnstableShipDivergesWithAClearError) {
  Ship s = ship_from_args("nomoto1", {"K=-0.02", "T=-20", "allow_unstable=true"});
  StepProgramme step(5 * kRad, 5.0 / 2.32);
  LoopOptions o;
  o.duration_s = 3000;
  try {
    run_programme(s, step, o);
    FAIL() << "no divergence reported";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("diverged"), std::string::npos) << e.what();
    EXPECT_GT(e.time(), 10.0);
  }
}

TEST(ClosedLoop, SensorDelayShiftsTheMeasurement) {
  Ship plain = first_order(0.05, 30);
  Ship delayed = ship_from_args("nomoto1+sensor_delay", {"K=0.05", "T=30", "sensor_delay.delay_s=2.0"});
  SineProgramme sine(5 * kRad, 60.0);
  LoopOptions o;
  o.duration_s = 200;
  auto a = run_programme(plain, sine, o), b = run_programme(delayed, sine, o);
  for (size_t i = 20; i < a.series.size(); ++i) {
    EXPECT_NEAR(b.series.heading_deg[i], a.series.heading_deg[i - 20], 1e-5);
    EXPECT_NEAR(b.series.yaw_rate_degps[i], a.series.yaw_rate_degps[i - 20], 1e-5);
  }
}

TEST(ClosedLoop, ProgrammeBeyondTheGearIsAnError) {
  Ship s = first_order(0.05, 30);
  SineProgramme fast(10 * kRad, 10.0);  // peak rate 6.3 deg/s > 2.32
  EXPECT_THROW(run_programme(s, fast, LoopOptions{}), std::invalid_argument);
  SineProgramme big(40 * kRad, 600.0);
  EXPECT_THROW(run_programme(s, big, LoopOptions{}), std::invalid_argument);
}

TEST(ClosedLoop, RateLimitEffectSetsTheGearRate) {
  Ship s = ship_from_args("nomoto1+rudder_rate_limit", {"K=0.05", "T=30", "rudder_rate_limit.rate_degps=1.0"});
  Hysteresis law(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 20;
  auto res = run_law(s, law, o);
  EXPECT_NEAR(res.series.rudder_deg[50], 5.0, 1e-9);
}

TEST(ClosedLoop, RudderBiasTurnsTheShipWithMidshipsHelm) {
  Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=1.0"});
  StepProgramme zero(0.0, 0.0);
  LoopOptions o;
  o.duration_s = 300;
  auto res = run_programme(s, zero, o);
  EXPECT_NEAR(res.series.yaw_rate_degps.back(), 0.05 * 1.0 * (1 - std::exp(-10.0)), 1e-6);
}

TEST(ShipSim, AKinkWithinRoundoffOfTheCurrentTimeIsNoCvodeError) {
  // Found by `nomoto stability`: Fujino's unstable ship (gear rate 1000 deg/s)
  // under a dead band, 3.134... deg off course. A small command reached by
  // the fast gear puts the rudder's next kink within roundoff of the tick
  // time, and CVODE refused the step ("tout too close to t0", flag -27, at
  // t = 6319.8 s). A kink that close is now taken as reached.
  Ship s = load_ship(test::ship_path("fujino_table2_unstable.toml"));
  auto law = LawSpec{"deadband", {{"band", 1.0}, {"gain", 1.0}}}.make();
  LoopOptions o;
  o.duration_s = 6400;
  o.heading0_deg = 3.1341203412192797;
  o.setpoint_deg = 0.0;
  LoopResult r;
  ASSERT_NO_THROW(r = run_law(s, *law, o));
  EXPECT_EQ(r.series.size(), 64001u);
}

namespace {
/// psi' = r, r' = (K u(t) - r) / T with u a sine: parameters p = {K, T}
/// (CVODES perturbs them for the sensitivities' difference quotients).
struct Yaw final : OdeSystem {
  double p[2] = {0.05, 20.0};
  int rhs(double t, const double* y, double* ydot) override {
    ydot[0] = y[1];
    ydot[1] = (p[0] * std::sin(0.3 * t) - y[1]) / p[1];
    return 0;
  }
};

struct Outputs {
  std::vector<double> y, s;  ///< per output: psi, r; then the 2 x 2 sensitivities
};

Outputs outputs(bool on_step, long max_steps = 50000) {
  Yaw ode;
  IntegratorOptions io;
  io.method = IntegratorOptions::Method::kBdf;
  io.rtol = 1e-6;
  io.atol = 1e-10;
  io.max_steps = max_steps;
  io.sensitivity_error_control = false;
  Integrator integ(ode, 2, io);
  integ.enable_sensitivities(2, ode.p, {0.05, 20.0}, {0, 1});
  const double y0[2] = {0.0, 0.0};
  integ.reinit(0.0, y0);
  integ.set_initial_sensitivities({0, 0, 0, 0});
  integ.set_stop_time(1e6);
  Outputs out;
  std::vector<double> y(2), s;
  for (int i = 1; i <= 3000; ++i) {  // 0.1 s samples: many to each of the solver's steps
    double t = 0;
    if (on_step) integ.advance_on_step(0.1 * i, y.data(), &t), integ.sensitivities_on_step(&s);
    else integ.advance(0.1 * i, y.data(), &t), integ.sensitivities(&s);
    out.y.insert(out.y.end(), y.begin(), y.end());
    out.s.insert(out.s.end(), s.begin(), s.end());
  }
  return out;
}
}  // namespace

TEST(Integrator, OutputsOnTheStepAgreeWithTheSolversOwnInterpolant) {
  // The fit's outputs (a recording's samples, many to a step) come from the
  // cubic Hermite interpolant on each step; CVODES's own interpolant is of
  // the method's order. Both approximate the same solution within the
  // tolerance: the heading to 1e-7 rad of its 0.1 rad swing, the
  // sensitivities to 1e-5 of their scale.
  const Outputs a = outputs(false), b = outputs(true);
  double dy = 0, ymax = 0, ds = 0, smax = 0;
  for (size_t i = 0; i < a.y.size(); ++i) dy = std::max(dy, std::abs(a.y[i] - b.y[i])), ymax = std::max(ymax, std::abs(a.y[i]));
  for (size_t i = 0; i < a.s.size(); ++i) ds = std::max(ds, std::abs(a.s[i] - b.s[i])), smax = std::max(smax, std::abs(a.s[i]));
  EXPECT_GT(ymax, 0.05);
  EXPECT_LT(dy, 1e-6 * ymax) << dy;
  EXPECT_LT(ds, 1e-5 * smax) << ds << " of " << smax;
}

TEST(Integrator, OutputsOnTheStepStopAtTheStepLimitLikeCvNormal) {
  // CV_ONE_STEP has no per-call limit of its own: the loop keeps CV_NORMAL's
  // (CV_TOO_MUCH_WORK), so a simulation that creeps fails instead of hanging.
  EXPECT_THROW(outputs(true, 3), SolverError);
  EXPECT_THROW(outputs(false, 3), SolverError);
}

TEST(ClosedLoop, APidHourOnArkodesExplicitRungeKuttaAgreesWithAnIndependentRk4) {
  // The PID commands at every tick: some 72,000 rudder kinks an hour. The
  // closed loop takes ARKODE's explicit Runge-Kutta for it (closed_loop_method):
  // a one-step method needs no restart at a kink (CVODES restarted 71,911
  // times). Heading within 1e-6 deg of the RK4 reference over the hour
  // (measured: 6.4e-8 deg; CVODES Adams 1.2e-5), two steps a tick.
  Ship s = ship_from_args("nomoto2+cubic_yaw", {"K=0.09", "T1=45", "T2=6", "T3=10", "cubic_yaw.p=200"});
  const LawSpec pid{"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}};
  auto law = pid.make(), ref_law = pid.make();
  LoopOptions o;
  o.duration_s = 3600;
  o.heading0_deg = -20;
  o.setpoint_deg = 0;
  const LoopResult res = run_law(s, *law, o);
  EXPECT_EQ(res.stats.integrator, "ARKODE ERK Bogacki-Shampine 3(2)");
  EXPECT_EQ(res.stats.reinits, 1);  // the start only
  EXPECT_LE(res.stats.steps, 2 * res.stats.ticks);
  const auto ref = test::rk4_zigzag_heading({0.09, 45, 6, 10, 200, 0.0, true}, s.gear, *ref_law, 0.1, 3600, 20, -20 * kRad);
  ASSERT_EQ(ref.size(), res.series.size());
  double worst = 0;
  for (size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] * kDeg - res.series.heading_deg[i]));
  EXPECT_LT(worst, 1e-6) << "max heading difference ERK vs RK4 [deg]";
  // the same hour on CVODES, asked for: the same answer within its own error
  LoopOptions oc = o;
  oc.integrator.method = IntegratorOptions::Method::kAdams;
  auto law2 = pid.make();
  const LoopResult cv = run_law(s, *law2, oc);
  EXPECT_EQ(cv.stats.integrator, "CVODES Adams");
  EXPECT_NEAR(cv.series.heading_deg.back(), res.series.heading_deg.back(), 1e-4);
}

TEST(ClosedLoop, TheIntegratorIsChosenByTheLawAndTheSea) {
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30", "speed_mps=8"});
  LoopOptions o;
  o.duration_s = 100;
  Hysteresis relay(10 * kRad, 10 * kRad);
  EXPECT_EQ(run_law(s, relay, o).stats.integrator, "CVODES Adams");  // few kinks: Adams
  auto pid = LawSpec{"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}}.make();
  o.setpoint_deg = 10;
  EXPECT_EQ(run_law(s, *pid, o).stats.integrator, "ARKODE ERK Bogacki-Shampine 3(2)");
  s.sea.wave_rms_deg = 2;  // a seaway's higher frequencies: the order-5 table
  EXPECT_EQ(run_law(s, *pid, o).stats.integrator, "ARKODE ERK Dormand-Prince 5(4)");
  EXPECT_THROW(parse_method("rk45"), std::invalid_argument);
  EXPECT_EQ(parse_method("erk"), IntegratorOptions::Method::kErk);
}

TEST(ClosedLoop, APidHourInWavesTakesTwoStepsATick) {
  // The sea is a sum of sinusoids (smooth): no kink between the ticks. On
  // the old sea (a Gauss-Markov path interpolated linearly every 0.05 s),
  // the integrator took 545,000-805,000 steps for this hour.
  Ship s = ship_from_args("nomoto2+cubic_yaw", {"K=0.09", "T1=45", "T2=6", "T3=10", "cubic_yaw.p=200"});
  s.sea.wave_rms_deg = 5, s.sea.wave_omega_radps = 0.6, s.sea.wave_zeta = 0.1;
  auto law = LawSpec{"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}}.make();
  LoopOptions o;
  o.duration_s = 3600;
  o.heading0_deg = -20;
  o.setpoint_deg = 0;
  const LoopResult res = run_law(s, *law, o);
  EXPECT_LE(res.stats.steps, 2 * res.stats.ticks);
  std::printf("an hour in waves: %ld steps, %ld ticks (%s)\n", res.stats.steps, res.stats.ticks, res.stats.integrator.c_str());
}

TEST(ShipSimulator, ItsIntegratorIsChosenForTheShipsSeaWhenItIsMade) {
  // The explicit method's order follows the ship's own seaway. It was chosen
  // when the disturbance was set, after the ship process had printed the
  // integrator: "Bogacki-Shampine 3(2)" on its start line for a run it then
  // integrated with Dormand-Prince 5(4).
  Ship s = ship_from_args("nomoto1", {"K=0.05", "T=30", "speed_mps=8"});
  IntegratorOptions io;
  io.method = IntegratorOptions::Method::kErk;
  EXPECT_EQ(ShipSimulator(s, io).integrator_name(), "ARKODE ERK Bogacki-Shampine 3(2)");
  s.sea.wave_rms_deg = 2;
  EXPECT_EQ(ShipSimulator(s, io).integrator_name(), "ARKODE ERK Dormand-Prince 5(4)");
}
