// The output-error fit recovers the parameters of every base model and effect
// from simulated noisy manoeuvres (seeded), within 3 standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "nomoto/ident/fit.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

/// 10/10 and 20/20 zigzags of `ship`, with white measurement noise on heading
/// (0.05 deg) and yaw rate (0.02 deg/s); the rudder is recorded exactly, or only
/// the command when `commands_only`.
std::vector<TimeSeries> campaign(const Ship& ship, unsigned seed, bool commands_only = false, double heading0 = 30) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n_psi(0.0, 0.05), n_r(0.0, 0.02);
  std::vector<TimeSeries> out;
  for (double d : {10.0, 20.0}) {
    Hysteresis law(d * kRad, d * kRad);
    LoopOptions o;
    o.duration_s = 400;
    o.heading0_deg = heading0;
    TimeSeries ts = run_law(ship, law, o).series;
    for (size_t i = 0; i < ts.size(); ++i) {
      ts.heading_deg[i] += n_psi(gen);
      ts.yaw_rate_degps[i] += n_r(gen);
    }
    if (commands_only) ts.rudder_deg.clear();
    ts.source = "zz" + std::to_string(static_cast<int>(d));
    out.push_back(ts);
  }
  return out;
}

/// Recovered: each estimate within 3 of its standard errors of the truth
/// (the error is honest), and within `rel` of the truth with a standard
/// error below `rel` of it (so that an inflated standard error cannot
/// loosen the test: it used to allow 3 se, whatever se was). `rel` is 2 %:
/// on these campaigns (0.05 deg of heading noise) every parameter comes out
/// within 0.5 % with errors under 1 %.
void expect_recovered(const FitResult& r, const Ship& truth, double rel = 0.02) {
  ASSERT_TRUE(r.converged) << r.report();
  const auto names = truth.model.param_names();
  for (size_t i = 0; i < names.size(); ++i) {
    const double est = r.param(names[i]), se = r.stderr_[i], tol = rel * std::abs(truth.params[i]);
    EXPECT_GT(se, 0.0) << names[i];
    EXPECT_NEAR(est, truth.params[i], 3.0 * se) << names[i] << " = " << est << " +- " << se << " (truth "
                                                 << truth.params[i] << ")\n"
                                                 << r.report();
    EXPECT_NEAR(est, truth.params[i], tol) << names[i] << " = " << est << " (truth " << truth.params[i] << ")";
    EXPECT_LT(se, tol) << names[i] << ": standard error " << se << " of " << est;
  }
  EXPECT_LT(r.rms_heading_deg, 0.06) << r.report();  // at the noise level
}

}  // namespace

TEST(Fit, Nomoto1) {
  Ship s = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  expect_recovered(fit_model(campaign(s, 1), "nomoto1"), s);
}

TEST(Fit, Nomoto2) {
  Ship s = ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"});
  expect_recovered(fit_model(campaign(s, 2), "nomoto2"), s);
}

TEST(Fit, RudderBias) {
  Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=0.7"});
  expect_recovered(fit_model(campaign(s, 3), "nomoto1+rudder_bias"), s);
}

TEST(Fit, CubicYaw) {
  Ship s = ship_from_args("nomoto1+cubic_yaw", {"K=0.08", "T=15", "cubic_yaw.p=1500"});
  expect_recovered(fit_model(campaign(s, 4), "nomoto1+cubic_yaw"), s);
}

// A course-unstable ship with a spiral loop (K, T, p all negative), from the
// data's own start: the Norrbin regression decides the sign, the fit runs in
// Norrbin's coordinates and single shooting stands. Before: the fit from the
// linear regression's stable start ran to T -> 7e5 s and fell to multiple
// shooting (K 887, p 9e8).
TEST(Fit, ACourseUnstableShipWithASpiralLoopFromTheDatasOwnStart) {
  Ship s = ship_from_args("nomoto1+cubic_yaw", {"K=-0.05", "T=-40", "cubic_yaw.p=-82000", "allow_unstable=true"});
  const FitResult r = fit_model(campaign(s, 9), "nomoto1+cubic_yaw");
  EXPECT_EQ(r.shooting, Shooting::kSingle) << r.report();
  EXPECT_TRUE(r.norrbin);
  expect_recovered(r, s);
  const NorrbinForm n = norrbin_form(r);
  ASSERT_TRUE(n.valid);
  EXPECT_EQ(n.n1, -1.0);
  EXPECT_NEAR(n.T_s, 40.0, 1.0);
  EXPECT_NEAR(n.loop_yaw_rate_degps, 180.0 / M_PI / std::sqrt(82000.0), 0.005);
}

// Multiple shooting with continuity: the same unstable ship fitted from a
// stable start (T = +200 s, the side a stable parent's estimate is on).
// Single shooting from there sticks on the stable side (a whole run drifts
// off); the segments, each with its own estimated state and joined by
// penalties, reach the unstable ship, and its whole run is at the noise.
TEST(Fit, ContinuityShootingCrossesToTheUnstableShipFromAStableStart) {
  Ship s = ship_from_args("nomoto1+cubic_yaw", {"K=-0.05", "T=-40", "cubic_yaw.p=-82000", "allow_unstable=true"});
  FitOptions o;
  o.start = {{"nomoto1.K", 0.02}, {"nomoto1.T", 200.0}, {"cubic_yaw.p", 1000.0}};
  o.shooting = Shooting::kSingle;
  const auto files = campaign(s, 9);
  const FitResult single = fit_model(files, "nomoto1+cubic_yaw", o);
  EXPECT_GT(single.sim_rms_heading_deg, 0.5) << single.report();  // stuck: what continuity is for
  o.shooting = Shooting::kContinuity;
  const FitResult r = fit_model(files, "nomoto1+cubic_yaw", o);
  EXPECT_EQ(r.shooting, Shooting::kContinuity);
  ASSERT_TRUE(r.converged) << r.report();
  EXPECT_NEAR(r.param("nomoto1.K"), -0.05, 0.001) << r.report();
  EXPECT_NEAR(r.param("nomoto1.T"), -40.0, 1.0) << r.report();
  EXPECT_NEAR(r.param("cubic_yaw.p"), -82000.0, 1500.0) << r.report();
  EXPECT_LT(r.sim_rms_heading_deg, 0.06) << r.report();
  // the criterion and the whole run side by side: both at the noise
  EXPECT_LT(r.rms_heading_deg, 0.06) << r.report();
}

TEST(Fit, AKnownSeawayInTheRecordingDrivesTheModelAsItDroveTheShip) {
  // Zigzags of the Fig. 2 freighter in waves (3 deg RMS at 0.5 rad/s) and
  // gusts (1 deg): the run writes the seaway's equivalent rudder angle
  // (disturbance_deg), and the fit adds it to the rudder as the ship's
  // equation did: the parameters come back within 3 standard errors, the
  // error near the noise level. Without it the seaway is unexplained input: the fit is far off.
  Ship s = ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10", "sea.rms_deg=3", "sea.omega=0.5",
                                      "wind.gust_rms_deg=1"});
  Ship truth = s;
  truth.sea = SeaState{};
  std::vector<TimeSeries> runs;
  for (uint64_t seed : {1, 2}) {
    s.sea.seed = seed;
    s.sea.heading_noise_deg = 0.05, s.sea.yaw_rate_noise_degps = 0.02;
    Hysteresis law(10 * kRad, 10 * kRad);
    LoopOptions o;
    o.duration_s = 600;
    runs.push_back(run_law(s, law, o).series);
    runs.back().source = "sea" + std::to_string(seed);
  }
  ASSERT_TRUE(runs[0].has_disturbance());
  const FitResult r = fit_model(runs, "nomoto2");
  ASSERT_TRUE(r.converged) << r.report();
  for (const char* p : {"nomoto2.K", "nomoto2.T1", "nomoto2.T2", "nomoto2.T3"}) {
    const double est = r.param(p), se = r.stderr_[*truth.model.find_param(p)];
    EXPECT_NEAR(est, truth.params[*truth.model.find_param(p)], 3 * se) << p << "\n" << r.report();
  }
  // the noise (0.05 deg) and the seaway as the 10 Hz samples give it (the
  // ship felt it on a 0.05 s grid)
  EXPECT_LT(r.rms_heading_deg, 0.07) << r.report();
  FitOptions blind;
  blind.known_disturbance = false;
  blind.max_iterations = 10;
  blind.shooting = Shooting::kSingle;
  const FitResult b = fit_model(runs, "nomoto2", blind);
  EXPECT_GT(b.rms_heading_deg, 3 * 0.05) << b.report();
}

TEST(Fit, SensorDelay) {
  Ship s = ship_from_args("nomoto1+sensor_delay", {"K=0.05", "T=20", "sensor_delay.delay_s=1.5"});
  expect_recovered(fit_model(campaign(s, 5), "nomoto1+sensor_delay"), s);
}

TEST(Fit, RudderRateLimitFromCommandsOnly) {
  // only rudder_cmd_deg recorded: the fitted gear (rate limit, 0.1 s linear
  // region) must find the ship's 1.5 deg/s gear
  Ship s = ship_from_args("nomoto1+rudder_rate_limit", {"K=0.05", "T=30", "rudder_rate_limit.rate_degps=1.5"});
  const FitResult r = fit_model(campaign(s, 6, true), "nomoto1+rudder_rate_limit");
  ASSERT_TRUE(r.converged) << r.report();
  EXPECT_NEAR(r.param("rudder_rate_limit.rate_degps"), 1.5, 0.05) << r.report();
  EXPECT_NEAR(r.param("nomoto1.K"), 0.05, 0.002) << r.report();
  EXPECT_NEAR(r.param("nomoto1.T"), 30.0, 1.0) << r.report();
}

TEST(Fit, TheFittedGearStartsAtRestWhenTheRecordStartsWithANewOrder) {
  // Another simulator's command-only campaign (rate 1.5 deg/s, K 0.05, T 30,
  // heading noise 0.05 deg): each record starts on a straight course with the
  // command already at its new angle and the rudder still amidships. A gear
  // that starts at the command (as the fit's did) leaves 0.19 deg RMS; one
  // that starts where it holds the initial yaw rate reaches the noise.
  std::vector<TimeSeries> files;
  for (const char* f : {"d03_zz10.csv", "d03_zz20.csv", "d03_mz5_1.csv", "d03_turn35.csv"})
    files.push_back(read_csv(nomoto::test::data_path(std::string("hidden_other_simulator/") + f)));
  ASSERT_FALSE(files[0].has_rudder());
  const FitResult r = fit_model(files, "nomoto1+rudder_rate_limit");
  ASSERT_TRUE(r.converged) << r.report();
  EXPECT_LT(r.sim_rms_heading_deg, 0.07) << r.report();
  EXPECT_NEAR(r.param("rudder_rate_limit.rate_degps"), 1.5, 0.02) << r.report();
  EXPECT_NEAR(r.param("nomoto1.T"), 30.0, 0.3) << r.report();
}

TEST(Fit, ValidationWithFixedParametersEstimatesOnlyTheInitialState) {
  Ship s = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  auto files = campaign(s, 7);
  const FitResult v = evaluate_model({files[1]}, "nomoto1", s.params);
  EXPECT_EQ(v.param("nomoto1.K"), 0.06);
  EXPECT_TRUE(v.fixed[0] && v.fixed[1]);
  EXPECT_LT(v.rms_heading_deg, 0.06) << v.report();
}

TEST(Fit, UnusableInputIsAClearError) {
  TimeSeries ts;
  ts.source = "empty.csv";
  ts.t_s = {0, 1, 2};
  ts.heading_deg = {0, 0, 0};
  EXPECT_THROW(fit_model({ts}, "nomoto1"), std::invalid_argument);
  EXPECT_THROW(fit_model({}, "nomoto1"), std::invalid_argument);
}

TEST(Fit, UnwrapsCompassHeading) {
  const auto u = unwrap_deg({358.0, 359.5, 0.5, 2.0, 1.0, 359.0});
  EXPECT_DOUBLE_EQ(u[2], 360.5);
  EXPECT_DOUBLE_EQ(u[5], 359.0);
}

TEST(Fit, SpeedDependence) {
  // A first-order ship whose indices scale with speed (K ~ U/U0, T ~ U0/U),
  // losing speed from 8 to 6 m/s under sinusoidal steering, integrated by an
  // independent fixed-step RK4 (1 ms). The fit of nomoto1+speed_dependence,
  // fed the speed_mps column, recovers K and T at the approach speed U0 (the
  // first 10 s) within 3 standard errors; nomoto1 alone cannot (its error is
  // far above the noise).
  const double K0 = 0.06, T0 = 25.0, dt = 0.1, h = 0.001;
  std::mt19937 gen(8);
  std::normal_distribution<double> n_psi(0.0, 0.05), n_r(0.0, 0.02);
  TimeSeries ts;
  ts.source = "speed_loss";
  double psi = 0, r = 0;
  auto U = [](double t) { return t < 10 ? 8.0 : 8.0 - 2.0 * (1 - std::exp(-(t - 10) / 100.0)); };
  auto delta = [](double t) { return 10 * kRad * std::sin(2 * M_PI * t / 60.0); };
  auto f = [&](double t, double rr) {
    const double k = U(t) / 8.0;
    return (K0 * k * delta(t) - rr) / (T0 / k);
  };
  for (int i = 0; i <= 4000; ++i) {
    const double t = i * dt;
    ts.t_s.push_back(t);
    ts.heading_deg.push_back(psi / kRad + n_psi(gen));
    ts.yaw_rate_degps.push_back(r / kRad + n_r(gen));
    ts.rudder_deg.push_back(delta(t) / kRad);
    ts.speed_mps.push_back(U(t));
    for (int j = 0; j < 100; ++j) {
      const double s = t + j * h;
      const double k1 = f(s, r), k2 = f(s + h / 2, r + h / 2 * k1), k3 = f(s + h / 2, r + h / 2 * k2),
                   k4 = f(s + h, r + h * k3);
      psi += h * (r + h / 6 * (k1 + k2 + k3));  // exact for psi' = r with r from RK4's stages
      r += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  const FitResult with = fit_model({ts}, "nomoto1+speed_dependence");
  ASSERT_TRUE(with.converged) << with.report();
  EXPECT_NEAR(with.param("nomoto1.K"), K0, 3 * with.stderr_[0]) << with.report();
  EXPECT_NEAR(with.param("nomoto1.T"), T0, 3 * with.stderr_[1]) << with.report();
  EXPECT_LT(with.rms_heading_deg, 0.06);
  const FitResult without = fit_model({ts}, "nomoto1");
  EXPECT_GT(without.rms_heading_deg, 3 * with.rms_heading_deg) << without.report();
  if (::testing::Test::HasFailure() || std::getenv("NOMOTO_VERBOSE")) std::printf("%s%s", with.report().c_str(), without.report().c_str());
}

TEST(Fit, ExactDiscretisationEqualsCvodes) {
  // A model linear in its state is simulated by the exact first-order-hold
  // discretisation with dual-number sensitivities instead of CVODES: the same
  // residuals and estimates as CVODES run tight (rtol 1e-8), on
  // nomoto1+rudder_bias, nomoto2 and nomoto1+sensor_delay (the delayed rudder
  // interpolated between samples, d/dtau its slope), single and multiple
  // shooting, and for evaluate_model.
  for (auto [spec, args] : {std::pair<std::string, std::vector<std::string>>{
                                "nomoto1+rudder_bias", {"K=0.06", "T=25", "rudder_bias.bias_deg=0.7"}},
                            std::pair<std::string, std::vector<std::string>>{
                                "nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"}},
                            std::pair<std::string, std::vector<std::string>>{
                                "nomoto1+sensor_delay", {"K=0.05", "T=20", "sensor_delay.delay_s=1.73"}}}) {
    Ship s = ship_from_args(spec, args);
    const auto files = campaign(s, 7);
    for (Shooting sh : {Shooting::kSingle, Shooting::kMultiple}) {
      // (multiple shooting of a delay: segments restarted from the measured,
      // i.e. delayed, state; CVODES itself does not converge there in 60 iterations)
      if (sh == Shooting::kMultiple && spec == "nomoto1+sensor_delay") continue;
      FitOptions exact, cvodes;
      exact.shooting = cvodes.shooting = sh;
      cvodes.exact_linear = false;
      cvodes.solver_rtol = 1e-8;
      const FitResult a = fit_model(files, spec, exact), b = fit_model(files, spec, cvodes);
      ASSERT_TRUE(a.converged && b.converged) << a.report() << b.report();
      for (size_t i = 0; i < a.params.size(); ++i)
        EXPECT_NEAR(a.params[i], b.params[i], 0.05 * b.stderr_[i] + 1e-9) << spec << " " << a.names[i];
      EXPECT_NEAR(a.rms_heading_deg, b.rms_heading_deg, 1e-3 * b.rms_heading_deg) << spec;
      for (size_t i = 0; i < a.stderr_.size(); ++i)
        EXPECT_NEAR(a.stderr_[i], b.stderr_[i], 0.02 * b.stderr_[i]) << spec << " " << a.names[i];
    }
    // validation with the true parameters: residual RMS of the two paths
    FitOptions exact, cvodes;
    cvodes.exact_linear = false;
    cvodes.solver_rtol = 1e-8;
    const auto va = evaluate_model(files, spec, s.params, exact), vb = evaluate_model(files, spec, s.params, cvodes);
    for (size_t f = 0; f < va.files.size(); ++f)
      EXPECT_NEAR(va.files[f].rms_heading_deg, vb.files[f].rms_heading_deg, 1e-4 * vb.files[f].rms_heading_deg)
          << spec << " file " << f;
  }
}

TEST(Fit, ASegmentLengthOfZeroIsAnErrorNotAHang) {
  Ship s = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  FitOptions o;
  o.shooting = Shooting::kMultiple;
  o.segment_s = 0.0;
  EXPECT_THROW(fit_model(campaign(s, 3), "nomoto1", o), std::invalid_argument);
}

// A heading kept to a fixed resolution (the MARIN files' three significant
// digits: 0.1 deg above 10 deg) has most second differences exactly 0: the
// noise is its quantisation, not none. Before: 0, and the diagnosis called a
// 7 deg residual "inf times the heading noise".
TEST(Fit, TheNoiseOfAQuantisedSignalIsItsQuantisationNotZero) {
  std::vector<double> x;
  for (int i = 0; i < 4000; ++i) x.push_back(std::round((20.0 + 5.0 * std::sin(i * 0.001)) / 0.1) * 0.1);
  const double q = 0.1 / std::sqrt(12.0);
  const double n = noise_level(x);
  EXPECT_GT(n, q / 10.0);
  EXPECT_LT(n, q * 2.0);
}

TEST(Fit, AnalyticSensitivitiesEqualCvodesDifferenceQuotients) {
  // The closed-form sensitivity right-hand sides and Newton Jacobian against
  // CVODES' difference quotients of the whole right-hand side: the same
  // Jacobian of the residuals, so the same standard errors (to the
  // quotients' error; both solved tightly so that the residuals agree), for
  // every branch of the closed forms: first and second order, the cubic in
  // Norrbin's coordinates, a per-file bias, speed-scaled indices with the
  // propeller race, and the fitted gear of a command-only record. Evaluated
  // at the truth without iterating.
  struct Case {
    std::string spec;
    std::vector<std::pair<std::string, double>> truth;
    bool commands_only, speed;
  };
  const std::vector<Case> cases = {
      {"nomoto1+rudder_bias+cubic_yaw",
       {{"nomoto1.K", 0.06}, {"nomoto1.T", 25}, {"rudder_bias.bias_deg", 0.5}, {"cubic_yaw.p", 800}}, false, false},
      {"nomoto2+rudder_bias+cubic_yaw+propeller_race",
       {{"nomoto2.K", 0.06}, {"nomoto2.T1", 25}, {"nomoto2.T2", 3}, {"nomoto2.T3", 5}, {"rudder_bias.bias_deg", 0.5},
        {"cubic_yaw.p", 800}, {"propeller_race.a", 0.3}},
       false, true},
      {"nomoto1+rudder_rate_limit", {{"nomoto1.K", 0.06}, {"nomoto1.T", 25}, {"rudder_rate_limit.rate_degps", 1.5}},
       true, false},
  };
  for (const auto& c : cases) {
    const Model model = Model::parse(c.spec);
    std::vector<double> truth;
    std::vector<std::string> args;
    for (const auto& [n, v] : c.truth) {
      truth.push_back(v);
      // (a base model's parameters by their bare names)
      args.push_back((n.rfind("nomoto", 0) == 0 ? n.substr(n.find('.') + 1) : n) + "=" + std::to_string(v));
    }
    auto files = campaign(c.speed ? ship_from_args("nomoto1", {"K=0.06", "T=25"}) : ship_from_args(c.spec, args), 41,
                          c.commands_only);
    if (c.speed) {  // a speed falling with the yaw rate squared drives the true model
      std::mt19937 gen(42);
      std::normal_distribution<double> n_psi(0.0, 0.05);
      for (auto& ts : files) {
        ts.speed_mps.resize(ts.size());
        for (size_t i = 0; i < ts.size(); ++i) {
          const double q = ts.yaw_rate_degps[i] / 1.5;
          ts.speed_mps[i] = 8.0 * (1.0 - 0.4 * std::min(1.0, q * q));
        }
        FitOptions fo;
        fo.estimate_initial_state = false;
        fo.use_yaw_rate = false;
        ts.yaw_rate_degps.clear();
        const FitResult r = evaluate_model({ts}, c.spec, truth, fo);
        ASSERT_EQ(r.files.size(), 1u);
        ts.heading_deg = r.files[0].model_heading_deg;
        for (auto& h : ts.heading_deg) h += n_psi(gen);
      }
    }
    FitOptions o;
    o.max_iterations = 0;
    o.shooting = Shooting::kSingle;
    o.solver_rtol = 1e-8;
    o.start = c.truth;
    if (!c.speed && c.spec.find("rudder_bias") != std::string::npos) o.per_file = {"rudder_bias.bias_deg"};
    o.sensitivity_error_control = true;  // (both ways to the tolerance, not to the state's steps)
    o.analytic_sensitivities = true;
    const FitResult a = fit_model(files, c.spec, o);
    o.analytic_sensitivities = false;
    const FitResult q = fit_model(files, c.spec, o);
    ASSERT_EQ(a.stderr_.size(), q.stderr_.size()) << c.spec;
    for (size_t i = 0; i < a.stderr_.size(); ++i) {
      if (a.fixed[i]) continue;
      EXPECT_NEAR(a.stderr_[i], q.stderr_[i], 1e-4 * q.stderr_[i]) << c.spec << " " << a.names[i] << "\n" << a.report();
    }
    ASSERT_EQ(a.files.size(), q.files.size());
    for (size_t f = 0; f < a.files.size(); ++f)
      for (size_t k = 0; k < a.files[f].per_file_stderr.size(); ++k)
        EXPECT_NEAR(a.files[f].per_file_stderr[k], q.files[f].per_file_stderr[k], 1e-4 * q.files[f].per_file_stderr[k])
            << c.spec << " per-file " << k;
  }
}
