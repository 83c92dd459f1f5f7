#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "nomoto/io/csv.hpp"
#include "test_util.hpp"

namespace {
struct Out {
  int code;
  std::string text;
};
Out sh(const std::string& args) {
  const std::string cmd = std::string(NOMOTO_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) text.append(buf.data(), n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), text};
}
std::string tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("nomoto_cli_test_" + name)).string();
}
}  // namespace

TEST(Cli, HelpOnEveryVerb) {
  for (const char* verb : {"", "run", "indices"}) {
    auto o = sh(std::string(verb) + " --help");
    EXPECT_EQ(o.code, 0) << verb;
    EXPECT_NE(o.text.find("--"), std::string::npos) << o.text;
  }
}

TEST(Cli, RunZigzagFromShipFileWritesTheCsv) {
  const std::string csv = tmp("zz.csv");
  auto o = sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --law hysteresis --delta 10 --psi 10 --duration 600 --csv " + csv);
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("overshoot 1"), std::string::npos) << o.text;
  auto ts = nomoto::read_csv(csv);
  EXPECT_EQ(ts.size(), 6001u);
  EXPECT_TRUE(ts.has_rudder() && ts.has_rudder_cmd() && ts.has_yaw_rate() && ts.has_speed());
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t_s,rudder_cmd_deg,rudder_deg,heading_deg,yaw_rate_degps,speed_mps");
}

TEST(Cli, ShipEntirelyOnTheCommandLine) {
  const std::string csv = tmp("cmdline.csv");
  auto o = sh("run --model nomoto1 --param K=0.05 --param T=30 --param gear.rate_degps=2.3 "
              "--law hysteresis --delta 10 --duration 100 --dt 0.2 --csv " + csv);
  ASSERT_EQ(o.code, 0) << o.text;
  auto ts = nomoto::read_csv(csv);
  EXPECT_EQ(ts.size(), 501u);
  EXPECT_FALSE(ts.has_speed());  // no speed given: no column
  EXPECT_NEAR(ts.rudder_deg[5], 2.3, 1e-6);
}

TEST(Cli, ProgrammeAndPid) {
  auto s = sh("run --model nomoto1 --param K=0.05 --param T=30 --programme sine --amplitude 5 --period 60 "
              "--duration 120");
  EXPECT_EQ(s.code, 0) << s.text;
  auto p = sh("run --model nomoto1 --param K=0.05 --param T=30 --law pid --setpoint 15 --duration 300");
  EXPECT_EQ(p.code, 0) << p.text;
}

TEST(Cli, BadInputIsAClearErrorAndANonzeroExit) {
  auto a = sh("run --model nomoto1 --param K=0.05 --param T=-3 --law hysteresis");
  EXPECT_NE(a.code, 0);
  EXPECT_NE(a.text.find("T = -3 s"), std::string::npos) << a.text;
  auto b = sh("run --model nomoto9 --param K=1 --law hysteresis");
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.text.find("nomoto1"), std::string::npos) << b.text;
  auto c = sh("run --model nomoto1 --param K=0.05 --param T=30 --law zigzag");
  EXPECT_NE(c.code, 0);
  auto d = sh("run --ship /nonexistent.toml --law hysteresis");
  EXPECT_NE(d.code, 0);
  EXPECT_NE(d.text.find("/nonexistent.toml"), std::string::npos) << d.text;
}

TEST(Cli, IndicesFromDerivatives) {
  const std::string js = tmp("ix.json");
  auto o = sh("indices --derivatives " + nomoto::test::ship_path("fujino_table2_stable_derivatives.toml") +
              " --json " + js);
  ASSERT_EQ(o.code, 0) << o.text;
  std::ifstream in(js);
  auto j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["T1_nd"].get<double>(), 12.7011, 1e-4);
  EXPECT_NEAR(j["K_nd"].get<double>(), 5.82, 1e-9);
}

TEST(Cli, AnalysisVerbsWriteTheirJsonKeys) {
  const std::string ship = nomoto::test::ship_path("nomoto_ship_a.toml");
  const std::string zz = tmp("a_zz.csv"), sine = tmp("a_sine.csv"), imp = tmp("a_imp.csv"), mz = tmp("a_mz.csv");
  ASSERT_EQ(sh("run --ship " + ship + " --law hysteresis --delta 10 --duration 300 --csv " + zz).code, 0);
  ASSERT_EQ(sh("run --ship " + ship + " --programme sine --amplitude 2 --period 40 --duration 480 --csv " + sine).code, 0);
  ASSERT_EQ(sh("run --ship " + ship + " --programme cosine --amplitude 5 --t1 8 --duration 120 --csv " + imp).code, 0);
  ASSERT_EQ(sh("run --ship " + ship + " --law hysteresis --delta 5 --psi 1 --duration 600 --csv " + mz).code, 0);
  auto json = [&](const std::string& args) {
    const std::string out = tmp("out.json");
    auto o = sh(args + " --json " + out);
    EXPECT_EQ(o.code, 0) << o.text;
    std::ifstream in(out);
    return nlohmann::json::parse(in);
  };
  auto z = json("zigzag " + zz + " --length 115");
  for (const char* k : {"K", "T", "lines", "overshoots_deg", "residual_helm", "K_nd", "T_nd"})
    EXPECT_TRUE(z.contains(k)) << k;
  EXPECT_TRUE(z["residual_helm"].contains("rate_degps"));
  EXPECT_EQ(z["lines"][0]["eq"], "11.1");  // ship a answers quickly: t_e < t2 + 2 t1, the branch of eq. (11)
  auto f = json("fit " + zz + " " + mz + " --model nomoto2");
  for (const char* k : {"model", "params", "stderr", "rms_heading_deg", "per_file", "converged", "iterations"})
    EXPECT_TRUE(f.contains(k)) << k;
  EXPECT_TRUE(f["params"]["nomoto2"].contains("T3"));
  EXPECT_EQ(f["per_file"].size(), 2u);
  auto q = json("freq " + sine + " " + imp + " " + mz + " --plot " + tmp("bode.png"));
  EXPECT_EQ(q["points"].size(), 10u);
  for (const char* k : {"omega", "gain", "phase_deg", "source", "file"}) EXPECT_TRUE(q["points"][0].contains(k)) << k;
  EXPECT_NEAR(q["fit"]["K"].get<double>(), 0.1, 0.002);
  EXPECT_TRUE(std::filesystem::exists(tmp("bode.png")));
  auto l = json("limit-cycle --ship " + nomoto::test::ship_path("fujino_unstable_nonlinear.toml") +
                " --psi-star 0.8 --delta-star 5 --duration 2000");
  EXPECT_EQ(l["describing_function"].size(), 3u);
  EXPECT_NEAR(l["describing_function"][0]["omega_nd"].get<double>(), 1.00224, 1e-4);
  EXPECT_TRUE(l.contains("critical_ratio"));
  EXPECT_TRUE(l["simulated"].contains("amplitude_rad"));
}

TEST(Cli, IndicesJsonFlagAloneGoesToStdout) {
  auto o = sh("indices --derivatives " + nomoto::test::ship_path("fujino_table2_unstable_derivatives.toml") + " --json");
  ASSERT_EQ(o.code, 0) << o.text;
  const auto j = nlohmann::json::parse(o.text.substr(o.text.find('{')));
  EXPECT_NEAR(j["T1_nd"].get<double>(), -11.7797, 1e-4);
  EXPECT_NEAR(j["K_nd"].get<double>(), -6.2115, 1e-4);
}
