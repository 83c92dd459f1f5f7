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

using namespace nomoto;

namespace {
template <class M>
void write(lcm::LogFile& log, const std::string& channel, M m, int64_t* n) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev;
  ev.eventnum = (*n)++;
  ev.timestamp = *n;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(log.writeEvent(&ev), 0);
}
ship_state_t state(int64_t source, int64_t k, double t) {
  ship_state_t s{};
  s.seq = k;
  s.source = source;
  s.t_sim = t;
  s.heading = 0.001 * k;
  s.yaw_rate = 0.0001;
  s.speed = 8.0;
  return s;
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
