#pragma once
// Writing LCM logs in tests with LCM's own log writer (no network): a
// message as an event, a ship state, a clean recording.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto::test {

template <class M>
inline void write(lcm::LogFile& log, const std::string& channel, M m, int64_t* n, int64_t stamp_us = -1) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev;
  ev.eventnum = (*n)++;
  ev.timestamp = stamp_us >= 0 ? stamp_us : *n;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(log.writeEvent(&ev), 0);
}
inline ship_state_t state(int64_t source, int64_t k, double t) {
  ship_state_t s{};
  s.seq = k;
  s.source = source;
  s.t_sim = t;
  s.heading = 0.001 * k;
  s.yaw_rate = 0.0001;
  s.speed = 8.0;
  return s;
}
/// Ticks 0..last of ship `source` every 0.1 s (END on the last), each
/// state followed by what `after(k)` writes for its tick.
template <class After>
inline void write_ticks(lcm::LogFile& log, int64_t source, int64_t last, int64_t* n, After after) {
  for (int64_t k = 0; k <= last; ++k) {
    auto s = state(source, k, k * 0.1);
    if (k == last) s.status = ship_state_t::END;
    write(log, "SHIP_STATE", s, n);
    after(k);
  }
}
/// Autopilot `source`'s command answering tick k (t_sim k x 0.1 s).
inline rudder_cmd_t command(int64_t source, int64_t k, double angle_deg) {
  rudder_cmd_t c{};
  c.seq = k;
  c.source = source;
  c.answers_seq = k;
  c.t_sim = k * 0.1;
  c.angle = angle_deg * M_PI / 180;
  return c;
}
/// A log file in the temporary folder, named for `name` and this process.
inline std::string temp_log(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("nomoto_" + name + std::to_string(getpid()) + ".lcmlog")).string();
}
/// A clean recording of 1,201 ticks (END on the last) and their commands
/// (the event numbers as log times, in us) in the temporary folder.
inline std::string clean_log(const std::string& name) {
  const std::string path = temp_log(name);
  lcm::LogFile log(path, "w");
  int64_t n = 0;
  write_ticks(log, 11, 1200, &n, [&](int64_t k) { write(log, "RUDDER_CMD", command(22, k, 10.0), &n); });
  return path;
}

}  // namespace nomoto::test
