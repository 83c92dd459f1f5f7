// A heading sensor and a yaw-rate sensor that disagree (label `hidden`): a
// compass that drifts, a gyro with a bias or a wrong scale. No effect of the
// ship makes the two disagree, so the diagnosis says so as a sensor finding
// and never leaves "nothing unexplained" behind a rudder bias that stood in
// for it. Clean campaigns in noise raise none (20 seeds, two gyro noises).
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/report/diagnosis_report.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/pilot/programme.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

std::vector<TimeSeries> campaign(const Ship& ship, unsigned seed, double yaw_noise = 0.02) {
  std::mt19937 gen(seed);
  std::vector<TimeSeries> out;
  for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}, {15.0, 5.0}}) {
    Hysteresis law(d * kRad, p * kRad);
    LoopOptions o;
    o.duration_s = 500;
    TimeSeries ts = run_law(ship, law, o).series;
    add_instrument_noise(ts, {0.05, yaw_noise, false}, gen);
    ts.source = "zz" + std::to_string(static_cast<int>(d)) + "_" + std::to_string(static_cast<int>(p)) + ".csv";
    out.push_back(ts);
  }
  StepProgramme step(25 * kRad, 25 / ship.gear.rate_degps);
  LoopOptions o;
  o.duration_s = 400;
  TimeSeries turn = run_programme(ship, step, o).series;
  add_instrument_noise(turn, {0.05, yaw_noise, false}, gen);
  turn.source = "turn25.csv";
  out.push_back(turn);
  return out;
}

int sensor_findings(const std::vector<TimeSeries>& files) {
  Diagnosis D;
  D.noise_deg = 0.05;
  find_sensor_drift(files, &D);
  int n = 0;
  for (const auto& u : D.unexplained) n += u.kind == FindingKind::kSensorDrift;
  return n;
}

std::vector<Ship> ships() {
  return {ship_from_args("nomoto1", {"K=0.06", "T=35"}), ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"}),
          ship_from_args("nomoto1+cubic_yaw", {"K=-0.05", "T=-40", "cubic_yaw.p=-82000", "allow_unstable=true"})};
}

}  // namespace

TEST(HiddenSensor, ACompassDriftAGyroBiasAndAGyroScaleAreEachFoundInEveryFile) {
  unsigned seed = 1;
  for (const auto& s : ships()) {
    for (double drift : {0.004, -0.01}) {
      auto files = campaign(s, seed++);
      for (auto& f : files)
        for (size_t i = 0; i < f.size(); ++i) f.heading_deg[i] += drift * f.t_s[i];
      EXPECT_EQ(sensor_findings(files), 4) << "compass drift " << drift;
    }
    for (double bias : {0.03, -0.05}) {
      auto files = campaign(s, seed++);
      for (auto& f : files)
        for (auto& r : f.yaw_rate_degps) r += bias;
      EXPECT_EQ(sensor_findings(files), 4) << "gyro bias " << bias;
    }
    auto files = campaign(s, seed++);
    for (auto& f : files)
      for (auto& r : f.yaw_rate_degps) r *= 1.03;
    EXPECT_GE(sensor_findings(files), 1) << "gyro scale";  // (the turn; the zigzags' heading range is small)
  }
}

TEST(HiddenSensor, CleanCampaignsRaiseNoSensorFinding) {
  int raised = 0;
  // (a noisier gyro too: its integrated noise is a random walk of 0.05 deg/s
  // x sqrt(500 s x 0.1 s) = 0.35 deg, whose fitted trend must not pass for a drift)
  for (unsigned seed = 100; seed < 120; ++seed)
    for (const auto& s : ships())
      for (double yaw_noise : {0.02, 0.05}) raised += sensor_findings(campaign(s, seed, yaw_noise));
  EXPECT_EQ(raised, 0);
}

TEST(HiddenSensor, TheDiagnosisOfADriftingCompassIsNeverNothingUnexplained) {
  auto files = campaign(ship_from_args("nomoto1", {"K=0.06", "T=35"}), 7);
  for (auto& f : files)
    for (size_t i = 0; i < f.size(); ++i) f.heading_deg[i] += 0.004 * f.t_s[i];
  const Diagnosis d = diagnose(files);
  bool said = false;
  for (const auto& u : d.unexplained)
    said = said || (u.kind == FindingKind::kSensorDrift && u.hint.find("compass") != std::string::npos);
  EXPECT_TRUE(said) << summary_text(d, NAN, NAN);
}
