#include "nomoto/lcm/log.hpp"

#include "nomoto/io/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <stdexcept>

#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto {
namespace {
constexpr double kDeg = 180.0 / M_PI;

template <class M>
bool decode(const lcm::LogEvent* ev, M* m) {
  return m->decode(ev->data, 0, ev->datalen) >= 0;
}

lcm::LogFile open_log(const std::string& path) {
  std::ifstream probe(path);
  if (!probe) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (!is_lcm_log(path)) throw std::runtime_error("cannot read LCM log " + path + ": not an LCM log file");
  return lcm::LogFile(path, "r");
}
}  // namespace

bool is_lcm_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  // LCM log events start with the sync word 0xEDA1DA01 (big-endian)
  return in.gcount() == 4 && magic[0] == 0xED && magic[1] == 0xA1 && magic[2] == 0xDA && magic[3] == 0x01;
}

TimeSeries read_lcm_log(const std::string& path, const Channels& ch) {
  lcm::LogFile log = open_log(path);
  if (!log.good()) throw std::runtime_error("cannot open LCM log " + path);
  std::map<int64_t, ship_state_t> states;
  std::map<int64_t, double> cmds;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == ch.ship_state) {
      ship_state_t m;
      if (decode(ev, &m)) states.emplace(m.seq, m);  // first of any repeats
    } else if (ev->channel == ch.rudder_cmd) {
      rudder_cmd_t m;
      if (decode(ev, &m) && m.answers_seq >= 0) cmds[m.answers_seq] = m.angle;
    }
  }
  if (states.empty()) throw std::runtime_error("LCM log " + path + " holds no " + ch.ship_state + " messages");
  TimeSeries ts;
  ts.source = path;
  double last_cmd = NAN;
  for (const auto& [k, s] : states) {
    auto c = cmds.find(k);
    if (c != cmds.end()) last_cmd = c->second;
    ts.t_s.push_back(s.t_sim);
    ts.rudder_cmd_deg.push_back(std::isfinite(last_cmd) ? last_cmd * kDeg : 0.0);
    ts.rudder_deg.push_back(s.rudder * kDeg);
    ts.heading_deg.push_back(s.heading * kDeg);
    ts.yaw_rate_degps.push_back(s.yaw_rate * kDeg);
    ts.speed_mps.push_back(s.speed);
  }
  return ts;
}

TimeSeries read_series(const std::string& path) {
  std::ifstream probe(path);
  if (!probe) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (is_lcm_log(path)) return read_lcm_log(path);
  return read_csv(path);
}

std::vector<StreamGaps> log_gaps(const std::string& path, const Channels& ch) {
  lcm::LogFile log = open_log(path);
  std::map<std::pair<std::string, int64_t>, StreamGaps> streams;
  std::map<std::pair<std::string, int64_t>, int64_t> last;
  std::map<std::string, long> bad;
  auto note = [&](const std::string& channel, int64_t source, int64_t seq) {
    auto key = std::make_pair(channel, source);
    auto& g = streams[key];
    if (g.messages == 0) {
      g.channel = channel;
      g.source = source;
      g.first_seq = seq;
    } else {
      const int64_t prev = last[key];
      if (seq == prev) ++g.repeats;
      else if (seq > prev + 1) g.missing += static_cast<long>(seq - prev - 1);
    }
    last[key] = std::max(seq, g.messages ? last[key] : seq);
    g.last_seq = last[key];
    ++g.messages;
  };
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    // decodes the event as message type M and notes its stream; false if it is not an M
    auto track = [&](auto as_type) {
      decltype(as_type) m;
      if (!decode(ev, &m)) return false;
      note(ev->channel, m.source, m.seq);
      return true;
    };
    bool ok = true;
    if (ev->channel == ch.ship_state) ok = track(ship_state_t{});
    else if (ev->channel == ch.rudder_cmd) ok = track(rudder_cmd_t{});
    else if (ev->channel == ch.rudder_state) ok = track(rudder_state_t{});
    else if (ev->channel == ch.autopilot_status) ok = track(autopilot_status_t{});
    else if (ev->channel == ch.heading_setpoint) ok = track(heading_setpoint_t{});
    if (!ok) ++bad[ev->channel];
  }
  std::vector<StreamGaps> out;
  for (auto& [k, g] : streams) {
    g.undecodable = bad.count(g.channel) ? bad[g.channel] : 0;
    out.push_back(g);
  }
  return out;
}

}  // namespace nomoto
