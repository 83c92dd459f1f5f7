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
/// A clean recording of 1,201 ticks (END on the last) and their commands
/// (the event numbers as log times, in us) in the temporary folder.
inline std::string clean_log(const std::string& name) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("nomoto_" + name + std::to_string(getpid()) + ".lcmlog")).string();
  lcm::LogFile log(path, "w");
  int64_t n = 0;
  for (int64_t k = 0; k <= 1200; ++k) {
    auto s = state(11, k, k * 0.1);
    if (k == 1200) s.status = ship_state_t::END;
    write(log, "SHIP_STATE", s, &n);
    rudder_cmd_t c{};
    c.seq = k;
    c.source = 22;
    c.answers_seq = k;
    c.t_sim = k * 0.1;
    c.angle = 10.0 * M_PI / 180;
    write(log, "RUDDER_CMD", c, &n);
  }
  return path;
}

}  // namespace nomoto::test
