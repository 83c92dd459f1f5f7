// Periodic lines in the residual decided across the campaign, and reported
// only when they matter (label `hidden`). A line carried where no manoeuvre
// has its period (a turning circle, a zigzag of another period) is a
// disturbance even when it sits on a harmonic of one zigzag; a line carried
// only by the zigzag whose harmonic it is, and absent elsewhere, is the
// manoeuvre's; a line smaller than the heading noise is no finding. The
// residual is the true first-order model's, so the line is all it holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <random>
#include <string>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/pilot/programme.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

struct Campaign {
  std::vector<TimeSeries> files;
  double zigzag_period_s = NAN;  ///< of the first file
};

/// A 10/10 zigzag, a 25 deg turn and a 20/20 zigzag of `ship` (noise 0.05 deg, 0.02 deg/s; seeded).
Campaign campaign(const Ship& ship, unsigned seed) {
  Campaign c;
  std::mt19937 gen(seed);
  for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}}) {
    Hysteresis law(d * kRad, p * kRad);
    LoopOptions o;
    o.duration_s = 600;
    TimeSeries ts = run_law(ship, law, o).series;
    add_instrument_noise(ts, {0.05, 0.02, false}, gen);
    ts.source = "zz" + std::to_string(static_cast<int>(d)) + ".csv";
    if (c.files.empty()) {
      const auto& rev = analyse_zigzag(ts).times.reversals;
      std::vector<double> periods;
      for (size_t k = 1; k + 2 < rev.size(); ++k) periods.push_back(rev[k + 2] - rev[k]);
      std::sort(periods.begin(), periods.end());
      c.zigzag_period_s = periods[periods.size() / 2];
    }
    c.files.push_back(ts);
    if (c.files.size() == 1) {  // the turn second
      StepProgramme step(25 * kRad, 25 / ship.gear.rate_degps);
      LoopOptions ot;
      ot.duration_s = 600;
      TimeSeries turn = run_programme(ship, step, ot).series;
      add_instrument_noise(turn, {0.05, 0.02, false}, gen);
      turn.source = "turn25.csv";
      c.files.push_back(turn);
    }
  }
  return c;
}

/// A yaw oscillation of amplitude A [deg] and period P [s] in the measured heading and yaw rate.
void add_line(TimeSeries& ts, double A, double P, double phase) {
  const double w = 2 * M_PI / P;
  for (size_t i = 0; i < ts.size(); ++i) {
    ts.heading_deg[i] += A * std::sin(w * ts.t_s[i] + phase);
    if (ts.has_yaw_rate()) ts.yaw_rate_degps[i] += A * w * std::cos(w * ts.t_s[i] + phase);
  }
}

Diagnosis residuals_of(const std::vector<TimeSeries>& files, const std::string& spec) {
  Diagnosis D;
  analyse_residuals(files, fit_model(files, spec), &D);
  return D;
}

std::string listing(const Diagnosis& D) {
  std::string s;
  for (const auto& u : D.unexplained)
    s += std::string(to_string(u.kind)) + " P " + std::to_string(u.period_s) + " A " + std::to_string(u.amplitude_deg) +
         ": " + u.hint + "\n";
  return s + "noise " + std::to_string(D.noise_deg) + "\n";
}

const Finding* line_near(const Diagnosis& D, double P) {
  for (const auto& u : D.unexplained)
    if ((u.kind == FindingKind::kPeriodic || u.kind == FindingKind::kManoeuvreHarmonic) &&
        std::abs(u.period_s / P - 1) < 0.03)
      return &u;
  return nullptr;
}

}  // namespace

TEST(HiddenPeriodic, AWaveOnAZigzagsHarmonicThatIsAlsoInTheTurnIsADisturbance) {
  int n = 0;
  for (const auto& [K, T, k] : {std::tuple{0.06, 35.0, 3}, {0.15, 12.0, 2}, {0.09, 25.0, 4}}) {
    const Ship s = ship_from_args("nomoto1", {"K=" + std::to_string(K), "T=" + std::to_string(T)});
    Campaign c = campaign(s, 10 + n);
    const double P = c.zigzag_period_s / k;
    double phase = 0.3;
    for (auto& f : c.files) add_line(f, 0.4, P, phase += 1.1);
    const Diagnosis D = residuals_of(c.files, "nomoto1");
    const Finding* u = line_near(D, P);
    ASSERT_NE(u, nullptr) << "K " << K << " P " << P << "\n" << listing(D);
    EXPECT_EQ(u->kind, FindingKind::kPeriodic) << listing(D);
    EXPECT_EQ(u->hint.find("not waves"), std::string::npos) << u->hint;
    ++n;
  }
}

TEST(HiddenPeriodic, ALineOnlyWhereItIsTheZigzagsHarmonicIsTheManoeuvres) {
  int n = 0;
  for (const auto& [K, T, k] : {std::tuple{0.06, 35.0, 3}, {0.15, 12.0, 2}, {0.09, 25.0, 4}}) {
    const Ship s = ship_from_args("nomoto1", {"K=" + std::to_string(K), "T=" + std::to_string(T)});
    Campaign c = campaign(s, 20 + n);
    const double P = c.zigzag_period_s / k;
    add_line(c.files[0], 0.4, P, 0.5);  // the first zigzag alone
    const Diagnosis D = residuals_of(c.files, "nomoto1");
    const Finding* u = line_near(D, P);
    ASSERT_NE(u, nullptr) << listing(D);
    EXPECT_EQ(u->kind, FindingKind::kManoeuvreHarmonic) << listing(D);
    EXPECT_EQ(u->harmonic, k) << listing(D);
    ++n;
  }
}

TEST(HiddenPeriodic, ALineBelowTheHeadingNoiseIsNoFinding) {
  int n = 0;
  for (const auto& [P, A] : {std::pair{9.0, 0.01}, {14.0, 0.02}, {21.0, 0.03}}) {
    const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=35"});
    Campaign c = campaign(s, 30 + n);
    double phase = 0.0;
    for (auto& f : c.files) add_line(f, A, P, phase += 2.0);
    const Diagnosis D = residuals_of(c.files, "nomoto1");
    EXPECT_EQ(line_near(D, P), nullptr) << "a " << A << " deg line at " << P << " s, noise " << D.noise_deg << "\n"
                                        << listing(D);
    ++n;
  }
  // and one above it is found
  const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=35"});
  Campaign c = campaign(s, 40);
  for (auto& f : c.files) add_line(f, 0.2, 11.0, 1.0);
  const Diagnosis D = residuals_of(c.files, "nomoto1");
  const Finding* u = line_near(D, 11.0);
  ASSERT_NE(u, nullptr) << listing(D);
  EXPECT_EQ(u->kind, FindingKind::kPeriodic) << listing(D);
  EXPECT_NEAR(u->amplitude_deg, 0.2, 0.03) << listing(D);
}
