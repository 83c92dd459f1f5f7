#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "nomoto/io/time_series.hpp"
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
