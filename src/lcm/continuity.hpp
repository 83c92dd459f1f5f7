#pragma once
// Physics bounds a message (HIL): the checks of what a message may say,
// beside the take-over rule (node_util.hpp) of who may speak. Private to
// src/lcm/.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>

#include "node_util.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto::lcm_node {

/// A number for a log line, 4 significant digits.
inline std::string num4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

/// Whether a RUDDER_STATE is one a gear of `rate` [rad/s] could have
/// reported (HIL finding: a rudder that moved 35 deg in one 0.1 s tick, the
/// gear's rate 2.32 deg/s, was taken and recorded; a foreign state heard
/// first at start-up began the run at 35 deg). From the same source's last
/// state the rudder moves no faster than the rate (with half again, one tick
/// and kSlackDeg of slack), on ship time in lockstep and on the publisher's
/// stamps or the arrival in realtime; a source first heard before the run
/// starts at rest unless it answered ticks of a running loop (a restarted
/// ship), and one first heard during the run starts near the rudder the
/// ship has (a restarted gear takes the ship's rudder).
class RudderContinuity {
 public:
  RudderContinuity(double rate_radps, double dt, double timeout_s, bool lockstep)
      : rate_(rate_radps), dt_(dt), timeout_(timeout_s), lockstep_(lockstep) {}
  /// Empty when plausible, else why not (for the log line). `run_begun`:
  /// the ship has begun its run, with its rudder at `rudder_now` [rad].
  std::string check(const rudder_state_t& m, bool run_begun, double rudder_now) {
    if (!(rate_ > 0) || !std::isfinite(rate_)) return {};
    const double slack = kSlackDeg * kRad, now = mono_s();
    double from = 0.0, allowed = INFINITY;
    const char* since = "";
    auto it = seen_.find(m.source);
    if (it != seen_.end()) {
      const Seen& p = it->second;
      const double span = lockstep_ ? std::max(0.0, m.t_sim - p.t_sim)
                                    : std::max({0.0, (m.utime - p.utime) * 1e-6, now - p.heard});
      from = p.angle, allowed = rate_ * (1.5 * span + dt_) + slack, since = "its last state";
    } else if (!run_begun) {
      if (m.answers_seq < 0) allowed = slack, since = "rest (a gear that answered no tick)";
    } else {
      from = rudder_now;
      allowed = rate_ * (3 * timeout_ + dt_) + slack, since = "the ship's rudder (a source new in the run)";
    }
    if (std::abs(m.angle - from) > allowed) {
      char b[256];
      std::snprintf(b, sizeof b, "the rudder at %.2f deg, %.2f deg from %s, at most %.2f deg at the gear's rate %.2f deg/s",
                    m.angle / kRad, std::abs(m.angle - from) / kRad, since, allowed / kRad, rate_ / kRad);
      return b;
    }
    make_room_for(seen_, m.source, kMaxSources);
    seen_[m.source] = Seen{m.angle, m.t_sim, m.utime, now};
    return {};
  }
  static constexpr double kSlackDeg = 0.25;
  static constexpr size_t kMaxSources = 64;

 private:
  struct Seen {
    double angle, t_sim;
    int64_t utime;
    double heard;  // monotonic
  };
  double rate_, dt_, timeout_;
  bool lockstep_;
  std::map<int64_t, Seen> seen_;  // the last plausible rudder state of each source
};

/// Whether a SHIP_STATE could follow the same source's last one (HIL
/// finding: physics bounds a message). Per source: its ship time is its
/// tick times its own tick length (the contract t_sim = k dt, the tick
/// length learned from its first state past tick 0), so a time far ahead of
/// the run is refused; and its heading moves no more than the faster of the
/// two yaw rates reported allows, with 2 deg/s and 15 deg of slack (sensor
/// noise of a few degrees must never stall a lockstep loop, whose repeat of
/// a refused state would be refused again), so a copied source with a
/// jumped heading is refused.
/// A source's first state is taken as it comes (the take-over rule decides
/// who may speak). At most kMaxSources sources are remembered.
class ShipStateContinuity {
 public:
  /// Empty when plausible, else why not (for the log line).
  std::string check(const ship_state_t& m) {
    auto it = seen_.find(m.source);
    if (it != seen_.end()) {
      Seen& p = it->second;
      if (m.seq > 0 && p.dt > 0 && std::abs(m.t_sim - m.seq * p.dt) > 1e-6 * (1 + m.t_sim))
        return "its time " + num4(m.t_sim) + " s is not its tick " + std::to_string(m.seq) + " x its tick of " +
               num4(p.dt) + " s";
      const double span = std::abs(m.t_sim - p.t_sim);
      const double allowed = (std::max(std::abs(m.yaw_rate), std::abs(p.yaw_rate)) + kSlackRateRadps) * span + kSlackRad;
      if (std::abs(m.heading - p.heading) > allowed)
        return "its heading jumped " + num4(std::abs(m.heading - p.heading) / kRad) + " deg in " + num4(span) +
               " s (at most " + num4(allowed / kRad) + " deg at its yaw rates)";
    }
    make_room_for(seen_, m.source, kMaxSources);
    Seen& s = seen_[m.source];
    s.heard = mono_s();
    if (s.dt <= 0 && m.seq > 0 && m.t_sim > 0) s.dt = m.t_sim / m.seq;
    s.t_sim = m.t_sim, s.heading = m.heading, s.yaw_rate = m.yaw_rate;
    return {};
  }
  static constexpr size_t kMaxSources = 64;
  static constexpr double kSlackRateRadps = 2.0 * kRad, kSlackRad = 15.0 * kRad;

 private:
  struct Seen {
    double t_sim = 0, heading = 0, yaw_rate = 0, dt = 0;
    double heard = 0;  // monotonic
  };
  std::map<int64_t, Seen> seen_;
};

/// Logs a message refused by a check above (rate-limited: worth_a_line),
/// counting it in `count`.
template <class M>
void say_refused(const char* who, const std::string& channel, const M& m, const std::string& why, long* count) {
  if (worth_a_line(++*count))
    std::fprintf(stderr, "%s: rejected %s seq %lld from source %lld: %s; %ld so far\n", who, channel.c_str(),
                 (long long)m.seq, (long long)m.source, why.c_str(), *count);
}

}  // namespace nomoto::lcm_node
