// The watch on generated runs (fixed seeds): each change kind it supports is
// raised within 60 s with the right effect and the parameter within its
// interval, a second change is found after the first, a clean hour in the
// seaway raises none. Not timed: the speed is bench/watch_bench's.
#include <gtest/gtest.h>

#include "watch_util.hpp"

namespace {
using namespace nomoto::test;

/// The first alarm at or after t0.
nlohmann::json first_after(const nlohmann::json& j, double t0) {
  for (const auto& a : j["alarms"])
    if (a["t_s"].get<double>() >= t0) return a;
  return nullptr;
}

void expect_named(const nlohmann::json& j, double change_s, const std::string& effect, const std::string& block,
                  const std::string& param, double truth) {
  for (const auto& a : j["alarms"]) EXPECT_GE(a["detected_s"].get<double>(), change_s - 30) << a.dump();
  const auto a = first_after(j, change_s);
  ASSERT_FALSE(a.is_null()) << j.dump(1);
  EXPECT_EQ(a["effect"], effect) << a.dump(1);
  EXPECT_LE(a["t_s"].get<double>() - change_s, 60.0) << a.dump(1);
  ASSERT_TRUE(a["params"].contains(block)) << a.dump(1);
  const auto ci = a["ci95"][block][param];
  EXPECT_LE(ci[0].get<double>(), truth) << a.dump(1);
  EXPECT_GE(ci[1].get<double>(), truth) << a.dump(1);
  EXPECT_LE(a["began_s"].get<double>(), a["t_s"].get<double>());
  EXPECT_GT(a["statistic"].get<double>(), a["threshold"].get<double>());
}

TEST(Watch, AOneDegreeHelmAppearingUnderAPidIsNamedWithinAMinute) {
  const auto csv = generate("helm_pid.csv", std::string(" --model nomoto2+rudder_bias --param rudder_bias.bias_deg=0") +
                                                kPid + seaway(3) + " --param-at rudder_bias.bias_deg=1@1800");
  expect_named(watch(csv), 1800, "rudder_bias", "rudder_bias", "bias_deg", 1.0);
}

TEST(Watch, KDownTwentyPercentUnderTheRelayIsNamedAsTheBaseModelsOwnK) {
  const auto csv = generate("k_relay.csv", std::string(kRelay) + seaway(3) + " --param-at K=0.072@1800");
  expect_named(watch(csv), 1800, "nomoto2", "nomoto2", "K", 0.072);
}

TEST(Watch, ASecondChangeIsFoundFromTheUpdatedModel) {
  const auto csv = generate("two.csv", std::string(" --model nomoto2+rudder_bias --param rudder_bias.bias_deg=0") +
                                           kRelay + seaway(3) +
                                           " --param-at rudder_bias.bias_deg=1@1500 --param-at K=0.072@2700");
  const auto j = watch(csv);
  ASSERT_EQ(j["alarms"].size(), 2u) << j.dump(1);
  EXPECT_EQ(j["alarms"][0]["effect"], "rudder_bias");
  EXPECT_EQ(j["alarms"][1]["effect"], "nomoto2");
  EXPECT_LE(j["alarms"][1]["t_s"].get<double>() - 2700, 60.0);
  const auto ci = j["alarms"][1]["ci95"]["nomoto2"]["K"];
  EXPECT_LE(ci[0].get<double>(), 0.072);
  EXPECT_GE(ci[1].get<double>(), 0.072);
}

TEST(Watch, AFitsJsonIsTheModelAndAnNmeaTrialLogTheRecording) {
  // the model identified from a calm zigzag (nomoto fit --json), the run as a ship's NMEA 0183 log
  const auto zz = generate("zz.csv", " --law hysteresis --delta 10 --psi 10 --duration 900 --heading-noise 0.05 "
                                     "--yaw-rate-noise 0.005");
  const std::string fit = scratch("fit.json");
  Out o = cli("fit " + zz + " --model nomoto2 --json " + fit);
  ASSERT_EQ(o.code, 0) << o.text;
  const auto csv = generate("helm_nmea.csv", std::string(" --model nomoto2+rudder_bias --param rudder_bias.bias_deg=0") +
                                                 kPid + seaway(3) + " --param-at rudder_bias.bias_deg=-1@2000");
  const std::string nmea = scratch("helm.nmea");
  o = cli("convert " + csv + " --nmea " + nmea);
  ASSERT_EQ(o.code, 0) << o.text;
  const auto j = watch(nmea, fit);
  expect_named(j, 2000, "rudder_bias", "rudder_bias", "bias_deg", -1.0);
  EXPECT_EQ(j["model"]["kind"], "fit") << j["model"].dump();
}

TEST(Watch, ACleanHourInTheSeawayRaisesNone) {
  for (const auto* law : {kPid, kRelay}) {
    const auto j = watch(generate("clean.csv", std::string(law) + seaway(3)));
    EXPECT_TRUE(j["alarms"].is_array());
    EXPECT_EQ(j["alarms"].size(), 0u) << law << "\n" << j.dump(1);
    EXPECT_EQ(j["false_alarms_per_day"], 1.0);
  }
}

TEST(Watch, ACleanHourOfTheCourseUnstableShipRaisesNone) {
  const std::string ship = ship_path("fujino_table2_unstable.toml");
  const std::string csv = scratch("unstable.csv");
  const Out o = cli("run --ship " + ship + " --law pid --setpoint 0 --kp 3 --ki 0.005 --kd 40" + seaway(5) + " --csv " + csv);
  ASSERT_EQ(o.code, 0) << o.text;
  const auto j = watch(csv, ship);
  EXPECT_EQ(j["alarms"].size(), 0u) << j.dump(1);
}

}  // namespace
