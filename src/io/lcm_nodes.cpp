#include "nomoto/io/lcm_nodes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <random>
#include <thread>
#include <vector>

#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/pilot/autopilot.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "nomoto/recorder_ack_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/sim/ship_sim.hpp"

namespace nomoto {
namespace {

std::atomic<bool> g_stop{false};
constexpr double kRad = M_PI / 180.0;

double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int64_t new_source_id() {
  std::random_device rd;
  return (static_cast<int64_t>(rd()) << 31) ^ static_cast<int64_t>(rd()) ^ wall_utime();
}

struct Rejects {
  int nonfinite = 0, range = 0, type = 0, order = 0;
  int total() const { return nonfinite + range + type + order; }
};

enum class Verdict { kOk, kNonFinite, kRange };

bool finite_all(std::initializer_list<double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

/// A validated subscription: decodes raw buffers itself so that a wrong type
/// (fingerprint mismatch) is counted, checks values and sequence numbers, and
/// queues what it accepts. Never uses a rejected message.
template <class M>
class Inbox {
 public:
  using Check = std::function<Verdict(const M&)>;
  Inbox(lcm::LCM& lcm, const std::string& channel, Check check, Rejects& rejects, bool allow_repeat = false)
      : check_(std::move(check)), rejects_(rejects), channel_(channel), allow_repeat_(allow_repeat) {
    auto* sub = lcm.subscribe(channel, &Inbox::handle, this);
    sub->setQueueCapacity(100000);
  }
  bool pop(M* out) {
    if (queue_.empty()) return false;
    *out = queue_.front();
    queue_.pop_front();
    return true;
  }
  double last_accept_mono() const { return last_accept_; }
  bool any() const { return last_accept_ > 0; }

 private:
  void handle(const lcm::ReceiveBuffer* rbuf, const std::string& /*chan*/) {
    M m;
    if (m.decode(rbuf->data, 0, rbuf->data_size) < 0) {
      ++rejects_.type;
      std::fprintf(stderr, "rejected a message on %s: not a %s (wrong type or fingerprint)\n", channel_.c_str(),
                   M::getTypeName());
      return;
    }
    const Verdict v = check_(m);
    if (v == Verdict::kNonFinite) {
      ++rejects_.nonfinite;
      std::fprintf(stderr, "rejected %s seq %lld: non-finite value\n", channel_.c_str(), (long long)m.seq);
      return;
    }
    if (v == Verdict::kRange) {
      ++rejects_.range;
      std::fprintf(stderr, "rejected %s seq %lld: value out of range\n", channel_.c_str(), (long long)m.seq);
      return;
    }
    if (have_ && m.source == last_source_) {
      const bool repeat_ok = allow_repeat_ && m.seq == last_seq_ && is_repeat(m);
      if (m.seq <= last_seq_ && !repeat_ok) {
        ++rejects_.order;
        std::fprintf(stderr, "rejected %s seq %lld: duplicated or out of order (last %lld)\n", channel_.c_str(),
                     (long long)m.seq, (long long)last_seq_);
        return;
      }
    }
    have_ = true;
    last_source_ = m.source;
    last_seq_ = m.seq;
    last_accept_ = mono_s();
    queue_.push_back(m);
  }
  static bool is_repeat(const M& m) {
    if constexpr (std::is_same_v<M, ship_state_t>) return (m.status & ship_state_t::REPEAT) != 0;
    return false;
  }

  Check check_;
  Rejects& rejects_;
  std::string channel_;
  bool allow_repeat_;
  bool have_ = false;
  int64_t last_source_ = 0, last_seq_ = -1;
  double last_accept_ = 0.0;
  std::deque<M> queue_;
};

/// True when the LCM instance opened; else says so on stderr for `who`.
bool opened(lcm::LCM& lcm, const char* who, const std::string& url) {
  if (lcm.good()) return true;
  std::fprintf(stderr, "%s: cannot open LCM (url '%s')\n", who, url.c_str());
  return false;
}

/// Waits up to `seconds`, handling LCM messages as they come.
void pump(lcm::LCM& lcm, double seconds) {
  const int ms = std::max(0, static_cast<int>(seconds * 1000.0));
  lcm.handleTimeout(ms);
}

/// Handles every message already waiting, without blocking.
void drain(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

struct Latency {
  std::vector<double> us;
  void report(const std::string& file, long missed, long late, long ticks) const {
    if (us.empty()) {
      std::fprintf(stderr, "ship: no loop latency measured\n");
      return;
    }
    std::vector<double> s = us;
    std::sort(s.begin(), s.end());
    auto q = [&](double p) { return s[std::min(s.size() - 1, static_cast<size_t>(p * (s.size() - 1) + 0.5))]; };
    std::fprintf(stderr,
                 "ship: loop latency over %zu ticks: p50 %.0f us, p99 %.0f us, max %.0f us; missed ticks %ld, late "
                 "(> 1 ms) %ld of %ld\n",
                 s.size(), q(0.5), q(0.99), s.back(), missed, late, ticks);
    if (!file.empty()) {
      std::ofstream out(file);
      for (double v : us) out << v << "\n";
    }
  }
};

}  // namespace

void request_stop() { g_stop.store(true); }
bool stop_requested() { return g_stop.load(); }

long long wall_utime() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

// ---------------------------------------------------------------------------
// ship

int run_ship_node(const Ship& ship, const ShipNodeOptions& o) {
  if (!(ship.speed_mps > 0.0)) {
    std::fprintf(stderr, "ship: the ship needs speed_mps (SHIP_STATE carries the speed; autopilots reject speed <= 0)\n");
    return kExitBadInput;
  }
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "ship", o.common.lcm_url)) return kExitLcm;
  const auto& ch = o.common.channels;
  const bool lockstep = o.common.clock == Clock::kLockstep;
  const double max_rad = ship.gear.max_deg * kRad;
  Rejects rejects;
  Inbox<rudder_state_t> rudder(
      lcm, ch.rudder_state,
      [&](const rudder_state_t& m) {
        if (!finite_all({m.angle, m.rate, m.commanded, m.target, m.t_sim})) return Verdict::kNonFinite;
        const double lim = max_rad * (1 + 1e-9);
        if (std::abs(m.angle) > lim || std::abs(m.commanded) > lim || std::abs(m.target) > lim ||
            std::abs(m.rate) > 1e4 * kRad)
          return Verdict::kRange;
        return Verdict::kOk;
      },
      rejects);
  // The autopilot's status tells the ship, at start, that the autopilot is there.
  bool pilot_seen = false;
  struct Seen {
    bool* flag;
    void handle(const lcm::ReceiveBuffer*, const std::string&) { *flag = true; }
  } seen{&pilot_seen};
  lcm.subscribe(ch.autopilot_status, &Seen::handle, &seen);
  Inbox<recorder_ack_t> acks(
      lcm, ch.recorder_ack, [](const recorder_ack_t&) { return Verdict::kOk; }, rejects);
  int64_t acked = -1;

  // The rudder as the ship sees it: a replica of the gear, following each
  // RUDDER_STATE and extrapolating it until the next (the same SteeringGear
  // the in-process loop steers with). The measurements pass the same Sensors.
  SteeringGear rudder_gear(effective_gear(ship));
  Sensors sensors(ship.model.sensor_delay_s(ship.params));
  ShipSimulator sim(ship, o.integrator);
  sim.start(0.0, o.heading0_deg * kRad, 0.0, 0.0, std::make_shared<SegmentSource>(rudder_gear.segment()));
  double t_tick = 0.0;  // ship time of the current tick, k dt
  ShipState meas;       // the measurement of the current tick
  auto measure = [&](long k) {
    t_tick = k * o.common.dt;
    ShipState truth = sim.state();
    truth.t = t_tick;
    meas = sensors.measure(truth);
  };
  measure(0);
  const int64_t source = new_source_id();
  const long last_k = std::lround(std::floor(o.duration_s / o.common.dt + 1e-9));
  int64_t pub_seq = 0;
  int32_t rejected_reported = 0;

  auto publish = [&](long k, int32_t extra) {
    ship_state_t m{};
    m.utime = wall_utime();
    m.seq = k;
    m.source = source;
    m.t_sim = t_tick;
    m.heading = meas.psi;
    m.yaw_rate = meas.r;
    m.speed = ship.speed_mps;
    m.rudder = rudder_gear.angle(t_tick);
    m.rudder_at_limit = rudder_gear.at_limit(t_tick);
    m.rejected = rejects.total();
    m.status = extra | (lockstep ? ship_state_t::LOCKSTEP : 0);
    if (rejects.total() > rejected_reported) m.status |= ship_state_t::REJECTED_INPUT;
    rejected_reported = rejects.total();
    if (k == last_k) m.status |= ship_state_t::END;
    lcm.publish(ch.ship_state, &m);
    ++pub_seq;
  };
  // Apply a rudder state as the rudder's motion from the ship's current time.
  // A state predicting the motion already in force changes nothing (no re-init).
  auto apply = [&](const rudder_state_t& m) {
    RudderReport r;
    r.t = t_tick;
    r.angle = m.angle;
    r.rate = m.rate;
    r.commanded = m.commanded;
    r.target = m.target;
    r.flags = static_cast<uint32_t>(m.limit_flags);
    if (rudder_gear.follow(r)) sim.set_rudder(std::make_shared<SegmentSource>(rudder_gear.segment()));
  };
  auto fail = [&](const SolverError& e) {
    std::fprintf(stderr, "ship: solver error: %s\n", e.what());
    publish(std::lround(t_tick / o.common.dt), ship_state_t::SOLVER_ERROR | ship_state_t::END);
    return kExitSolver;
  };

  std::fprintf(stderr, "ship: %s, %s clock, dt %g s, %ld ticks\n", ship.name.c_str(), lockstep ? "lockstep" : "realtime",
               o.common.dt, last_k + 1);
  if (lockstep) {
    const double t_start = mono_s();
    while (!(pilot_seen && rudder.any() && (!o.wait_recorder || acks.any())) &&
           mono_s() - t_start < o.startup_wait_s && !stop_requested()) {
      pump(lcm, 0.05);
      rudder_state_t tmp;
      while (rudder.pop(&tmp)) {
      }
      recorder_ack_t a;
      while (acks.pop(&a)) acked = std::max(acked, a.acked_seq);
    }
    const double t0 = mono_s();
    long k = 0;
    for (; k <= last_k && !stop_requested(); ++k) {
      try {
        if (k > 0) {
          sim.advance_to(k * o.common.dt);
          measure(k);
        }
      } catch (const SolverError& e) {
        return fail(e);
      }
      if (o.max_rate_hz > 0.0) {
        const double due = t0 + k / o.max_rate_hz;
        const double wait = due - mono_s();
        if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      }
      publish(k, 0);
      double last_pub = mono_s();
      const double wait_start = last_pub;
      bool answered = false;
      auto done = [&]() { return answered && (!o.wait_recorder || acked >= k); };
      while (!done() && !stop_requested()) {
        rudder_state_t m;
        while (!answered && rudder.pop(&m)) {
          if (m.answers_seq == k) {
            apply(m);
            answered = true;
          }
        }
        recorder_ack_t a;
        while (acks.pop(&a)) acked = std::max(acked, a.acked_seq);
        if (done()) break;
        pump(lcm, 0.05);
        if (mono_s() - wait_start > o.max_wait_s) {
          std::fprintf(stderr, "ship: error: tick %ld unanswered for %.0f s: giving up (is a process down, or does "
                       "it reject this state?)\n", k, o.max_wait_s);
          return kExitNoAnswer;
        }
        if (mono_s() - last_pub > o.common.timeout_s) {
          std::fprintf(stderr, "ship: no %s for tick %ld within %.1f s: publishing it again\n",
                       answered ? "RECORDER_ACK" : "RUDDER_STATE answering it", k, o.common.timeout_s);
          publish(k, ship_state_t::REPEAT | ship_state_t::STALE_INPUT);
          last_pub = mono_s();
        }
      }
    }
    const double wall = mono_s() - t0;
    if (k <= last_k) {
      std::fprintf(stderr, "ship: stopped at tick %ld of %ld\n", k, last_k);
      return kExitOk;
    }
    std::fprintf(stderr, "ship: lockstep done: %ld steps in %.3f s (%.0f steps/s), %d messages rejected\n", last_k + 1,
                 wall, (last_k + 1) / wall, rejects.total());
    return kExitOk;
  }

  // realtime
  Latency lat;
  std::vector<double> pub_time(last_k + 1, 0.0);
  std::vector<char> answered(last_k + 1, 0);
  long missed = 0, late = 0;
  const double t0 = mono_s() + 0.05;
  for (long k = 0; k <= last_k && !stop_requested(); ++k) {
    const double due = t0 + k * o.common.dt;
    // wait for the tick, applying rudder states as they arrive
    for (;;) {
      rudder_state_t m;
      while (rudder.pop(&m)) {
        if (m.answers_seq >= 0 && m.answers_seq < static_cast<int64_t>(pub_time.size()) && !answered[m.answers_seq] &&
            pub_time[m.answers_seq] > 0) {
          answered[m.answers_seq] = 1;
          lat.us.push_back((mono_s() - pub_time[m.answers_seq]) * 1e6);
        }
        apply(m);
      }
      const double left = due - mono_s();
      if (left <= 0) break;
      pump(lcm, std::min(left, 0.01));
    }
    const double lateness = mono_s() - due;
    if (lateness > o.common.dt) missed += static_cast<long>(lateness / o.common.dt);
    if (lateness > 1e-3) ++late;
    try {
      if (k > 0) {
        sim.advance_to(k * o.common.dt);
        measure(k);
      }
    } catch (const SolverError& e) {
      return fail(e);
    }
    const bool stale = k > 0 && (!rudder.any() || mono_s() - rudder.last_accept_mono() > o.common.timeout_s);
    pub_time[k] = mono_s();
    publish(k, stale ? ship_state_t::STALE_INPUT : 0);
  }
  // give the last answer a moment, then report
  const double end = mono_s() + 0.2;
  while (mono_s() < end) {
    pump(lcm, 0.02);
    rudder_state_t m;
    while (rudder.pop(&m))
      if (m.answers_seq >= 0 && m.answers_seq <= last_k && !answered[m.answers_seq]) {
        answered[m.answers_seq] = 1;
        lat.us.push_back((mono_s() - pub_time[m.answers_seq]) * 1e6);
      }
  }
  lat.report(o.latency_file, missed, late, last_k + 1);
  return kExitOk;
}

// ---------------------------------------------------------------------------
// steering gear

int run_gear_node(const GearNodeOptions& o) {
  const std::string gerr = o.gear.check();
  if (!gerr.empty()) {
    std::fprintf(stderr, "gear: invalid parameter %s\n", gerr.c_str());
    return kExitBadInput;
  }
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "gear", o.common.lcm_url)) return kExitLcm;
  const bool lockstep = o.common.clock == Clock::kLockstep;
  Rejects rejects;
  Inbox<rudder_cmd_t> cmds(
      lcm, o.common.channels.rudder_cmd,
      [](const rudder_cmd_t& m) {
        // A command beyond the gear's limit is an order to go hard over: the
        // gear saturates it and flags it; only non-finite values are refused.
        if (!finite_all({m.angle, m.t_sim})) return Verdict::kNonFinite;
        if (m.t_sim < 0) return Verdict::kRange;
        return Verdict::kOk;
      },
      rejects);
  SteeringGear gear(o.gear);
  const int64_t source = new_source_id();
  int64_t seq = 0, answers = -1;
  double t_sim = 0.0, t_gear = 0.0;  // the gear's own time: ship time in lockstep, monotonic in realtime
  const double t_start = mono_s();
  double last_pub = 0.0, last_cmd = mono_s();
  bool stale = false;
  int reported = 0;
  auto now_gear = [&]() { return lockstep ? t_gear : mono_s() - t_start; };
  auto publish = [&]() {
    const RudderReport r = gear.report(now_gear());
    rudder_state_t m{};
    m.utime = wall_utime();
    m.seq = seq++;
    m.source = source;
    m.answers_seq = answers;
    m.t_sim = t_sim;
    m.angle = r.angle;
    m.rate = r.rate;
    m.commanded = r.commanded;
    m.target = r.target;
    m.limit_flags = static_cast<int32_t>(r.flags);
    m.at_limit = m.limit_flags != 0;
    m.status = (stale ? rudder_state_t::STALE_INPUT : 0) |
               (rejects.total() > reported ? rudder_state_t::REJECTED_INPUT : 0);
    reported = rejects.total();
    lcm.publish(o.common.channels.rudder_state, &m);
    last_pub = mono_s();
  };
  std::fprintf(stderr, "gear: max %g deg, rate %g deg/s, lag %g s, dead zone %g deg, %s clock\n", o.gear.max_deg,
               o.gear.rate_degps, o.gear.lag_s, o.gear.deadzone_deg, lockstep ? "lockstep" : "realtime");
  publish();  // tells the ship the gear is there
  const double period = 1.0 / o.publish_hz;
  while (!stop_requested()) {
    pump(lcm, lockstep ? 0.05 : std::min(period, 0.01));
    rudder_cmd_t c;
    while (cmds.pop(&c)) {
      if (lockstep) t_gear = std::max(t_gear, c.t_sim);
      const double t = now_gear();
      gear.command(t, c.angle);
      answers = c.answers_seq;
      t_sim = c.t_sim;
      stale = false;
      last_cmd = mono_s();
      publish();
    }
    if (mono_s() - last_cmd > o.common.timeout_s && !stale) {
      stale = true;
      std::fprintf(stderr, "gear: no RUDDER_CMD for %.1f s: %s\n", o.common.timeout_s,
                   lockstep ? "waiting (lockstep: ship time stands still)" : "holding the rudder");
      if (!lockstep) {
        gear.command(now_gear(), gear.angle(now_gear()));
      }
    }
    if ((!lockstep && mono_s() - last_pub >= period) || (lockstep && mono_s() - last_pub > 0.5)) publish();
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------
// autopilot

int run_pilot_node(const PilotNodeOptions& o) {
  std::unique_ptr<Autopilot> pilot;
  try {
    pilot = std::make_unique<Autopilot>(o.law.make(), o.max_rudder_deg * kRad,
                                        std::isfinite(o.setpoint_deg) ? o.setpoint_deg * kRad : NAN);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "autopilot: %s\n", e.what());
    return kExitBadInput;
  }
  Law* law = &pilot->law();
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "autopilot", o.common.lcm_url)) return kExitLcm;
  const bool lockstep = o.common.clock == Clock::kLockstep;
  const auto& ch = o.common.channels;
  Rejects rejects;
  Inbox<ship_state_t> states(
      lcm, ch.ship_state,
      [&](const ship_state_t& m) {
        if (!finite_all({m.t_sim, m.heading, m.yaw_rate, m.speed, m.rudder})) return Verdict::kNonFinite;
        if (!(m.speed > o.speed_min_mps) || std::abs(m.yaw_rate) > kImplausibleYawRateRadps || std::abs(m.rudder) > M_PI / 2 ||
            m.t_sim < 0)
          return Verdict::kRange;
        return Verdict::kOk;
      },
      rejects, /*allow_repeat=*/true);
  Inbox<heading_setpoint_t> setpoints(
      lcm, ch.heading_setpoint,
      [](const heading_setpoint_t& m) { return std::isfinite(m.setpoint) ? Verdict::kOk : Verdict::kNonFinite; },
      rejects);
  const int64_t source = new_source_id();
  int64_t cmd_seq = 0, status_seq = 0, answers = -1;
  double last_t = NAN, command = 0.0, last_state = mono_s(), last_status = 0.0;
  bool stale = false;
  int reported = 0;
  auto publish_status = [&]() {
    autopilot_status_t s{};
    s.utime = wall_utime();
    s.seq = status_seq++;
    s.source = source;
    s.answers_seq = answers;
    s.law = stale ? "safe" : law->name();
    s.setpoint = std::isfinite(pilot->setpoint()) ? pilot->setpoint() : 0.0;
    s.error = pilot->error();
    s.command = command;
    s.alarms = (stale ? autopilot_status_t::ALARM_STALE_STATE : 0) |
               (rejects.total() > reported ? autopilot_status_t::ALARM_REJECTED : 0);
    reported = rejects.total();
    s.rejected_nonfinite = rejects.nonfinite;
    s.rejected_range = rejects.range;
    s.rejected_type = rejects.type;
    s.rejected_order = rejects.order;
    s.status = s.alarms;
    lcm.publish(ch.autopilot_status, &s);
    last_status = mono_s();
  };
  auto publish_cmd = [&](double angle, int64_t ans, double t_sim, bool safe) {
    rudder_cmd_t c{};
    c.utime = wall_utime();
    c.seq = cmd_seq++;
    c.source = source;
    c.answers_seq = ans;
    c.t_sim = t_sim;
    c.angle = angle;
    c.law = safe ? "safe" : law->name();
    c.status = safe ? rudder_cmd_t::STALE_INPUT : 0;
    lcm.publish(ch.rudder_cmd, &c);
  };
  std::fprintf(stderr, "autopilot: %s, %s clock\n", o.law.describe().c_str(), lockstep ? "lockstep" : "realtime");
  publish_status();  // tells the ship the autopilot is there
  while (!stop_requested()) {
    pump(lcm, lockstep ? 0.05 : 0.01);
    heading_setpoint_t sp;
    while (setpoints.pop(&sp)) pilot->set_setpoint(sp.setpoint);
    ship_state_t s;
    bool got = false;
    while (states.pop(&s)) {
      got = true;
      try {
        command = pilot->step(s.t_sim, s.heading, s.yaw_rate, s.rudder_at_limit);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "autopilot: %s: commanding midships\n", e.what());
        command = 0.0;
      }
      last_t = s.t_sim;
      answers = s.seq;
      if (stale) std::fprintf(stderr, "autopilot: SHIP_STATE back: steering again\n");
      stale = false;
      last_state = mono_s();
      publish_cmd(command, s.seq, s.t_sim, false);
      publish_status();
    }
    if (!got && mono_s() - last_state > o.common.timeout_s) {
      if (!stale) {
        std::fprintf(stderr, "autopilot: no SHIP_STATE for %.1f s: alarm, %s\n", o.common.timeout_s,
                     lockstep ? "waiting (lockstep)" : (o.hold_on_stale ? "holding the rudder" : "midships"));
      }
      stale = true;
      if (!lockstep && mono_s() - last_status >= o.common.dt) {
        if (!o.hold_on_stale) command = 0.0;
        publish_cmd(command, -1, std::isfinite(last_t) ? last_t : 0.0, true);
        publish_status();
      }
    }
    if (mono_s() - last_status > 0.5) publish_status();
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------
// operator

struct SetpointSender::Impl {
  lcm::LCM lcm;
  NodeCommon common;
  int64_t source = new_source_id(), seq = 0;
  explicit Impl(const NodeCommon& c) : lcm(c.lcm_url), common(c) {}
};

SetpointSender::SetpointSender(const NodeCommon& common) : impl_(new Impl(common)) {}
SetpointSender::~SetpointSender() { delete impl_; }
bool SetpointSender::good() const { return impl_->lcm.good(); }

void SetpointSender::send(double course_deg) {
  heading_setpoint_t m{};
  m.utime = wall_utime();
  m.seq = impl_->seq++;
  m.source = impl_->source;
  m.setpoint = course_deg * kRad;
  impl_->lcm.publish(impl_->common.channels.heading_setpoint, &m);
}

// ---------------------------------------------------------------------------
// handshake recorder

int run_recorder_node(const RecorderNodeOptions& o) {
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "recorder", o.common.lcm_url)) return kExitLcm;
  lcm::LogFile log(o.path, "w");
  if (!log.good()) {
    std::fprintf(stderr, "recorder: cannot write %s\n", o.path.c_str());
    return kExitBadInput;
  }
  const auto& ch = o.common.channels;
  struct Tick {
    bool state = false, cmd = false, rudder = false, status = false;
    bool complete() const { return state && cmd && rudder && status; }
  };
  std::map<int64_t, Tick> ticks;
  const int64_t source = new_source_id();
  int64_t ack_seq = 0, recorded = 0, acked = -1;
  auto ack = [&](int64_t k) {
    recorder_ack_t a{};
    a.utime = wall_utime();
    a.seq = ack_seq++;
    a.source = source;
    a.acked_seq = k;
    a.recorded = recorded;
    lcm.publish(ch.recorder_ack, &a);
  };
  struct Writer {
    lcm::LogFile* log;
    int64_t* recorded;
    std::function<void(const lcm::ReceiveBuffer*, const std::string&)> track;
    void handle(const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
      lcm::LogEvent ev;
      ev.eventnum = *recorded;
      ev.timestamp = rbuf->recv_utime;
      ev.channel = chan;
      ev.datalen = static_cast<int32_t>(rbuf->data_size);
      ev.data = rbuf->data;
      if (log->writeEvent(&ev) == 0) ++*recorded;
      track(rbuf, chan);
    }
  } writer{&log, &recorded, nullptr};
  writer.track = [&](const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
    int64_t k = -1;
    bool repeat = false;
    if (chan == ch.ship_state) {
      ship_state_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) < 0) return;
      k = m.seq;
      repeat = (m.status & ship_state_t::REPEAT) != 0;
      ticks[k].state = true;
    } else if (chan == ch.rudder_cmd) {
      rudder_cmd_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) < 0 || m.answers_seq < 0) return;
      k = m.answers_seq;
      ticks[k].cmd = true;
    } else if (chan == ch.rudder_state) {
      rudder_state_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) < 0 || m.answers_seq < 0) return;
      k = m.answers_seq;
      ticks[k].rudder = true;
    } else if (chan == ch.autopilot_status) {
      autopilot_status_t m;
      if (m.decode(rbuf->data, 0, rbuf->data_size) < 0 || m.answers_seq < 0) return;
      k = m.answers_seq;
      ticks[k].status = true;
    } else {
      return;
    }
    auto it = ticks.find(k);
    if (it != ticks.end() && it->second.complete() && (k > acked || repeat)) {
      std::fflush(log.getFilePtr());
      ack(k);
      acked = std::max(acked, k);
      ticks.erase(ticks.begin(), ticks.upper_bound(k - 2));
    }
  };
  auto* sub = lcm.subscribe(".*", &Writer::handle, &writer);
  sub->setQueueCapacity(100000);
  std::fprintf(stderr, "recorder: writing every channel to %s\n", o.path.c_str());
  double last_flush = mono_s(), last_hello = 0.0;
  while (!stop_requested()) {
    pump(lcm, 0.05);
    if (mono_s() - last_flush > o.flush_s) {
      std::fflush(log.getFilePtr());
      last_flush = mono_s();
    }
    if (acked < 0 && mono_s() - last_hello > 0.5) {  // tells a waiting ship the recorder is there
      ack(-1);
      last_hello = mono_s();
    }
  }
  drain(lcm);
  std::fflush(log.getFilePtr());
  std::fprintf(stderr, "recorder: %lld messages written to %s\n", static_cast<long long>(recorded), o.path.c_str());
  return kExitOk;
}

}  // namespace nomoto
