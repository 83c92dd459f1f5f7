// nomoto compare: a model with fixed parameters judged on recordings it was
// not fitted to, per file and per manoeuvre segment; the model files it reads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "nomoto/ident/compare.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {
TimeSeries noisy_zigzag(const Ship& ship, double delta_deg, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n_psi(0.0, 0.05), n_r(0.0, 0.02);
  Hysteresis law(delta_deg * kRad, delta_deg * kRad);
  LoopOptions o;
  o.duration_s = 400;
  TimeSeries ts = run_law(ship, law, o).series;
  for (size_t i = 0; i < ts.size(); ++i) ts.heading_deg[i] += n_psi(gen), ts.yaw_rate_degps[i] += n_r(gen);
  ts.source = "zz" + std::to_string(static_cast<int>(delta_deg)) + ".csv";
  return ts;
}
std::string scratch_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("nomoto_compare_" + std::to_string(getpid()) + "_" + name))
      .string();
}
}  // namespace

TEST(Compare, TheTrueModelFitsToTheNoiseAndAWrongOneShowsWhere) {
  const Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.06", "T=25", "rudder_bias.bias_deg=0.8"});
  const std::vector<TimeSeries> held = {noisy_zigzag(s, 10, 5), noisy_zigzag(s, 20, 6)};
  const Comparison good = compare_model(held, s.model.spec(), s.params);
  ASSERT_TRUE(good.ok) << good.note;
  ASSERT_EQ(good.files.size(), 2u);
  for (const auto& f : good.files) {
    EXPECT_LT(f.rms_heading_deg, 0.06) << f.file;  // the noise: 0.05 deg
    EXPECT_GT(f.fit_percent, 99.0) << f.file;
    EXPECT_LT(f.max_heading_deg, 0.3) << f.file;
  }
  // the same ship without its bias: the error grows, and grows along the run
  const Comparison bad = compare_model(held, "nomoto1", {0.06, 25.0});
  ASSERT_TRUE(bad.ok);
  EXPECT_GT(bad.rms_heading_deg, 10 * good.rms_heading_deg);
  for (const auto& f : bad.files) EXPECT_LT(f.fit_percent, good.files[0].fit_percent);
  const auto& segs = bad.files[0].segments;
  ASSERT_GE(segs.size(), 3u);
  EXPECT_GT(segs.back().rms_heading_deg, segs.front().rms_heading_deg);
  EXPECT_THROW(compare_model(held, "nomoto1", {0.06}), std::invalid_argument);
}

TEST(Compare, SegmentsFollowTheRudder) {
  const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=25"});
  Hysteresis law(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 400;
  const auto zz = run_law(s, law, o);
  const auto segs = manoeuvre_segments(zz.series);
  EXPECT_EQ(segs.size(), zz.stats.switch_times_s.size() + 1);  // one half-cycle per reversal, plus the first
  for (const auto& e : segs) EXPECT_EQ(e.kind, SegmentKind::kHalfCycle);
  StepProgramme turn(35 * kRad, 35 / 2.32);
  const auto tc = run_programme(s, turn, o).series;
  const auto ts = manoeuvre_segments(tc);
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(ts[0].kind, SegmentKind::kTransient);
  EXPECT_EQ(ts[1].kind, SegmentKind::kSteady);
  // the yaw rate of the ramp-step response (Nomoto sec 1.3) is within 10 % of
  // its final value from t = T ln(10 (T/t1)(e^{t1/T} - 1)) on: 65.5 s here
  const double T = 25.0, t1 = 35 / 2.32;
  EXPECT_NEAR(ts[1].t0_s, T * std::log(10 * (T / t1) * (std::exp(t1 / T) - 1)), 0.2);
}

TEST(Compare, ModelFilesAreFitJsonDiagnosisJsonOrAShip) {
  const Ship s = ship_from_args("nomoto1+rudder_bias", {"K=0.06", "T=25", "rudder_bias.bias_deg=0.8"});
  FitResult r;
  r.model = s.model.spec();
  r.names = s.model.param_names();
  r.params = s.params;
  r.stderr_.assign(3, 0.0);
  const std::string fit = scratch_file("fit.json"), diag = scratch_file("diagnosis.json"), bad = scratch_file("bad.json");
  write_json(to_json(r), fit);
  const auto a = load_fitted_model(fit);
  EXPECT_EQ(a.kind, "fit");
  EXPECT_EQ(a.spec, "nomoto1+rudder_bias");
  EXPECT_EQ(a.params, s.params);
  write_json({{"schema", "nomoto.diagnosis/1"}, {"final", to_json(r)}}, diag);
  const auto b = load_fitted_model(diag);
  EXPECT_EQ(b.kind, "diagnosis");
  EXPECT_EQ(b.params, s.params);
  const auto c = load_fitted_model(nomoto::test::ship_path("nomoto_freighter.toml"));
  EXPECT_EQ(c.kind, "ship");
  EXPECT_EQ(c.spec, "nomoto2");
  nlohmann::json j = to_json(r);
  j["params"].erase("rudder_bias");
  write_json(j, bad);
  try {
    load_fitted_model(bad);
    ADD_FAILURE() << "a model file without its bias parameter was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("params.rudder_bias.bias_deg"), std::string::npos) << e.what();
  }
  write_json({{"schema", "nomoto.other/9"}}, bad);
  EXPECT_THROW(load_fitted_model(bad), std::runtime_error);
  for (const auto& f : {fit, diag, bad}) std::filesystem::remove(f);
}

TEST(Compare, ATurnFromANeutralRudderOffZeroIsBeforeHelmTransientSteadyAndReleased) {
  // A real ship's turn (the KVLCC2 tank tests): the rudder stands at its
  // neutral 1.2 deg, goes to -35 deg at 2.32 deg/s, is held, then brought
  // back to 0 while the ship has lost 60 % of its speed. Segments are
  // measured from where the rudder stood: going to port is no reversal, and
  // the rudder brought back is its own segment.
  TimeSeries ts;
  double r = 0, psi = 0, delta = 1.2;
  const double K = 0.06, T = 25, dt = 0.5;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * dt;
    const double target = t < 10 ? 1.2 : t < 600 ? -35.0 : 0.0;
    ts.t_s.push_back(t);
    ts.rudder_deg.push_back(delta);
    ts.heading_deg.push_back(psi);
    ts.yaw_rate_degps.push_back(r);
    ts.speed_mps.push_back(t < 10 ? 8.0 : 8.0 - 5.0 * std::min(1.0, (t - 10) / 300.0));
    delta += std::clamp(target - delta, -2.32 * dt, 2.32 * dt);
    r += dt * (K * delta - r) / T;
    psi += dt * r;
  }
  const auto segs = manoeuvre_segments(ts);
  ASSERT_EQ(segs.size(), 4u);
  EXPECT_EQ(segs[0].kind, SegmentKind::kBeforeHelm);
  EXPECT_EQ(segs[1].kind, SegmentKind::kTransient);
  EXPECT_EQ(segs[2].kind, SegmentKind::kSteady);
  EXPECT_EQ(segs[3].kind, SegmentKind::kRudderReleased);
  EXPECT_NEAR(segs[1].t0_s, 10.5, 0.6);  // the rudder 1 % of its travel from 1.2 deg
  EXPECT_GT(segs[3].t0_s, 600.0);
  EXPECT_LT(segs[3].t0_s, 620.0);  // back within a tenth of its travel of where it stood
  EXPECT_LT(segs[0].speed_loss, 0.01);  // (its last sample is the helm's first)
  EXPECT_NEAR(segs[2].speed_loss, 5.0 / 8.0, 1e-9);
}
