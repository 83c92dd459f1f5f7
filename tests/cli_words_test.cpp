// First contact, second pass (issue 39): the words that misled (finding 4)
// and the plausibility warnings (finding 5), each checked on the real CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using nomoto::test::cli;
using nomoto::test::scratch;
using nomoto::test::Stream;

namespace {
std::string freighter() { return " --ship " + nomoto::test::ship_path("nomoto_freighter.toml"); }
/// The first number after `key` in `text` (NaN if none).
double number_after(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return NAN;
  return std::stod(text.substr(at + key.size()));
}
/// Lines of `text` that begin with "warning: ".
std::vector<std::string> warnings(const std::string& text) {
  std::vector<std::string> w;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.rfind("warning: ", 0) == 0) w.push_back(l);
  return w;
}
}  // namespace

TEST(FirstContactWords, RunShowsNoDefaultLawItDoesNotApply) {
  const auto help = cli("run --help", Stream::kStdout);
  const auto at = help.text.find("--law");
  ASSERT_NE(at, std::string::npos) << help.text;
  const std::string line = help.text.substr(at, help.text.find("--programme TEXT") - at);  // (wrapped)
  EXPECT_EQ(line.find("hysteresis]"), std::string::npos) << line;
  EXPECT_EQ(line.find("=hysteresis"), std::string::npos) << line;
  EXPECT_NE(line.find("no default"), std::string::npos) << line;
  // and neither way of running assumes one
  for (const std::string& how : {"", " --processes --clock lockstep --lcm-url memq://"}) {
    const auto o = cli("run" + freighter() + how + " --duration 1");
    EXPECT_EQ(o.code, 2) << how << "\n" << o.text;
    EXPECT_TRUE(o.has("give --law")) << how << "\n" << o.text;
    EXPECT_FALSE(o.has("processes over LCM")) << how << ": started\n" << o.text;
  }
}

TEST(FirstContactWords, AMissingParameterSuggestsItsNearestKin) {
  // T on a second-order ship is T1 (K is as near by edits, and wrong)
  const auto o = cli("run" + freighter() + " --param T=40 --law hysteresis --duration 1");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_TRUE(o.has("did you mean 'T1'")) << o.text;
  // and T1 on a first-order ship is T
  const auto p = cli("run --model nomoto1 --param K=0.05 --param T1=30 --law hysteresis --duration 1");
  EXPECT_EQ(p.code, 2) << p.text;
  EXPECT_TRUE(p.has("did you mean 'T'")) << p.text;
}

TEST(FirstContactWords, ZigzagLabelsDeltaAndPsiAndTheOvershootsAgree) {
  const std::string zz = scratch("zz15_5.csv");
  ASSERT_EQ(cli("run" + freighter() + " --law hysteresis --delta 15 --psi 5 --duration 600 --csv " + zz).code, 0);
  const auto z = cli("zigzag " + zz, Stream::kStdout);
  ASSERT_EQ(z.code, 0) << z.text;
  EXPECT_TRUE(std::regex_search(z.text, std::regex(R"(zigzag \(delta\* = 15 deg, psi\* = [45]\.\d+ deg: the heading at the first reversal\))")))
      << z.text;
  // run's first overshoot is past the law's psi*, zigzag's past the heading at
  // the first reversal: run says so, and the two differ by exactly that
  const std::string zz10 = scratch("zz10.csv");
  const auto r = cli("run" + freighter() + " --law hysteresis --delta 10 --psi 10 --duration 600 --csv " + zz10,
                        Stream::kStdout);
  ASSERT_EQ(r.code, 0) << r.text;
  EXPECT_TRUE(r.has("overshoot 1: 5.800 deg past psi* = 10 deg")) << r.text;
  EXPECT_TRUE(r.has("nomoto zigzag and imo measure overshoots past the heading at the first reversal, 10.034 deg"))
      << r.text;
  const auto k = cli("zigzag " + zz10, Stream::kStdout);
  const double run_first = number_after(r.text, "overshoot 1: "), zig_first = number_after(k.text, "overshoots: ");
  const double at = number_after(r.text, "at the first reversal, "), psi = number_after(k.text, "psi* = ");
  EXPECT_NEAR(at, psi, 1e-3) << r.text << k.text;
  EXPECT_NEAR(run_first - (at - 10.0), zig_first, 1.5e-3) << r.text << k.text;
}

TEST(FirstContactWords, TheSeawaySaysItIsAnEquivalentRudderAngle) {
  auto o = cli("run" + freighter() + " --law pid --sea rms_deg=2,omega=0.6,zeta=0.1 --duration 1", Stream::kStdout);
  EXPECT_TRUE(o.has("waves 2 deg RMS at 0.6 rad/s (zeta 0.1) as an equivalent rudder angle")) << o.text;
  o = cli("run" + freighter() + " --law pid --sea rms_deg=2,omega=0.6,zeta=0.1 --wind steady_deg=1 --duration 1",
             Stream::kStdout);
  EXPECT_TRUE(o.has("steady 1 deg, as equivalent rudder angles")) << o.text;
}

TEST(FirstContactWarnings, EveryShippedShipFileIsPlausible) {
  int n = 0;
  for (const auto& f : fs::directory_iterator(nomoto::test::ships_dir())) {
    const std::string name = f.path().filename().string();
    if (f.path().extension() != ".toml" || name.find("derivatives") != std::string::npos) continue;
    const auto o = cli("run --ship " + f.path().string() + " --law hysteresis --duration 1", Stream::kStderr);
    EXPECT_TRUE(warnings(o.text).empty()) << name << "\n" << o.text;
    ++n;
  }
  EXPECT_GE(n, 15);
}

TEST(FirstContactWarnings, ImplausibleOptionsAreNamedWithTheirLikelyCause) {
  // knots taken as m/s: the freighter's own 16 kn
  auto o = cli("run" + freighter() + " --speed 16 --law hysteresis --duration 1", Stream::kStderr);
  auto w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("--speed = 16 m/s is the ship file's 8.231 m/s in knots"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("U = 8.231 m/s"), std::string::npos) << w[0];
  // a speed with no ship file and no length: fast for any ship
  o = cli("run --model nomoto1 --param K=0.05 --param T=30 --speed 16 --law hysteresis --duration 1", Stream::kStderr);
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("fast for a ship"), std::string::npos) << w[0];
  // with a length: the Froude number
  o = cli("run --model nomoto1 --param K=0.05 --param T=30 --length 138 --speed 25 --law hysteresis --duration 1",
             Stream::kStderr);
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("Froude number"), std::string::npos) << w[0];
  // km taken as m
  o = cli("run" + freighter() + " --length 0.138 --law hysteresis --duration 1", Stream::kStderr);
  EXPECT_EQ(o.code, 0) << o.text;  // a warning, never a refusal
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("--length = 0.138 m"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("if 0.138 is in km, L = 138 m"), std::string::npos) << w[0];
}

TEST(FirstContactWarnings, AnImplausibleShipFileAndResultAreNamed) {
  // the freighter with K 57.3 times too large (K' about 86)
  const std::string ship = scratch("big_k.toml");
  std::ofstream(ship) << "model = \"nomoto1\"\nlength_m = 138.0\nspeed_mps = 8.2311111\n[params]\nK = 5.16\nT = 41.0\n";
  auto o = cli("run --ship " + ship + " --law hysteresis --duration 1", Stream::kStderr);
  auto w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("K' = K L / U = 86.5"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("Table I: 0.71-1.21"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("radians read as degrees"), std::string::npos) << w[0];
  // T alone, where L and U are not known
  o = cli("run --model nomoto1 --param K=0.0005 --param T=3000 --law hysteresis --duration 1", Stream::kStderr);
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("T = 3000 s"), std::string::npos) << w[0];
  // K T alone
  o = cli("run --model nomoto1 --param K=5.16 --param T=41 --law hysteresis --duration 1", Stream::kStderr);
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("K T = K' T' = 212"), std::string::npos) << w[0];
  // a result: a recording whose rudder column holds radians
  const std::string good = scratch("zz.csv"), rad = scratch("zz_rad.csv");
  ASSERT_EQ(cli("run" + freighter() + " --law hysteresis --delta 10 --psi 10 --duration 600 --csv " + good).code, 0);
  {
    std::ifstream in(good);
    std::ofstream out(rad);
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    std::vector<std::string> cols;
    for (std::stringstream hs(line); std::getline(hs, line, ',');) cols.push_back(line);
    const size_t rudder = std::find(cols.begin(), cols.end(), "rudder_deg") - cols.begin();
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string c;
      for (size_t i = 0; std::getline(ls, c, ','); ++i)
        out << (i ? "," : "") << (i == rudder ? std::to_string(std::stod(c) * M_PI / 180) : c);
      out << "\n";
    }
  }
  // (the fit recovers the freighter's K = 0.09 1/s times 57.3: K = 5.16 1/s, K T = 212)
  o = cli("fit " + rad + " --model nomoto2", Stream::kStderr);
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("K T = K' T' = 21"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("the fit of nomoto2"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("radians read as degrees"), std::string::npos) << w[0];
  // and the same recording in degrees says nothing, nor Kempf's analysis of it with L and U
  EXPECT_TRUE(warnings(cli("fit " + good + " --model nomoto2", Stream::kStderr).text).empty());
  EXPECT_TRUE(warnings(cli("zigzag " + good + " --length 138", Stream::kStderr).text).empty());
  // Kempf's analysis given another ship's length
  o = cli("zigzag " + good + " --length 4", Stream::kStderr);
  w = warnings(o.text);
  ASSERT_EQ(w.size(), 1u) << o.text;
  EXPECT_NE(w[0].find("Froude number U/sqrt(g L) = 1.3 for L = 4 m"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("L or U of another ship"), std::string::npos) << w[0];
}

TEST(FirstContactWords, TheImoPlotMarksEachLimitAndWhereEachValueIsRead) {
  const std::string zz = scratch("imo_zz.csv"), fit = scratch("imo_fit.json"), png = scratch("imo.png");
  ASSERT_EQ(cli("run" + freighter() + " --law hysteresis --delta 10 --psi 10 --duration 600 --csv " + zz).code, 0);
  ASSERT_EQ(cli("fit " + zz + " --model nomoto2 --json " + fit).code, 0);
  const auto o = cli("imo " + fit + freighter() + " --plot " + png, Stream::kStderr);
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_TRUE(fs::exists(png) && fs::file_size(png) > 20000) << o.text;
  for (const char* s : {"the limits in red, each value read at a black point",
                        "10/10 zigzag: 1st overshoot 5.766 deg (past the heading at the first reversal) read at its "
                        "peak, t = 54.9 s, against the limit 13.4 deg",
                        "10/10 zigzag: 2nd overshoot 8.739 deg read at its trough", "20/20 zigzag: 1st overshoot",
                        "10 deg turn: 10 deg of heading read at t = ", "L run, against the limit 2.5 L",
                        "35 deg turn: advance read at 90 deg of heading", "against the limit 4.5 L",
                        "35 deg turn: tactical diameter read at 180 deg of heading", "against the limit 5 L"})
    EXPECT_TRUE(o.has(s)) << s << "\n" << o.text;
}
