// Recordings that never lie (HIL finding 7): a recording with injected
// traffic converts to the authoritative ship's valid ticks only, with what was
// dropped counted and why, and gap counts that cannot overflow. The log is
// written here with LCM's own log writer (no network).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>

#include "nomoto/io/csv.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/autopilot_status_v1_t.hpp"
#include "nomoto/disturbance_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_cmd_v1_t.hpp"
#include "nomoto/rudder_state_v1_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "log_util.hpp"

using namespace nomoto;
using nomoto::test::clean_log;
using nomoto::test::state;
using nomoto::test::command;
using nomoto::test::temp_log;
using nomoto::test::write;
using nomoto::test::write_ticks;

namespace {
LogReadReport read_report(const std::string& path) {
  LogReadReport rep;
  read_lcm_runs(path, Channels{}, &rep);
  return rep;
}
}  // namespace


TEST(LcmLog, InjectedTrafficIsDroppedAndCounted) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("nomoto_log_" + std::to_string(getpid()) + ".lcmlog")).string();
  const int64_t ship = 11, pilot = 22, rogue = 99;
  int64_t n = 0;
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    for (int64_t k = 0; k <= 1000; ++k) {
      write(log, "SHIP_STATE", state(ship, k, k * 0.1), &n);
      rudder_cmd_t c{};
      c.seq = k;
      c.source = pilot;
      c.answers_seq = k;
      c.t_sim = k * 0.1;
      c.angle = (k % 200 < 100 ? 10.0 : -10.0) * M_PI / 180;
      write(log, "RUDDER_CMD", c, &n);
      if (k % 10 == 0) {  // injected: a rogue ship, non-finite and impossible values, time backwards, a poisoned seq
        write(log, "SHIP_STATE", state(rogue, k, k * 0.1), &n);
        auto bad = state(ship, k + 1, NAN);
        write(log, "SHIP_STATE", bad, &n);
        auto slow = state(ship, k + 2, k * 0.1);
        slow.speed = -1;
        write(log, "SHIP_STATE", slow, &n);
        auto inf = state(ship, k + 3, k * 0.1);
        inf.heading = INFINITY;
        write(log, "SHIP_STATE", inf, &n);
        rudder_cmd_t rc = c;
        rc.source = rogue;
        rc.angle = -35 * M_PI / 180;
        write(log, "RUDDER_CMD", rc, &n);
      }
    }
    write(log, "SHIP_STATE", state(ship, int64_t(1) << 62, 50.0), &n);  // poisoned seq, time backwards
  }
  LogReadReport rep;
  const TimeSeries ts = read_lcm_log(path, Channels{}, &rep);
  EXPECT_EQ(ts.size(), 1001u);
  EXPECT_EQ(rep.ship_source, ship);
  EXPECT_EQ(rep.pilot_source, pilot);
  EXPECT_EQ(rep.kept, 1001);
  EXPECT_EQ(rep.invalid, 304);     // NaN time, speed -1, Inf heading at 101 ticks; the poisoned tick's time
  EXPECT_EQ(rep.foreign, 202);     // the rogue ship's states and commands
  EXPECT_EQ(rep.out_of_order, 0);  // (the poisoned tick: its time is not its tick x 0.1 s, invalid)
  for (size_t i = 0; i < ts.size(); ++i) {
    ASSERT_TRUE(std::isfinite(ts.heading_deg[i]) && ts.speed_mps[i] > 0) << i;
    if (i > 0) ASSERT_GT(ts.t_s[i], ts.t_s[i - 1]) << i;
    EXPECT_NEAR(std::abs(ts.rudder_cmd_deg[i]), 10.0, 1e-9) << i;  // never the rogue's -35
  }
  for (const auto& g : log_gaps(path)) {
    EXPECT_GE(g.missing, 0) << g.channel << " " << g.source;
    EXPECT_LT(g.missing, 2000) << g.channel << " " << g.source;  // no overflow from the 2^62 jump
  }
  std::filesystem::remove(path);
}


TEST(LcmLog, ARecordingThatLostDataSaysSo) {
  // Found by attack: a log cut at any byte, one corrupt event header mid-file
  // (32 of 1,201 ticks kept) or a single flipped bit (958 ticks) converted
  // with rc 0 and "nothing dropped", no word of the END tick missing or of the
  // reader stopping early. Each now says what the file lost (and convert
  // exits 6: Cli.ConvertOfACutRecordingSaysSoAndExits6).
  const std::string path = clean_log("whole");
  const auto whole = read_report(path);
  EXPECT_FALSE(whole.incomplete()) << whole.summary();
  EXPECT_NE(whole.summary().find("nothing dropped"), std::string::npos);
  const auto size = std::filesystem::file_size(path);
  std::vector<char> bytes(size);
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    ASSERT_EQ(std::fread(bytes.data(), 1, size, f), size);
    std::fclose(f);
  }
  auto write_bytes = [&](const std::vector<char>& b) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(b.data(), 1, b.size(), f);
    std::fclose(f);
  };
  // cut at bytes across the file (inside events and between them)
  for (size_t cut : {size / 7, size / 3, size / 2 + 5, size - 10}) {
    write_bytes(std::vector<char>(bytes.begin(), bytes.begin() + static_cast<long>(cut)));
    const auto rep = read_report(path);
    EXPECT_TRUE(rep.incomplete()) << "cut at " << cut << ": " << rep.summary();
    EXPECT_EQ(rep.summary().find("nothing dropped"), std::string::npos) << rep.summary();
  }
  // a corrupt event header mid-file: its sync word overwritten
  {
    auto b = bytes;
    const char sync[4] = {'\xED', '\xA1', '\xDA', '\x01'};
    size_t at = size / 2, hits = 0;
    for (; at + 4 < size; ++at)
      if (std::equal(sync, sync + 4, b.begin() + static_cast<long>(at)) && ++hits == 1) break;
    ASSERT_LT(at + 4, size);
    b[at] = 0;
    write_bytes(b);
    const auto rep = read_report(path);
    EXPECT_TRUE(rep.incomplete()) << rep.summary();
  }
  // one flipped bit in an event's data length (the byte after the sync word,
  // event number and timestamp: offset 4 + 8 + 8 + 4 of channel length)
  {
    auto b = bytes;
    const char sync[4] = {'\xED', '\xA1', '\xDA', '\x01'};
    size_t at = size / 3;
    for (; at + 4 < size; ++at)
      if (std::equal(sync, sync + 4, b.begin() + static_cast<long>(at))) break;
    ASSERT_LT(at + 30, size);
    b[at + 4 + 8 + 8 + 4 + 1] ^= 0x10;  // the data length's second byte
    write_bytes(b);
    const auto rep = read_report(path);
    EXPECT_TRUE(rep.incomplete()) << rep.summary();
  }
  std::filesystem::remove(path);
}


TEST(LcmLog, ATickWithoutItsCommandHasAnEmptyCommandNeverZero) {
  // Found by attack: a tick whose RUDDER_CMD the recording lost read as
  // rudder_cmd 0.0 (the true value 10): a made-up number in the data. Now
  // it is NaN, written as an empty cell, counted, and read back as such.
  const std::string path = temp_log("nocmd");
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    write_ticks(log, 11, 300, &n, [&](int64_t k) {
      if (k != 0 && k != 150) write(log, "RUDDER_CMD", command(22, k, 10.0), &n);  // 0 and 150 lost
    });
  }
  LogReadReport rep;
  const TimeSeries ts = read_lcm_log(path, Channels{}, &rep);
  ASSERT_EQ(ts.size(), 301u);
  EXPECT_EQ(rep.commands_missing, 2);
  EXPECT_NE(rep.summary().find("2 ticks without the command"), std::string::npos) << rep.summary();
  for (size_t i = 0; i < ts.size(); ++i) {
    if (i == 0 || i == 150) EXPECT_TRUE(std::isnan(ts.rudder_cmd_deg[i])) << i << " " << ts.rudder_cmd_deg[i];
    else EXPECT_NEAR(ts.rudder_cmd_deg[i], 10.0, 1e-9) << i;
  }
  // the CSV leaves the cell empty, and reads it back as not recorded
  const std::string csv = to_csv(ts);
  const size_t row150 = csv.find("\n15.000000,");
  ASSERT_NE(row150, std::string::npos);
  EXPECT_EQ(csv.substr(row150, 13), "\n15.000000,,0") << csv.substr(row150, 40);
  const TimeSeries back = parse_csv(csv, "x.csv");
  EXPECT_EQ(back.rudder_cmd_missing(), 2u);
  EXPECT_FALSE(back.rudder_cmd_complete());
  EXPECT_NEAR(back.rudder_cmd_deg[151], 10.0, 1e-9);
  // without a rudder_deg column an empty command leaves nothing to drive a model: refused, naming the line
  try {
    parse_csv("t_s,rudder_cmd_deg,heading_deg\n0,1,0\n0.1,,0\n", "y.csv");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("y.csv line 3, column rudder_cmd_deg: empty"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(LcmLog, AWallClockSteppedBackMidRunLosesNothing) {
  // Found by attack: the recorder's wall clock stepped back 1 h mid-run sent
  // 601 commands to "other sources"; in a restart log a step of -10 s
  // dropped a whole run. The log's order and a clock that never goes back
  // now decide, never the wall clock alone.
  const std::string path = temp_log("clock");
  const int64_t t0 = 1700000000000000;  // us since the epoch
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    for (int64_t k = 0; k <= 1200; ++k) {
      const int64_t at = t0 + k * 1000 - (k >= 600 ? int64_t(3600) * 1000000 : 0);  // 1 ms a tick; -1 h at 600
      auto s = state(11, k, k * 0.1);
      if (k == 1200) s.status = ship_state_t::END;
      write(log, "SHIP_STATE", s, &n, at);
      write(log, "RUDDER_CMD", command(22, k, k < 900 ? 10.0 : -10.0), &n, at + 100);
    }
  }
  LogReadReport rep;
  const TimeSeries ts = read_lcm_log(path, Channels{}, &rep);
  ASSERT_EQ(ts.size(), 1201u) << rep.summary();
  EXPECT_EQ(rep.foreign, 0) << rep.summary();
  EXPECT_EQ(rep.commands_missing, 0) << rep.summary();
  for (size_t i = 0; i < ts.size(); ++i) ASSERT_NEAR(ts.rudder_cmd_deg[i], i < 900 ? 10.0 : -10.0, 1e-9) << i;

  // a restart log: the ship's first run stops at tick 500, 2 s later a new
  // ship process runs from tick 0, and at the restart the clock steps back 10 s
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    for (int64_t k = 0; k <= 500; ++k) {
      write(log, "SHIP_STATE", state(11, k, k * 0.1), &n, t0 + k * 100000);
      write(log, "RUDDER_CMD", command(22, k, 10.0), &n, t0 + k * 100000 + 100);
    }
    const int64_t t1 = t0 + 500 * 100000 + 2000000 - 10000000;  // 2 s later, the clock 10 s back
    for (int64_t k = 0; k <= 800; ++k) {
      auto s = state(12, k, k * 0.1);
      if (k == 0) s.status = ship_state_t::RESTART;
      if (k == 800) s.status = ship_state_t::END;
      write(log, "SHIP_STATE", s, &n, t1 + k * 100000);
      write(log, "RUDDER_CMD", command(22, k, -5.0), &n, t1 + k * 100000 + 100);
    }
  }
  const auto runs = read_lcm_runs(path, Channels{}, &rep);
  ASSERT_EQ(runs.size(), 2u) << rep.summary();
  EXPECT_EQ(runs[0].series.size(), 501u);
  EXPECT_EQ(runs[1].series.size(), 801u);
  EXPECT_TRUE(runs[1].restart);
  EXPECT_EQ(rep.foreign, 0) << rep.summary();
  EXPECT_EQ(rep.commands_missing, 0) << rep.summary();
  for (double c : runs[1].series.rudder_cmd_deg) ASSERT_NEAR(c, -5.0, 1e-9);
  std::filesystem::remove(path);
}

TEST(LcmLog, ARecordingMadeBeforeAnswersNamedTheirShipStillReads) {
  // RUDDER_CMD, RUDDER_STATE and AUTOPILOT_STATUS gained answers_source (the
  // ship answered), which changes their LCM fingerprints: a recording made
  // before is read through the types as they were (lcmtypes/legacy), never
  // taken for undecodable traffic.
  const std::string path = temp_log("v1");
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    write_ticks(log, 11, 100, &n, [&](int64_t k) {
      rudder_cmd_v1_t c{};
      c.seq = k, c.source = 22, c.answers_seq = k, c.t_sim = k * 0.1, c.angle = -7 * M_PI / 180, c.law = "pid";
      write(log, "RUDDER_CMD", c, &n);
      rudder_state_v1_t r{};
      r.seq = k, r.source = 33, r.answers_seq = k, r.t_sim = k * 0.1;
      write(log, "RUDDER_STATE", r, &n);
      autopilot_status_v1_t a{};
      a.seq = k, a.source = 22, a.answers_seq = k, a.law = "pid";
      write(log, "AUTOPILOT_STATUS", a, &n);
    });
  }
  LogReadReport rep;
  const TimeSeries ts = read_lcm_log(path, Channels{}, &rep);
  ASSERT_EQ(ts.size(), 101u);
  EXPECT_EQ(rep.invalid, 0) << rep.summary();
  EXPECT_EQ(rep.commands_missing, 0) << rep.summary();
  for (double c : ts.rudder_cmd_deg) ASSERT_NEAR(c, -7.0, 1e-9);
  for (const auto& g : log_gaps(path)) EXPECT_EQ(g.undecodable, 0) << g.channel;
  std::filesystem::remove(path);
}

TEST(LcmLog, TheShipsOfTheLoopAreTheOnesItAnswered) {
  // Two ships started together: B's states were logged first, but the loop
  // answered A (commands name the ship they answer) while B waited at its
  // tick 0, then B. The runs are A then B, each with its own commands; a
  // ship nobody answered is foreign, however many states it sent.
  const std::string path = temp_log("answered");
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    auto cmd = [](int64_t ship, int64_t k, double deg) {
      rudder_cmd_t c = command(22, k, deg);
      c.answers_source = ship;
      return c;
    };
    for (int64_t k = 0; k <= 300; ++k) {
      write(log, "SHIP_STATE", state(12, 0, 0.0), &n);  // B, waiting (repeats of its tick 0)
      auto a = state(11, k, k * 0.1);
      if (k == 300) a.status = ship_state_t::END;
      write(log, "SHIP_STATE", a, &n);
      write(log, "RUDDER_CMD", cmd(11, k, 10.0), &n);
      for (int i = 0; i < 10; ++i) write(log, "SHIP_STATE", state(99, k, k * 0.1), &n);  // nobody answers it
    }
    for (int64_t k = 0; k <= 200; ++k) {
      auto b = state(12, k, k * 0.1);
      if (k == 200) b.status = ship_state_t::END;
      write(log, "SHIP_STATE", b, &n);
      write(log, "RUDDER_CMD", cmd(12, k, -3.0), &n);
    }
  }
  LogReadReport rep;
  const auto runs = read_lcm_runs(path, Channels{}, &rep);
  ASSERT_EQ(runs.size(), 2u) << rep.summary();
  EXPECT_EQ(runs[0].ship_source, 11);
  EXPECT_EQ(runs[1].ship_source, 12);
  ASSERT_EQ(runs[0].series.size(), 301u);
  ASSERT_EQ(runs[1].series.size(), 201u);
  for (double c : runs[0].series.rudder_cmd_deg) ASSERT_NEAR(c, 10.0, 1e-9);
  for (double c : runs[1].series.rudder_cmd_deg) ASSERT_NEAR(c, -3.0, 1e-9);
  EXPECT_EQ(rep.foreign, 3010) << rep.summary();  // the unanswered ship's states
  std::filesystem::remove(path);
}

TEST(LcmLog, AForeignSeawayIsCountedNotSilentlyIgnored) {
  // Found by attack: DISTURBANCE from a source that is no ship of the loop
  // was ignored but never counted ("nothing dropped").
  const std::string path = temp_log("foreign_sea");
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    write_ticks(log, 11, 100, &n, [&](int64_t k) {
      write(log, "RUDDER_CMD", command(22, k, 5.0), &n);
      disturbance_t d{};
      d.seq = k % 3;  // a forged seaway, and repeated ticks
      d.source = 99;
      d.total = d.wave = 0.1;
      write(log, "DISTURBANCE", d, &n);
    });
  }
  LogReadReport rep;
  const TimeSeries ts = read_lcm_log(path, Channels{}, &rep);
  EXPECT_EQ(ts.size(), 101u);
  EXPECT_FALSE(ts.has_disturbance());
  EXPECT_EQ(rep.foreign, 101) << rep.summary();
  EXPECT_EQ(rep.summary().find("nothing dropped"), std::string::npos) << rep.summary();
  std::filesystem::remove(path);
}
