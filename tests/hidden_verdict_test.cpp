// imo and tune take the diagnosis's verdict (label `hidden`): a model whose
// error is above the noise, or that left something unexplained, carries a
// warning on every criterion and in tune's design; a manoeuvre beyond the
// campaign's rudder angles or yaw rates is an extrapolation, said on its
// criterion; the intervals say they exclude model error. A model that
// explains a campaign reaching the manoeuvres carries none.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "cli_util.hpp"

namespace {

using nomoto::test::Out;
Out sh(const std::string& args) { return nomoto::test::cli(args); }
std::string tmp(const std::string& name) { return nomoto::test::scratch(name); }

/// A diagnosis.json of a first-order ship: its final model's error, the
/// heading noise, what it left unexplained and the campaign's envelope.
std::string diagnosis(const std::string& name, double K, double T, double error_deg, double noise_deg,
                      bool unexplained, double max_rudder_deg, double max_yaw_degps) {
  nlohmann::json u = nlohmann::json::array();
  if (unexplained) u.push_back({{"kind", "window"}, {"file", "a.csv"}, {"t0_s", 10}, {"t1_s", 60}, {"rms_deg", 1.0}});
  const nlohmann::json j = {
      {"schema", "nomoto.diagnosis/1"},
      {"final",
       {{"model", "nomoto1"},
        {"params", {{"nomoto1", {{"K", K}, {"T", T}}}}},
        {"validation_rms_heading_deg", error_deg},
        {"rms_heading_deg", error_deg}}},
      {"noise_deg", noise_deg},
      {"unexplained", u},
      {"campaign", {{"max_abs_rudder_deg", max_rudder_deg}, {"max_abs_yaw_rate_degps", max_yaw_degps}}}};
  const std::string p = tmp(name);
  std::ofstream(p) << j.dump(2);
  return p;
}

nlohmann::json imo_json(const std::string& model) {
  const std::string js = tmp("imo_" + std::filesystem::path(model).stem().string() + ".json");
  const Out o = sh("imo " + model + " --length 150 --speed 8 --draws 0 --json " + js);
  EXPECT_EQ(o.code, 0) << o.text;
  std::ifstream in(js);
  return nlohmann::json::parse(in);
}

bool warned(const nlohmann::json& c, const std::string& what) {
  for (const auto& w : c["warnings"])
    if (w.get<std::string>().find(what) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(HiddenVerdict, AModelThatDoesNotExplainItsDataWarnsOnEveryCriterion) {
  for (const auto& [K, T, ratio] : {std::tuple{0.06, 35.0, 5.0}, {0.12, 15.0, 2.5}, {0.04, 60.0, 12.0}}) {
    const auto j = imo_json(diagnosis("bad.json", K, T, 0.05 * ratio, 0.05, false, 35, 5));
    int assessed = 0;
    for (const auto& [key, c] : j["criteria"].items()) {
      if (c["value"].is_null()) continue;
      ++assessed;
      EXPECT_TRUE(warned(c, "does not explain its data")) << key << ": " << c.dump();
    }
    EXPECT_GE(assessed, 5);
    EXPECT_TRUE(j["intervals_exclude_model_error"].get<bool>());
  }
  // something left unexplained, at a small error: a warning too
  const auto j = imo_json(diagnosis("unexplained.json", 0.06, 35, 0.06, 0.05, true, 35, 5));
  EXPECT_TRUE(warned(j["criteria"]["advance_L"], "left something unexplained")) << j.dump();
}

TEST(HiddenVerdict, ATurnBeyondTheCampaignsRudderIsAnExtrapolation) {
  for (const auto& [K, T, rudder] : {std::tuple{0.06, 35.0, 25.0}, {0.12, 15.0, 20.0}, {0.04, 60.0, 15.0}}) {
    const auto j = imo_json(diagnosis("narrow.json", K, T, 0.05, 0.05, false, rudder, 5));
    EXPECT_TRUE(warned(j["criteria"]["tactical_diameter_L"], "an extrapolation")) << j.dump();
    EXPECT_TRUE(warned(j["criteria"]["advance_L"], "an extrapolation")) << j.dump();
    // the zigzags' 10 deg and 20 deg of rudder are inside the campaign (20 deg: at its edge)
    EXPECT_FALSE(warned(j["criteria"]["zigzag_10_10_first_overshoot_deg"], "an extrapolation")) << j.dump();
  }
  // a campaign of small yaw rates: the turn's yaw rate is beyond it
  const auto j = imo_json(diagnosis("slow.json", 0.06, 35, 0.05, 0.05, false, 35, 0.3));
  EXPECT_TRUE(warned(j["criteria"]["advance_L"], "deg/s of yaw rate")) << j.dump();
}

TEST(HiddenVerdict, AModelThatExplainsACampaignReachingTheManoeuvresCarriesNoWarning) {
  const auto j = imo_json(diagnosis("good.json", 0.06, 35, 0.055, 0.05, false, 35, 5));
  for (const auto& [key, c] : j["criteria"].items()) EXPECT_TRUE(c["warnings"].empty()) << key << ": " << c.dump();
  EXPECT_TRUE(j["model_warning"].is_null());
}

TEST(HiddenVerdict, TuneSaysItsDesignIsForAModelThatDoesNotExplainTheShip) {
  const std::string bad = diagnosis("tune_bad.json", 0.06, 35, 0.4, 0.05, false, 35, 5);
  const std::string ship = std::string(NOMOTO_SHIPS_DIR) + "/nomoto_freighter.toml";
  const std::string js = tmp("tune.json");
  const Out o = sh("tune " + bad + " --ship " + ship + " --seeds 1 --duration 300 --json " + js);
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("warning: the model does not explain its data"), std::string::npos) << o.text;
  std::ifstream in(js);
  EXPECT_FALSE(nlohmann::json::parse(in)["model_warning"].is_null());
}
