// First contact, second pass (issue 39): a missing process's message names
// the command that builds it; every output path is checked before any work,
// a virtual file system (/proc) and a missing parent among the refusals, and
// the check leaves nothing behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../apps/nmea_args.hpp"
#include "../apps/processes.hpp"
#include "cli_util.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using nomoto::test::cli;
using nomoto::test::scratch;
using nomoto::test::Stream;

namespace {
const std::string kBuild = fs::path(nomoto::test::cli_path()).parent_path().string();
std::string freighter() { return nomoto::test::ship_path("nomoto_freighter.toml"); }
}  // namespace

TEST(FirstContactProcesses, AMissingProcessNamesTheCommandThatBuildsIt) {
  // in the build tree: scripts/build with the process's name
  const std::string m = nomoto::cli::missing_process(kBuild, "nomoto-nmea");
  EXPECT_NE(m.find("cannot find nomoto-nmea"), std::string::npos) << m;
  EXPECT_NE(m.find("scripts/build nomoto-nmea"), std::string::npos) << m;
  // a nomoto outside its build tree (an install missing the bridge): found
  // before any process starts, and the message says how to get it
  const std::string bin = scratch("bin");
  fs::create_directories(bin);
  for (const char* exe : {"nomoto", "nomoto-ship", "nomoto-gear", "nomoto-pilot"})
    fs::copy_file(kBuild + "/" + exe, bin + "/" + exe);
  const auto o = nomoto::test::capture(bin + "/nomoto run --processes --clock lockstep --lcm-url memq:// --ship " +
                                       freighter() + " --law hysteresis --duration 10 --nmea '--udp 127.0.0.1:10110' 2>&1");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_TRUE(o.has("cannot find nomoto-nmea next to nomoto in " + bin)) << o.text;
  EXPECT_TRUE(o.has("cmake --install")) << o.text;
  EXPECT_FALSE(o.has("ticks")) << "a process ran\n" << o.text;
  // the recorder too, when the run records in lockstep
  const auto r = nomoto::test::capture(bin + "/nomoto run --processes --clock lockstep --lcm-url memq:// --ship " +
                                       freighter() + " --law hysteresis --duration 10 --record " +
                                       scratch("r.lcmlog") + " 2>&1");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_TRUE(r.has("cannot find nomoto-record")) << r.text;
}

TEST(FirstContactOutputs, AnUnwritableOrVirtualOutputIsRefusedBeforeAnyWork) {
  const std::string ship = " --ship " + freighter();
  // inputs that do not exist: the output must be refused before they are read
  for (const std::string& args : std::vector<std::string>{
           "run" + ship + " --law hysteresis --duration 100000 --csv /proc/nope.csv",
           "run --processes --clock lockstep" + ship + " --law hysteresis --record /proc/nope.lcmlog",
           "zigzag x.csv --json /proc/nope.json", "fit x.csv --json /proc/nope.json",
           "freq x.csv --plot /proc/nope.png", "diagnose x.csv --out /proc/nope", "diagnose x.csv --out /proc",
           "diagnose x.csv --out /proc/self", "diagnose x.csv --out x --json /proc/nope.json",
           "compare m.json x.csv --plot --plot-prefix /proc/c_", "convert x.lcmlog --csv /proc/nope.csv",
           "convert x.csv --nmea /proc/nope.nmea", "keep" + ship + " --law pid --seeds 50 --json /proc/nope.json",
           "stability" + ship + " --law hysteresis --plot /proc/nope.png",
           "imo x.json --ship nomoto_freighter.toml --json /proc/nope.json",
           "imo x.json --ship nomoto_freighter.toml --plot /proc/nope.png",
           "tune x.json --ship nomoto_freighter.toml --out /proc/nope.toml",
           "tune x.json --ship nomoto_freighter.toml --json /proc/nope.json",
           "limit-cycle --ship fujino_unstable_nonlinear.toml --psi-star 0.8 --delta-star 5 --json /proc/nope.json",
           "kstar --ship fujino_table2_stable.toml --ratios 0.1,1 --delta-star 10 --json /proc/nope.json",
           "indices --derivatives x.toml --json /proc/nope.json"}) {
    const auto o = cli(args);
    EXPECT_EQ(o.code, 2) << args << "\n" << o.text;
    EXPECT_TRUE(o.has("/proc")) << args << ": the path is not named\n" << o.text;
    EXPECT_FALSE(o.has("cannot open x") || o.has("x.csv:") || o.has("ran ")) << args << ": work began\n" << o.text;
  }
}

TEST(FirstContactOutputs, NothingIsCreatedAboveThePathGivenNorLeftByTheCheck) {
  // a folder whose parent does not exist is refused, and none of it is made
  const std::string deep = scratch("no/such/x");
  auto o = cli("diagnose x.csv --out " + deep);
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_TRUE(o.has(scratch("no/such")) && o.has("does not exist")) << o.text;
  EXPECT_FALSE(fs::exists(scratch("no"))) << "the check made folders above the path given";
  // a good new folder is probed and removed: a run refused later leaves no empty folder
  o = cli("diagnose x.csv --out " + scratch("fresh"));
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_TRUE(o.has("x.csv")) << o.text;
  EXPECT_FALSE(fs::exists(scratch("fresh")));
  // and a good new file is not left either, an existing one not truncated
  o = cli("zigzag x.csv --json " + scratch("z.json"));
  EXPECT_EQ(o.code, 2);
  EXPECT_FALSE(fs::exists(scratch("z.json")));
  std::ofstream(scratch("keep.json")) << "precious";
  EXPECT_EQ(cli("zigzag x.csv --json " + scratch("keep.json")).code, 2);
  std::ifstream in(scratch("keep.json"));
  std::string s;
  in >> s;
  EXPECT_EQ(s, "precious");
}

TEST(FirstContactOutputs, ADiagnosisIntoProcIsRefusedBeforeAnyFit) {
  // real recordings: the old check let the whole ladder run, then lost it on the write
  std::vector<std::string> files;
  for (const char* zz : {"10 --psi 10", "20 --psi 20"}) {
    files.push_back(scratch("d" + std::to_string(files.size()) + ".csv"));
    ASSERT_EQ(cli("run --model nomoto1 --param K=0.06 --param T=25 --law hysteresis --delta " + std::string(zz) +
                     " --duration 200 --csv " + files.back()).code, 0);
  }
  for (const std::string out : {"/proc/nope", "/proc/self/nope", "/sys/nope"}) {
    // --progress writes a line per fit: none may appear
    const auto o = cli("diagnose " + files[0] + " " + files[1] + " --effects rudder_bias --progress --out " + out);
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_TRUE(o.has(out)) << o.text;
    EXPECT_FALSE(o.has("fit") || o.has("diagnosis of")) << "a fit ran before the refusal\n" << o.text;
  }
}

// Issue 38, finding 10: `run --nmea` reads the bridge's flags with the
// bridge's own parser (apps/nmea_args.hpp), so every spelling of the command
// port is one, and a flag the bridge would refuse is refused by run.
TEST(NmeaFlags, EverySpellingOfTheCommandPortIsTheCommandPort) {
  using nomoto::cli::parse_nmea_flags;
  const std::string conf = scratch("bridge.toml");
  std::ofstream(conf) << "command-udp = 10113\n";
  for (const auto& [flags, port] : std::vector<std::pair<std::vector<std::string>, int>>{
           {{"--command-udp=10111"}, 10111},
           {{"--command-udp", "10112"}, 10112},
           {{"--config", conf}, 10113},
           {{"--udp", "127.0.0.1:10110"}, -1}}) {
    const nomoto::NmeaNodeOptions o = parse_nmea_flags(flags, "--nmea");
    EXPECT_EQ(o.command_port, port) << flags[0];
  }
  const auto o = parse_nmea_flags({"--pty", "--baud=38400", "--command-udp=10111", "--allow-peer=10.0.0.2:4000", "--allow-peer", "10.0.0.3"}, "--nmea");
  EXPECT_TRUE(o.pty);
  EXPECT_EQ(o.command_bind, "127.0.0.1");  // loopback unless named
  EXPECT_EQ(o.allow_peers, (std::vector<std::string>{"10.0.0.2:4000", "10.0.0.3"}));
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--command-udp=ten"}, {"--command-udp=0"}, {"--command-udp"}, {"--udp", "127.0.0.1:1", "--no-such"},
           {"--command-udp", "1", "--command-bind", "localhost"}, {"--command-udp", "1", "--max-order-hz", "nan"},
           {"--command-udp", "1", "--max-rudder-deg", "nan"}, {"--help"}}) {
    try {
      parse_nmea_flags(bad, "--nmea");
      ADD_FAILURE() << bad[0] << " taken";
    } catch (const CLI::ValidationError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--nmea: ", 0), 0u) << e.what();
    }
  }
}
