// Ctrl-C in a long verb (issue 39, finding 6): SIGINT once the work is under
// way (waited for by its progress line, never by a sleep); the verb says what
// it was doing and what it kept, and exits 130.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli_util.hpp"
#include "proc_util.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using nomoto::test::cli;
using nomoto::test::Proc;
using nomoto::test::scratch;

namespace {
std::string freighter() { return " --ship " + nomoto::test::ship_path("nomoto_freighter.toml"); }
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
/// `args` started with stdout to `out` and stderr to `err`.
Proc start(const std::string& args, const std::string& out, const std::string& err) {
  return Proc("sh", {"-c", "exec " + nomoto::test::cli_path() + " " + args + " > " + out}, err);
}
/// Waits (up to a bound no run comes near) until `path` holds `what`.
bool wait_for_text(Proc& p, const std::string& path, const std::string& what) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (std::chrono::steady_clock::now() < end) {
    if (slurp(path).find(what) != std::string::npos) return true;
    if (!p.alive()) return slurp(path).find(what) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}
/// Three noisy zigzags of the freighter with a hidden helm (README's tour).
std::vector<std::string> campaign() {
  std::vector<std::string> files;
  int seed = 0;
  for (const char* zz : {"10 --psi 10", "20 --psi 20", "15 --psi 5"}) {
    files.push_back(scratch("h" + std::to_string(++seed) + ".csv"));
    if (fs::exists(files.back())) continue;
    EXPECT_EQ(cli("run" + freighter() + " --model nomoto2+rudder_bias --param rudder_bias.bias_deg=0.8 --law "
                     "hysteresis --delta " + std::string(zz) + " --duration 500 --heading-noise 0.05 "
                     "--yaw-rate-noise 0.02 --seed " + std::to_string(seed) + " --csv " + files.back()).code, 0);
  }
  return files;
}
}  // namespace

TEST(FirstContactInterrupt, DiagnoseSaysWhereItWasAndWritesNothing) {
  const auto f = campaign();
  const std::string out = scratch("diag"), so = scratch("diag.out"), se = scratch("diag.err");
  Proc p = start("diagnose " + f[0] + " " + f[1] + " " + f[2] + " --progress --out " + out, so, se);
  // once the first candidate is accepted, the ladder has more to do
  ASSERT_TRUE(wait_for_text(p, se, "diagnose: accepted ")) << slurp(se);
  ASSERT_TRUE(p.alive()) << slurp(se);
  kill(p.pid, SIGINT);
  const int code = p.wait_for(300);
  const std::string err = slurp(se);
  EXPECT_EQ(code, 130) << err;
  EXPECT_NE(err.find("nomoto diagnose: interrupted (Ctrl-C)"), std::string::npos) << err;
  EXPECT_NE(err.find("accepted so far: "), std::string::npos) << err;
  EXPECT_NE(err.find("nothing written"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out + "/diagnosis.json"));
}

TEST(FirstContactInterrupt, FitSaysItsLastIterateAndWritesNothing) {
  const auto f = campaign();
  const std::string json = scratch("fit.json"), so = scratch("fit.out"), se = scratch("fit.err");
  // a bad start and three files: many iterations, each far longer than a signal takes
  Proc p = start("fit " + f[0] + " " + f[1] + " " + f[2] + " --model nomoto2+rudder_bias+cubic_yaw --shooting single "
                 "--start nomoto2.K=0.01 --start nomoto2.T1=200 --progress --json " + json, so, se);
  ASSERT_TRUE(wait_for_text(p, se, "fit ")) << slurp(se);
  kill(p.pid, SIGINT);
  const int code = p.wait_for(300);
  const std::string err = slurp(se);
  EXPECT_EQ(code, 130) << err;
  EXPECT_NE(err.find("nomoto fit: interrupted during the fit of nomoto2+rudder_bias+cubic_yaw (last iterate: "),
            std::string::npos) << err;
  EXPECT_FALSE(fs::exists(json));
}

TEST(FirstContactInterrupt, KeepKeepsTheFinishedRunsMarkedPartial) {
  const std::string json = scratch("keep.json"), so = scratch("keep.out"), se = scratch("keep.err");
  Proc p = start("keep" + freighter() + " --sea rms_deg=5,omega=0.6,zeta=0.1 --law pid --kp 1.5 --ki 0.002 --kd 30 "
                 "--seeds 5000 --progress --json " + json, so, se);
  ASSERT_TRUE(wait_for_text(p, se, "runs")) << slurp(se);
  kill(p.pid, SIGINT);
  const int code = p.wait_for(300);
  const std::string err = slurp(se), text = slurp(so);
  EXPECT_EQ(code, 130) << err;
  EXPECT_NE(err.find("nomoto keep: interrupted after "), std::string::npos) << err;
  EXPECT_NE(text.find("PARTIAL (interrupted)"), std::string::npos) << text;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j.value("partial", false), true);
  EXPECT_GE(j["runs"].size(), 1u);
  EXPECT_LT(j["runs"].size(), 5000u);
  EXPECT_TRUE(j["summary"].contains("pid"));
}

TEST(FirstContactInterrupt, TuneSaysWhatItWasDoing) {
  const auto f = campaign();
  const std::string fit = scratch("tune_fit.json");
  ASSERT_EQ(cli("fit " + f[0] + " --model nomoto2 --json " + fit).code, 0);
  const std::string so = scratch("tune.out"), se = scratch("tune.err"), pilot = scratch("pilot.toml");
  Proc p = start("tune " + fit + freighter() + " --seeds 50 --duration 3600 --out " + pilot, so, se);
  ASSERT_TRUE(wait_for_text(p, so, "seaway:")) << slurp(so) << slurp(se);
  kill(p.pid, SIGINT);
  const int code = p.wait_for(60);
  const std::string err = slurp(se);
  EXPECT_EQ(code, 130) << err;
  EXPECT_NE(err.find("nomoto tune: interrupted (Ctrl-C) while refining the pid law on "),
            std::string::npos) << err;
  EXPECT_FALSE(fs::exists(pilot));
}
