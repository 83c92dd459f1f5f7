// Issue 38, findings 7, 8 and 9: readers that never crash, corrupt data
// never read without a word, and one numeric option parser. Each test runs
// the nomoto CLI (or a process) on a crafted input and states the outcome
// as "refused with a message and exit code N": 2 for bad input, 6 for a
// flawed log. NOMOTO_TEST_CLI=OTHER/nomoto runs them against another
// build (the processes are looked up beside it), to see them fail on the
// code before the fix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "log_util.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/io/nmea.hpp"

using namespace nomoto;
using nomoto::test::capture;
using nomoto::test::cli;
using nomoto::test::Out;
using nomoto::test::scratch;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}
void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}
uint32_t be32(const std::string& b, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}
/// Where each event of an LCM log begins (a whole log: walked by its lengths).
std::vector<size_t> event_starts(const std::string& b) {
  std::vector<size_t> at;
  for (size_t p = 0; p + 28 <= b.size();) {
    at.push_back(p);
    p += 28 + be32(b, p + 20) + be32(b, p + 24);
  }
  return at;
}
/// A clean recording of a simulated 10 deg step (120 s, 1,201 ticks: a
/// ship state, then the command answering it), its bytes: a log that fit and
/// diagnose take as it is.
std::string clean_bytes(const std::string& name) {
  const std::string csv = scratch(name + "_sim.csv");
  const Out o = cli("run --ship " + std::string(NOMOTO_SHIPS_DIR) +
                    "/nomoto_freighter.toml --programme step --amplitude 10 --duration 120 --csv " + csv);
  EXPECT_EQ(o.code, 0) << o.text;
  const TimeSeries ts = read_csv(csv);
  const std::string path = scratch(name + "_clean.lcmlog");
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    const double rad = M_PI / 180;
    for (size_t k = 0; k < ts.size(); ++k) {
      ship_state_t st = nomoto::test::state(11, static_cast<int64_t>(k), ts.t_s[k]);
      st.heading = ts.heading_deg[k] * rad, st.yaw_rate = ts.yaw_rate_degps[k] * rad;
      st.rudder = ts.rudder_deg[k] * rad, st.speed = ts.has_speed() ? ts.speed_mps[k] : 8.0;
      if (k + 1 == ts.size()) st.status = ship_state_t::END;
      nomoto::test::write(log, "SHIP_STATE", st, &n, 1000000 + 100000 * static_cast<int64_t>(k));
      rudder_cmd_t c = nomoto::test::command(22, static_cast<int64_t>(k), ts.rudder_cmd_deg[k]);
      c.answers_source = 11, c.t_sim = ts.t_s[k];
      nomoto::test::write(log, "RUDDER_CMD", c, &n, 1000000 + 100000 * static_cast<int64_t>(k) + 10);
    }
  }
  return slurp(path);
}
/// A process of this build (beside the CLI under test).
std::string process(const std::string& name) {
  return (std::filesystem::path(nomoto::test::cli_path()).parent_path() / name).string();
}
/// Runs a command in the ships' folder (stderr with stdout), bounded: a
/// process that would run on (the bad value taken) is stopped after 20 s and exits 124.
Out bounded(const std::string& cmd) {
  return capture("cd " + std::string(NOMOTO_SHIPS_DIR) + " && timeout 20 " + cmd + " 2>&1");
}

/// A simulated turn (a 10 deg step for 600 s) as a CSV, its headings 3,000
/// deg on (a long turning run: thousands of degrees are valid), `bad` in
/// row `row`'s heading.
std::string turning_csv(int row = -1, const std::string& bad = "") {
  static const std::string run = [] {
    const std::string csv = scratch("step.csv");
    const Out o = cli("run --ship " + std::string(NOMOTO_SHIPS_DIR) +
                      "/nomoto_freighter.toml --programme step --amplitude 10 --duration 600 --csv " + csv);
    EXPECT_EQ(o.code, 0) << o.text;
    return slurp(csv);
  }();
  std::istringstream in(run);
  std::string header, out;
  std::getline(in, header);
  std::vector<std::string> names;
  for (std::stringstream h(header); names.emplace_back(), std::getline(h, names.back(), ',');) {
  }
  names.pop_back();
  const size_t col = std::find(names.begin(), names.end(), "heading_deg") - names.begin();
  out = header + "\n";
  int i = 0;
  for (std::string line; std::getline(in, line); ++i) {
    std::vector<std::string> cells;
    for (std::stringstream l(line); cells.emplace_back(), std::getline(l, cells.back(), ',');) {
    }
    cells.pop_back();
    cells[col] = i == row ? bad : std::to_string(std::stod(cells[col]) + 3000);
    for (size_t c = 0; c < cells.size(); ++c) out += cells[c] + (c + 1 < cells.size() ? "," : "\n");
  }
  return out;
}

}  // namespace

// ---- finding 7: readers that never crash -------------------------------------------------------------

TEST(Readers, AnLcmEventOfLength0x7fffffffIsAFlawedLogNeverACrash) {
  // liblcm's reader allocated 2 GB + 1 for it and crashed (SIGSEGV) in
  // convert, fit and diagnose: refused with a message and exit code 6
  std::string b = clean_bytes("len7fff");
  const auto at = event_starts(b);
  ASSERT_GT(at.size(), 1000u);
  const size_t e = at[1001];
  b[e + 24] = '\x7f', b[e + 25] = '\xff', b[e + 26] = '\xff', b[e + 27] = '\xff';
  const std::string log = scratch("len7fff.lcmlog");
  spit(log, b);
  const Out c = cli("convert " + log + " --csv " + scratch("len7fff.csv"));
  EXPECT_EQ(c.code, 6) << c.text;
  EXPECT_TRUE(c.has("not a whole recording")) << c.text;
  EXPECT_TRUE(c.has("the first damage follows tick")) << c.text;
  for (const std::string& verb : std::vector<std::string>{"fit", "diagnose --out " + scratch("len7fff.d")}) {
    const Out o = cli(verb + " " + log);
    EXPECT_EQ(o.code, 6) << verb << ": " << o.text;
    EXPECT_TRUE(o.has(log + " is not a whole recording")) << verb << ": " << o.text;
    std::printf("%s", o.text.c_str());
  }
}

TEST(Readers, ACsvCellOutsideThePhysicsIsRefusedWithItsLine) {
  // 1e308 crashed diagnose's residual finder; fit printed "RMS nan" and
  // exited 0: refused with a message naming the file and line, exit code 2
  const std::string csv = scratch("huge.csv");
  spit(csv, turning_csv(300, "1e308"));  // row 300 is line 302
  for (const std::string& verb : std::vector<std::string>{"fit", "diagnose --out " + scratch("huge.d")}) {
    const Out o = cli(verb + " " + csv);
    EXPECT_EQ(o.code, 2) << verb << ": " << o.text;
    EXPECT_TRUE(o.has(csv + " line 302, column heading_deg: '1e308' is outside the physics")) << verb << ": " << o.text;
    std::printf("%s", o.text.c_str());
  }
  // a long turn's heading of thousands of degrees is valid data
  const std::string good = scratch("turn.csv");
  spit(good, turning_csv());
  const Out f = cli("fit " + good);
  EXPECT_EQ(f.code, 0) << f.text;
}

// ---- finding 8: corrupt data read without a word ------------------------------------------------------

TEST(Readers, FitAndDiagnoseFlagACutADuplicatedBlockAndAFlippedSyncAsConvertDoes) {
  // fit and diagnose read a log directly with no word of a cut (1,073 of
  // 3,001 ticks), a block of it twice, or bytes lost: refused with a
  // message naming the tick and exit code 6, as convert
  const std::string b = clean_bytes("flawed");
  const auto at = event_starts(b);
  ASSERT_EQ(at.size(), 2402u);
  {  // the whole log is taken, by both
    const std::string log = scratch("whole.lcmlog");
    spit(log, b);
    const Out f = cli("fit " + log);
    EXPECT_EQ(f.code, 0) << f.text;
    EXPECT_TRUE(f.has("nomoto1.K")) << f.text;
  }
  struct Case {
    std::string name, bytes;
  };
  std::string flipped = b;
  flipped[at[700]] ^= 0x10;  // a bit of a sync word: the event is lost
  std::string twice = b;
  twice.insert(at[1500], b.substr(at[1000], at[1100] - at[1000]));
  const std::vector<Case> cases = {
      {"cut", b.substr(0, at[900] + 17)}, {"twice", twice}, {"flipped", flipped}};
  for (const auto& c : cases) {
    const std::string log = scratch(c.name + ".lcmlog");
    spit(log, c.bytes);
    const Out conv = cli("convert " + log + " --csv " + scratch(c.name + ".csv"));
    EXPECT_EQ(conv.code, 6) << c.name << ": " << conv.text;
    for (const std::string& verb : std::vector<std::string>{"fit", "diagnose --out " + scratch(c.name + ".d")}) {
      const Out o = cli(verb + " " + log);
      EXPECT_EQ(o.code, 6) << c.name << ", " << verb << ": " << o.text;
      EXPECT_TRUE(o.has("is not a whole recording")) << c.name << ", " << verb << ": " << o.text;
      EXPECT_TRUE(o.has("tick")) << c.name << ", " << verb << ": " << o.text;
      std::printf("%s: %s", c.name.c_str(), o.text.c_str());
    }
  }
}

namespace {
/// A trial log: a logger's epoch prefix, HDT at 5 Hz turning 0.5 deg/s,
/// RSA; `extra(i, t, out)` adds lines to row i.
template <class Extra>
std::string trial_log(Extra extra) {
  std::ostringstream o;
  for (int i = 0; i < 300; ++i) {
    const double t = 1798761600 + 0.2 * i;
    char p[32];
    std::snprintf(p, sizeof p, "%.1f ", t);
    o << p << nmea_hdt("HE", std::fmod(10 + 0.1 * i, 360)) << "\n" << p << nmea_rsa("AG", 10) << "\n";
    extra(i, p, o);
  }
  return o.str();
}
}  // namespace

TEST(Readers, ASecondGyroUnderItsOwnTalkerIsNotMergedAndIsSaid) {
  // a second gyro 90 deg off interleaved gave a fit of RMS 45 deg: the
  // first talker's heading is read, the other's counted and said
  const std::string log = scratch("two_gyros.nmea");
  spit(log, trial_log([](int i, const char* p, std::ostream& o) { o << p << nmea_hdt("HC", 100 + 0.1 * i) << "\n"; }));
  const std::string csv = scratch("two_gyros.csv");
  const Out o = cli("convert " + log + " --csv " + csv);
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_TRUE(o.has("300 HDT sentences of a second heading source (talker HC, line 3 the first) not used: "
                    "the heading is talker HE's"))
      << o.text;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  int rows = 0;
  double worst = 0;
  for (; std::getline(in, line); ++rows) {
    std::stringstream s(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(s, cell, ',')) v.push_back(std::stod(cell));
    worst = std::max(worst, std::abs(v[2] - (10 + 0.1 * rows)));  // t_s, rudder_deg, heading_deg
  }
  EXPECT_EQ(rows, 300);
  EXPECT_LT(worst, 1e-6);
}

TEST(Readers, AHeadingThatJumpsOrALoggerClockThatRunsBackIsRefusedWithItsLine) {
  // a second gyro under the same talker (90 deg off), a persistent 180 deg
  // flip, a logger clock going back (41 rows dropped): each refused with a
  // message naming the line and exit code 2
  struct Case {
    std::string name, log, says;
  };
  const std::vector<Case> cases = {
      {"same_talker", trial_log([](int i, const char* p, std::ostream& o) {
         o << p << nmea_hdt("HE", 100 + 0.1 * i) << "\n";
       }),
       "line 3: the heading jumps 90.0 deg in 0.000 s"},
      {"flip", trial_log([](int, const char*, std::ostream&) {}), "line 301: the heading jumps "},
      {"back", trial_log([](int, const char*, std::ostream&) {}), "line 401: the logger's time goes back"},
  };
  for (auto c : cases) {
    if (c.name == "flip") {  // from row 150 on, every heading 180 deg off
      std::string out;
      std::istringstream in(c.log);
      int n = 0;
      for (std::string l; std::getline(in, l); ++n) {
        if (n >= 300 && n % 2 == 0) {
          const double h = std::stod(l.substr(l.find("HEHDT,") + 6));
          l = l.substr(0, l.find('$')) + nmea_hdt("HE", std::fmod(h + 180, 360));
        }
        out += l + "\n";
      }
      c.log = out;
    }
    if (c.name == "back") {  // from line 401 on, the logger's clock 8.2 s back
      std::string out;
      std::istringstream in(c.log);
      int n = 0;
      for (std::string l; std::getline(in, l); ++n) {
        if (n >= 400) {
          char p[32];
          std::snprintf(p, sizeof p, "%.1f", std::stod(l.substr(0, l.find(' '))) - 8.2);
          l = p + l.substr(l.find(' '));
        }
        out += l + "\n";
      }
      c.log = out;
    }
    const std::string log = scratch(c.name + ".nmea");
    spit(log, c.log);
    for (const std::string verb : {"fit " + log, "convert " + log + " --csv " + scratch(c.name + ".csv")}) {
      const Out o = cli(verb);
      EXPECT_EQ(o.code, 2) << c.name << ": " << verb << ": " << o.text;
      EXPECT_TRUE(o.has(log + " " + c.says)) << c.name << ": " << verb << ": " << o.text;
      std::printf("%s: %s", c.name.c_str(), o.text.c_str());
    }
  }
}

// ---- finding 9: one numeric option parser -------------------------------------------------------------

TEST(Options, EveryNumberIsFiniteInRangeAndNotEmptyOrExit2NamingTheOption) {
  // each was taken: --kp inf never steered, --publish-hz nan published
  // 4,500 states/s, --max-rudder-deg nan took ROR 90 and -1000, --max-wait
  // nan never gave up, --startup-wait nan was 0, --flush nan never flushed,
  // '' was read as 0, --tcp 0 bound a random port: refused with a message
  // naming the option and exit code 2
  const std::string mem = " --lcm-url memq://";
  struct Case {
    std::string cmd, option;
  };
  const std::vector<Case> cases = {
      {process("nomoto-pilot") + mem + " --law pid --kp inf", "--kp"},
      {process("nomoto-pilot") + mem + " --law pid --ki -inf", "--ki"},
      {process("nomoto-pilot") + mem + " --law pid --kd nan", "--kd"},
      {process("nomoto-pilot") + mem + " --setpoint ''", "--setpoint"},
      {process("nomoto-gear") + mem + " --publish-hz nan", "--publish-hz"},
      {process("nomoto-gear") + mem + " --publish-hz 0x10", "--publish-hz"},
      {process("nomoto-nmea") + mem + " --udp 127.0.0.1:9 --max-rudder-deg nan", "--max-rudder-deg"},
      {process("nomoto-nmea") + mem + " --tcp 0", "--tcp"},
      {process("nomoto-ship") + mem + " --ship nomoto_freighter.toml --clock lockstep --max-wait nan", "--max-wait"},
      {process("nomoto-ship") + mem + " --ship nomoto_freighter.toml --clock lockstep --startup-wait nan",
       "--startup-wait"},
      {process("nomoto-record") + mem + " " + scratch("r.lcmlog") + " --flush nan", "--flush"},
      {nomoto::test::cli_path() + " run --ship nomoto_freighter.toml --law hysteresis --psi nan --duration 10",
       "--psi"},
      {nomoto::test::cli_path() + " run --ship nomoto_freighter.toml --law pid --setpoint nan --duration 10",
       "--setpoint"},
      {nomoto::test::cli_path() + " run --ship nomoto_freighter.toml --law pid --duration ''", "--duration"},
      {nomoto::test::cli_path() + " run --ship nomoto_freighter.toml --law pid --seed 0x10 --duration 10", "--seed"},
      {nomoto::test::cli_path() + " fit x.csv --max-iterations ''", "--max-iterations"},
      // numbers inside a value: the same parser (core's parse_decimal)
      {nomoto::test::cli_path() + " run --ship nomoto_freighter.toml --law pid --param K=0x1p1 --duration 10", "K=0x1p1"},
      {nomoto::test::cli_path() + " run --ship nomoto_freighter.toml --law pid --sea rms_deg=1e999 --duration 10",
       "rms_deg"},
      {process("nomoto-nmea") + mem + " --udp 127.0.0.1:9 --rates hdt=0x10", "--rates hdt"},
      {process("nomoto-nmea") + mem + " --udp 127.0.0.1:9 --start 59.9x,10", "--start"},
  };
  for (const auto& c : cases) {
    const Out o = bounded(c.cmd);
    EXPECT_EQ(o.code, 2) << c.cmd << ": " << o.text;
    EXPECT_TRUE(o.has(c.option)) << c.cmd << ": " << o.text;
  }
}

TEST(Options, SetpointThatSentNothingExitsNonZeroWithAMessage) {
  // `nomoto setpoint` with only lines that are no course (or none) sent
  // nothing and exited 0: refused with a message and exit code 2
  for (const std::string input : {"", "north\\nabc\\n"}) {
    const Out o = capture("printf '" + input + "' | timeout 20 " + nomoto::test::cli_path() +
                          " setpoint --lcm-url memq:// --confirm 0 2>&1");
    EXPECT_EQ(o.code, 2) << "input '" << input << "': " << o.text;
    EXPECT_TRUE(o.has("no course sent")) << o.text;
  }
}
