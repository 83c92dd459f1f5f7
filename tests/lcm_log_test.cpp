// Recordings that never lie (HIL finding 7): a recording with injected
// traffic converts to the authoritative ship's valid ticks only, with what was
// dropped counted and why, and gap counts that cannot overflow. The log is
// written here with LCM's own log writer (no network).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>

#include "nomoto/lcm/log.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "log_util.hpp"

using namespace nomoto;
using nomoto::test::clean_log;
using nomoto::test::state;
using nomoto::test::write;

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
  EXPECT_EQ(rep.invalid, 303);     // NaN time, speed -1, Inf heading at 101 ticks
  EXPECT_EQ(rep.foreign, 202);     // the rogue ship's states and commands
  EXPECT_EQ(rep.out_of_order, 1);  // the poisoned tick goes back in time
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
