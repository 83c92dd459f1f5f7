// The watch's parts: the CUSUM's threshold from its false-alarm rate, the
// run's parameter change at a tick, and the refusals (a malformed model or
// recording, --param-at misused) with the name of what is wrong and exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "nomoto/pilot/laws.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/watch/detector.hpp"
#include "watch_util.hpp"

namespace {
using namespace nomoto::test;

TEST(WatchThreshold, SiegmundsRunLengthGivesTheFalseAlarmRateAsked) {
  for (double rate : {0.1, 1.0, 10.0}) {
    const double h = nomoto::cusum_threshold(rate, 0.5, 4, 10.0);
    // four one-sided tests on 10 s blocks: 8,640 blocks a day each
    EXPECT_NEAR(4 * 8640.0 / nomoto::cusum_arl0(h, 0.5), rate, 1e-6 * rate) << h;
  }
  EXPECT_GT(nomoto::cusum_threshold(0.1, 0.5, 4, 10.0), nomoto::cusum_threshold(1.0, 0.5, 4, 10.0));
  EXPECT_THROW(nomoto::cusum_threshold(0.0, 0.5, 4, 10.0), std::invalid_argument);
}

TEST(WatchCandidates, TheBaseModelsKAHelmAndADelayEachAtItsNullValue) {
  const auto c = nomoto::candidates("nomoto2", {0.09, 45, 6, 10});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].effect, "nomoto2");
  EXPECT_EQ(c[0].free, 0u);
  EXPECT_EQ(c[1].spec, "nomoto2+rudder_bias");
  EXPECT_EQ(c[1].params.back(), 0.0);
  EXPECT_EQ(c[2].spec, "nomoto2+sensor_delay");
  // a model holding the effect frees its own
  const auto b = nomoto::candidates("nomoto2+rudder_bias", {0.09, 45, 6, 10, 0.7});
  EXPECT_EQ(b[1].spec, "nomoto2+rudder_bias");
  EXPECT_EQ(b[1].params[b[1].free], 0.7);
}

TEST(RunParamAt, TheShipChangesAtTheTickAndNotBefore) {
  const auto ship = nomoto::ship_from_args("nomoto1", {"K=0.05", "T=30", "gear.rate_degps=2.3"});
  nomoto::Hysteresis law(10 * kRad, 10 * kRad);
  auto o = nomoto::loop_options(0.1, 400.0, 0.0, NAN);
  const auto plain = nomoto::run_law(ship, law, o).series;
  o.param_changes.push_back({200.0, {0.04, 30}});
  const auto changed = nomoto::run_law(ship, law, o).series;
  ASSERT_EQ(plain.size(), changed.size());
  for (size_t i = 0; i <= 2000; ++i) ASSERT_EQ(plain.heading_deg[i], changed.heading_deg[i]) << plain.t_s[i];
  EXPECT_NE(plain.yaw_rate_degps[2010], changed.yaw_rate_degps[2010]);
  o.param_changes.push_back({100.0, {0.04, 30}});  // out of time order
  EXPECT_THROW(nomoto::run_law(ship, law, o), std::invalid_argument);
}

TEST(RunParamAt, MisusedIsRefusedNamingTheOption) {
  const std::string ship = " --ship " + ship_path("nomoto_freighter.toml") + " --law hysteresis --duration 10";
  for (const std::string bad : {"K=0.07", "K=0.07@x", "K=0.07@-5", "speed_mps=3@5", "gear.rate_degps=3@5",
                                "rudder_bias.bias_deg=1@5"}) {
    const Out o = cli("run" + ship + " --param-at " + bad);
    EXPECT_EQ(o.code, 2) << bad << ": " << o.text;
    EXPECT_NE(o.text.find("--param-at"), std::string::npos) << o.text;
  }
  const Out p = cli("run" + ship + " --processes --param-at K=0.07@5");
  EXPECT_EQ(p.code, 2) << p.text;
  EXPECT_NE(p.text.find("not over --processes"), std::string::npos) << p.text;
}

TEST(Watch, AMalformedModelOrRecordingIsRefusedByName) {
  const auto csv = generate("short.csv", std::string(kPid) + " --duration 300");
  const std::string bad_model = scratch("bad_model.json");
  std::ofstream(bad_model) << "{\"model\": \"nomoto2\", \"params\": ";
  Out o = cli("watch " + bad_model + " " + csv);
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("bad_model.json"), std::string::npos) << o.text;
  const std::string bad_csv = scratch("bad_recording.csv");
  std::ofstream(bad_csv) << "t_s,heading_deg\n0,abc\n";
  o = cli("watch " + ship_path("nomoto_freighter.toml") + " " + bad_csv);
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("bad_recording.csv"), std::string::npos) << o.text;
  o = cli("watch " + ship_path("nomoto_freighter.toml") + " " + csv + " --false-alarms-per-day 0");
  EXPECT_EQ(o.code, 2) << o.text;
}

TEST(Watch, TheJsonAlwaysHasItsAlarmsAndTheRateItsThresholdIsSetFor) {
  const auto csv = generate("calm.csv", std::string(kPid) + " --duration 900");
  const Out o = cli("watch " + ship_path("nomoto_freighter.toml") + " " + csv + " --json - --false-alarms-per-day 0.5",
                    Stream::kStdout);
  ASSERT_EQ(o.code, 0) << o.text;
  const auto j = nlohmann::json::parse(o.text);
  ASSERT_TRUE(j["alarms"].is_array());
  EXPECT_EQ(j["alarms"].size(), 0u);
  EXPECT_EQ(j["false_alarms_per_day"], 0.5);
  EXPECT_GT(j["files"][0]["threshold"].get<double>(), 0.0);
}

}  // namespace
