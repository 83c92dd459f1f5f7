// Look-alikes reported as look-alikes (label `hidden`): where the data
// cannot tell two structures apart, the diagnosis names both as finalists,
// says so in words, and recommends the trial or the measurement that would
// tell them apart; it never headlines the one a tie-break kept as a finding.
// Cases across ships and sizes (seeded), not one.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>
#include <string>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/report/diagnosis_report.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

std::vector<TimeSeries> zigzags(const Ship& ship, unsigned seed, bool command_only) {
  std::mt19937 gen(seed);
  std::vector<TimeSeries> out;
  for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}, {15.0, 5.0}}) {
    Hysteresis law(d * kRad, p * kRad);
    LoopOptions o;
    o.duration_s = 450;
    TimeSeries ts = run_law(ship, law, o).series;
    add_instrument_noise(ts, {0.05, 0.02, false}, gen);
    if (command_only) ts.rudder_deg.clear();
    ts.source = "zz" + std::to_string(static_cast<int>(d)) + "_" + std::to_string(static_cast<int>(p)) + ".csv";
    out.push_back(ts);
  }
  return out;
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

/// Right (the effect named, no look-alike left open) or honest (a finalist
/// holds it, with the next trial said), never the look-alike alone.
void expect_right_or_honest(const Diagnosis& d, const std::string& effect, const std::string& what) {
  const std::string text = summary_text(d);
  if (has(d.missing_effects, effect) && d.finalists.size() == 1) return;  // right
  ASSERT_GE(d.finalists.size(), 2u) << what << ": the look-alike alone, no pair\n" << text;
  bool held = false;
  for (const auto& f : d.finalists) held = held || Model::parse(f.fit.model).has_effect(effect);
  EXPECT_TRUE(held) << what << ": no finalist holds " << effect << "\n" << text;
  EXPECT_FALSE(d.next_trial.manoeuvre.empty()) << text;
  EXPECT_NE(text.find("these data cannot tell"), std::string::npos) << text;
  EXPECT_EQ(text.find("a sensor to check"), std::string::npos) << "a tie-break headlined as a finding\n" << text;
}

}  // namespace

TEST(HiddenLookAlike, AHeadingDelayIsNamedOrLeftOpenBesideItsLookAlikeNeverTheLookAlikeAlone) {
  int n = 0;
  for (const auto& [model, params] :
       {std::pair<std::string, std::vector<std::string>>{"nomoto1+sensor_delay", {"K=0.06", "T=35", "sensor_delay.delay_s=2"}},
        {"nomoto1+sensor_delay", {"K=0.12", "T=14", "sensor_delay.delay_s=1.5"}},
        {"nomoto2+sensor_delay", {"K=0.09", "T1=45", "T2=6", "T3=10", "sensor_delay.delay_s=1.5"}}}) {
    const Diagnosis d = diagnose(zigzags(ship_from_args(model, params), 40 + n, false));
    expect_right_or_honest(d, "sensor_delay", model + " " + params.back());
    ++n;
  }
}

TEST(HiddenLookAlike, AGearLagBehindACommandOnlyRudderAsksForTheMeasuredRudder) {
  // a lag of the gear (outside the catalog) behind a rudder column that holds
  // only the command: a second order with T3 = 0, a delay and a rate limit
  // all mimic it; where the diagnosis cannot tell its finalists apart, no
  // manoeuvre can, and the next trial is the measurement that would
  int n = 0;
  for (const auto& [K, T, lag] : {std::tuple{0.06, 35.0, 2.5}, {0.1, 20.0, 3.0}}) {
    Ship s = ship_from_args("nomoto1", {"K=" + std::to_string(K), "T=" + std::to_string(T)});
    s.gear.lag_s = lag;
    const Diagnosis d = diagnose(zigzags(s, 50 + n, true));
    const std::string text = summary_text(d);
    if (d.finalists.size() > 1)
      EXPECT_NE(d.next_trial.manoeuvre.find("record the measured rudder angle"), std::string::npos) << text;
    EXPECT_EQ(text.find("a sensor to check"), std::string::npos) << text;
    ++n;
  }
}
