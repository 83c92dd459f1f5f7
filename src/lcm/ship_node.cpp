// The ship process's loop (Nomoto 1957 Fig. 1, the ship):
//
//   RUDDER_STATE --> SteeringGear replica --> ShipSimulator (--integrator) --> Sensors --> SHIP_STATE
//
// The replica follows each rudder state and extrapolates it until the next,
// exactly as the in-process loop's gear moves; the published heading and yaw
// rate are what the ship's sensors measure (sensor_delay). Two clocks: lockstep
// (publish state k, integrate to k+1 once the rudder state answering k - and,
// with a recorder, its ack - has arrived) and realtime (tick on a monotonic
// clock, use the latest rudder state held).
#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>
#include <vector>

#include "continuity.hpp"
#include "latency.hpp"
#include "node_util.hpp"
#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/disturbance_t.hpp"
#include "nomoto/recorder_ack_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "nomoto/sim/ship_sim.hpp"

namespace nomoto {
namespace {

using namespace lcm_node;

class ShipNode {
 public:
  ShipNode(const Ship& ship, const ShipNodeOptions& o)
      : ship_(ship),
        o_(o),
        lcm_(o.common.lcm_url),
        rudder_gear_(effective_gear(ship)),
        sea_(seaway(ship)),
        sensors_(ship.model.sensor_delay_s(ship.params), sea_),
        sim_(ship, o.integrator),
        last_k_(std::lround(std::floor(o.duration_s / o.common.dt + 1e-9))),
        rudder_check_(effective_gear(ship).rate_degps * kRad, o.common.dt, o.common.timeout_s,
                      o.common.clock == Clock::kLockstep) {}

  int run() {
    if (!opened(lcm_, "ship", o_.common.lcm_url)) return kExitLcm;
    signed_ = std::make_unique<SignedLcm>(lcm_, o_.common.key, "ship");
    const auto& ch = o_.common.channels;
    const double max_rad = ship_.gear.max_deg * kRad;
    rudder_ = std::make_unique<Inbox<rudder_state_t>>(
        lcm_, ch.rudder_state,
        [this, max_rad](const rudder_state_t& m) {
          if (!finite_all({m.angle, m.rate, m.commanded, m.target, m.t_sim})) return Verdict::kNonFinite;
          const double lim = max_rad * (1 + 1e-9);
          if (std::abs(m.angle) > lim || std::abs(m.commanded) > lim || std::abs(m.target) > lim ||
              std::abs(m.rate) > 1e4 * kRad)
            return Verdict::kRange;
          return continuous(m) ? Verdict::kOk : Verdict::kRange;
        },
        rejects_, false, gear_authority());
    // The autopilot's status tells the ship, at start, that the autopilot is
    // there (until the run begins: then, one a tick, it would only wake it).
    pilot_status_ = subscribe_noted(lcm_, ch.autopilot_status, &ShipNode::on_pilot_status, this);
    // Another ship on this URL: an alarm (OTHER_SHIP), never an answer: the
    // answers name the ship they answer (two ships once advanced on each
    // other's answers, one "finishing" with half its states answered).
    subscribe_noted(lcm_, ch.ship_state, &ShipNode::on_ship_state, this);
    note_own_source(lcm_, ch.ship_state, stamp_.source());  // (its own states: the kernel keeps them)
    // The recorder's acks: from one recorder (the first heard), and never for
    // a tick not yet published (one fake ack of tick 1e9 once disabled the
    // handshake: the recorder stopped, and the ship ran on unrecorded).
    // An ack names the ship whose tick it is: another ship's acks are not
    // this ship's business (take_acks passes them by).
    // The NMEA bridge's acks (NMEA_ACK, the same type and rules): a tick's
    // sentences are written, so a slow serial line or pty paces the run.
    for (const auto& [wanted, channel] : {std::pair{o_.wait_recorder, ch.recorder_ack}, std::pair{o_.wait_nmea, ch.nmea_ack}}) {
      if (!wanted) continue;
      handshakes_.push_back(Handshake{channel, std::make_unique<Inbox<recorder_ack_t>>(
          lcm_, channel,
          [this](const recorder_ack_t& a) {
            if (a.acked_source != stamp_.source()) return Verdict::kOk;
            return a.acked_seq <= published_k_ && a.acked_seq >= -1 ? Verdict::kOk : Verdict::kRange;
          },
          rejects_, false, Authority{true, 0, o_.common.timeout_s}), -1});
    }
    std::fprintf(stderr, "ship: LCM: %s\n", deliver_only_subscribed(lcm_, o_.common.lcm_url).c_str());
    const bool lockstep = o_.common.clock == Clock::kLockstep;
    std::fprintf(stderr, "ship: %s, %s clock, dt %g s, %ld ticks, %s\n", ship_.name.c_str(),
                 lockstep ? "lockstep" : "realtime", o_.common.dt, last_k_ + 1, sim_.integrator_name().c_str());
    if (lockstep) wait_for_loop();
    else wait_for_gear();
    if (sea_) std::fprintf(stderr, "ship: seaway %s, published on %s\n", ship_.sea.describe().c_str(), ch.disturbance.c_str());
    sim_.set_disturbance(sea_);
    sim_.start(0.0, o_.heading0_deg * kRad, 0.0, 0.0, std::make_shared<SegmentSource>(rudder_gear_.segment()));
    measure(0);
    const int rc = lockstep ? run_lockstep() : run_realtime();
    if (rc == kExitOk)
      std::fprintf(stderr, "ship: final: t = %.1f s, heading %.3f deg, yaw rate %.4f deg/s\n", t_tick_,
                   meas_.psi / kRad, meas_.r / kRad);
    return rc;
  }

 private:
  /// A rudder state the ship's gear could have reported (RudderContinuity);
  /// else it is logged (rate-limited) and refused.
  bool continuous(const rudder_state_t& m) {
    const std::string why = rudder_check_.check(m, run_begun_, rudder_gear_.angle(t_tick_));
    if (why.empty()) return true;
    say_refused("ship", o_.common.channels.rudder_state, m, why, &rudder_jumps_);
    return false;
  }

  void on_ship_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    ship_state_t s;
    if (!admit_decoded(lcm_, o_.common.channels.ship_state, rbuf, &s) || s.source == stamp_.source()) return;
    last_other_ship_ = mono_s();
    last_other_source_ = s.source;
    if (worth_a_line(++other_ship_states_))
      std::fprintf(stderr,
                   "ship: another ship (source %lld) publishes %s on this URL: alarm (OTHER_SHIP); only answers "
                   "naming this ship (%lld) are taken; %ld of its states so far\n",
                   (long long)s.source, o_.common.channels.ship_state.c_str(), (long long)stamp_.source(),
                   other_ship_states_);
  }
  void on_pilot_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    autopilot_status_t s;
    if (!admit_decoded(lcm_, o_.common.channels.autopilot_status, rbuf, &s)) return;
    pilot_seen_ = true;
    if (s.answers_seq >= 0) pilot_answered_ = std::max(pilot_answered_, s.answers_seq);
  }

  /// Takes the rudder states waiting: the run starts with the gear's rudder
  /// (at rest), so that a restarted ship never jumps the rudder; a gear or
  /// autopilot that has already answered ticks means the loop was running:
  /// this run is a restart, flagged RESTART on its tick 0.
  void take_gear_state() {
    rudder_state_t m;
    while (rudder_->pop(&m)) {
      start_rudder_ = m.angle;
      if (m.answers_seq >= 0) gear_answered_ = std::max(gear_answered_, m.answers_seq);
    }
  }
  void begin_run() {
    run_begun_ = true;
    unsubscribe_noted(lcm_, pilot_status_, o_.common.channels.autopilot_status);
    restart_ = gear_answered_ >= 0 || pilot_answered_ >= 0;
    if (start_rudder_ != 0.0) rudder_gear_.reset(0.0, start_rudder_);
    if (restart_)
      std::fprintf(stderr,
                   "ship: the loop was running (the gear had answered tick %lld, the autopilot tick %lld of an "
                   "earlier ship): a new run from t = 0 with the gear's rudder %.3f deg, flagged RESTART\n",
                   static_cast<long long>(gear_answered_), static_cast<long long>(pilot_answered_),
                   start_rudder_ / kRad);
  }
  /// Lockstep: waits for the gear and autopilot (and the recorder) to appear.
  void wait_for_loop() {
    const double t_start = mono_s();
    auto all_heard = [this] {
      return std::all_of(handshakes_.begin(), handshakes_.end(), [](const Handshake& h) { return h.acks->any(); });
    };
    while (!(pilot_seen_ && rudder_->any() && all_heard()) &&
           mono_s() - t_start < o_.startup_wait_s && !stop_requested()) {
      pump(lcm_, 0.05);
      take_gear_state();
      take_acks();
    }
    drain(lcm_);
    take_gear_state();
    begin_run();
  }
  /// Realtime: a running gear and autopilot publish on their own ticks; listens to them briefly.
  void wait_for_gear() {
    const double t_start = mono_s();
    while (mono_s() - t_start < kListenS && !stop_requested()) pump(lcm_, 0.02);
    drain(lcm_);
    take_gear_state();
    begin_run();
  }
  static constexpr double kListenS = 0.3;
  static constexpr double kSpinS = 300e-6;  ///< realtime: the last part of the wait for a tick, spent polling

  /// Integrates to tick k and takes the measurement of it. Throws SolverError.
  void step_to(long k) {
    sim_.advance_to(k * o_.common.dt);
    measure(k);
  }
  void measure(long k) {
    t_tick_ = k * o_.common.dt;
    ShipState truth = sim_.state();
    truth.t = t_tick_;
    meas_ = sensors_.measure(truth);
  }

  void publish(long k, int32_t extra) {
    if (sea_) {  // the seaway of this tick, ahead of its state
      const disturbance_t d = disturbance_message(*sea_, k, t_tick_, stamp_.source());
      lcm_node::publish(lcm_, o_.common.channels.disturbance, d);
    }
    ship_state_t m{};
    m.utime = wall_utime();
    m.seq = k;  // the tick number, by contract (a REPEAT publishes k again)
    m.source = stamp_.source();
    m.t_sim = t_tick_;
    m.heading = meas_.psi;
    m.yaw_rate = meas_.r;
    m.speed = ship_.speed_mps;
    m.rudder = rudder_gear_.angle(t_tick_);
    m.rudder_at_limit = rudder_gear_.at_limit(t_tick_);
    m.rejected = rejects_.total();
    m.status = extra | (o_.common.clock == Clock::kLockstep ? ship_state_t::LOCKSTEP : 0);
    if (rejects_.fresh()) m.status |= ship_state_t::REJECTED_INPUT;
    if (rejects_.fresh_foreign()) m.status |= ship_state_t::FOREIGN_SOURCE;
    if (k == last_k_) m.status |= ship_state_t::END;
    if (k == 0 && restart_) m.status |= ship_state_t::RESTART;
    if (rudder_->authority().took_over_within(5.0)) m.status |= ship_state_t::TAKEOVER;
    if (other_ship_states_ > 0 && mono_s() - last_other_ship_ <= 5.0) m.status |= ship_state_t::OTHER_SHIP;
    lcm_node::publish(lcm_, o_.common.channels.ship_state, m);
    published_k_ = std::max<int64_t>(published_k_, k);
    ++publications_;
  }

  /// A rudder state as the rudder's motion from the current tick on. A state
  /// predicting the motion already in force changes nothing (no re-init).
  void apply(const rudder_state_t& m) {
    if (rudder_gear_.follow(from_message(m, t_tick_)))
      sim_.set_rudder(std::make_shared<SegmentSource>(rudder_gear_.segment()));
  }

  /// Whom the ship follows on RUDDER_STATE. In lockstep the gear's silence
  /// is counted in the ship's own publications (timeout / 3 each: it repeats
  /// three times a timeout while it waits), so that a ship starved of CPU
  /// never finds its gear silent for its own stall.
  Authority gear_authority() {
    Authority a{true, o_.common.accept_source, o_.common.timeout_s};
    if (o_.common.clock == Clock::kLockstep)
      a.clock = [this]() { return ship_state_clock(publications_, o_.common.timeout_s); };
    return a;
  }

  int fail(const SolverError& e) {
    std::fprintf(stderr, "ship: solver error: %s\n", e.what());
    publish(std::lround(t_tick_ / o_.common.dt), ship_state_t::SOLVER_ERROR | ship_state_t::END);
    return kExitSolver;
  }

  void take_acks() {
    recorder_ack_t a;
    for (auto& h : handshakes_)
      while (h.acks->pop(&a))
        if (a.acked_source == stamp_.source()) h.acked = std::max(h.acked, a.acked_seq);
  }

  int run_lockstep() {
    const double t0 = mono_s();
    long k = 0;
    for (; k <= last_k_ && !stop_requested(); ++k) {
      try {
        if (k > 0) step_to(k);
      } catch (const SolverError& e) {
        return fail(e);
      }
      if (o_.max_rate_hz > 0.0) {
        const double wait = t0 + k / o_.max_rate_hz - mono_s();
        if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      }
      publish(k, 0);
      double last_pub = mono_s();
      const double wait_start = last_pub;
      bool answered = false, said = false;
      auto acked = [&]() -> const Handshake* {  // the first handshake yet to ack tick k (null: none)
        for (const auto& h : handshakes_)
          if (h.acked < k) return &h;
        return nullptr;
      };
      auto done = [&]() { return answered && !acked(); };
      while (!done() && !stop_requested()) {
        rudder_state_t m;
        while (!answered && rudder_->pop(&m)) {
          if (m.answers_seq == k && m.answers_source == stamp_.source()) {
            apply(m);
            answered = true;
          }
        }
        take_acks();
        if (done()) break;
        pump(lcm_, 0.05);
        if (mono_s() - wait_start > o_.max_wait_s) {
          std::fprintf(stderr,
                       "ship: error: tick %ld unanswered for %.0f s: giving up (is a process down, or does "
                       "it reject this state?)\n",
                       k, o_.max_wait_s);
          if (other_ship_states_ > 0 && mono_s() - last_other_ship_ <= o_.max_wait_s)
            std::fprintf(stderr,
                         "ship: another ship (source %lld) published %s on this URL meanwhile: the autopilot "
                         "follows the ship it heard first, which may be that one; stop that publisher, or run "
                         "this loop on a URL of its own (--lcm-url)\n",
                         (long long)last_other_source_, o_.common.channels.ship_state.c_str());
          return kExitNoAnswer;
        }
        // A heartbeat: while it waits, the ship repeats tick k three times
        // per timeout, so that no consumer ever finds it silent for the
        // timeout (a stalled recorder or gear once opened that window to a
        // foreign ship: the autopilot followed a fake heading). Said once
        // per tick, when the wait passes the timeout.
        if (mono_s() - last_pub > o_.common.timeout_s / kRepeatsPerTimeout) {
          const bool overdue = mono_s() - wait_start > o_.common.timeout_s;
          if (overdue && !said) {
            std::fprintf(stderr, "ship: no %s for tick %ld within %.1f s: repeating it while it waits\n",
                         answered ? acked()->channel.c_str() : "RUDDER_STATE answering it", k, o_.common.timeout_s);
            said = true;
          }
          publish(k, ship_state_t::REPEAT | (overdue && !answered ? ship_state_t::STALE_INPUT : 0));
          last_pub = mono_s();
        }
      }
    }
    const double wall = mono_s() - t0;
    if (k <= last_k_) {
      std::fprintf(stderr, "ship: stopped at tick %ld of %ld\n", k, last_k_);
      return kExitOk;
    }
    std::fprintf(stderr, "ship: lockstep done: %ld steps in %.3f s (%.0f steps/s), %d messages rejected\n",
                 last_k_ + 1, wall, (last_k_ + 1) / wall, rejects_.total());
    return kExitOk;
  }

  int run_realtime() {
    precise_timers();
    Latency lat;
    std::vector<double> lateness_us;  // of each tick's start against its due time
    lateness_us.reserve(last_k_ + 1);
    std::vector<double> pub_time(last_k_ + 1, 0.0);
    std::vector<char> answered(last_k_ + 1, 0);
    auto note_answer = [&](const rudder_state_t& m) {
      if (m.answers_source == stamp_.source() && m.answers_seq >= 0 && m.answers_seq <= last_k_ &&
          !answered[m.answers_seq] && pub_time[m.answers_seq] > 0) {
        answered[m.answers_seq] = 1;
        lat.us.push_back((mono_s() - pub_time[m.answers_seq]) * 1e6);
      }
    };
    long missed = 0, late = 0;
    // when a rudder state for this ship was last applied (the gear heard at the start counts)
    double last_rudder_mono = rudder_->any() ? rudder_->last_accept_mono() : -1e9;
    const double t0 = mono_s() + 0.05;
    for (long k = 0; k <= last_k_ && !stop_requested(); ++k) {
      const double due = t0 + k * o_.common.dt;
      for (;;) {  // wait for the tick, applying rudder states as they arrive
        rudder_state_t m;
        while (rudder_->pop(&m)) {
          note_answer(m);
          // the gear's rudder for this ship: a state answering another ship
          // is that ship's rudder, not this one's (0: the gear answered none yet)
          if (m.answers_source != stamp_.source() && m.answers_source != 0) continue;
          apply(m);
          last_rudder_mono = mono_s();
        }
        const double left = due - mono_s();
        if (left <= 0) break;
        // sleep to within kSpinS of the tick (a wake-up here is some 100-250 us
        // late), then poll without sleeping: the tick starts on time for at
        // most kSpinS of spinning per tick
        pump(lcm_, left > kSpinS ? std::min(left - kSpinS, 0.01) : 0.0);
      }
      const double lateness = mono_s() - due;
      lateness_us.push_back(lateness * 1e6);
      // a tick that starts more than a tick late is missed, each once (after a
      // 2 s stall the catch-up ticks were each counted again: "190" for 20)
      const bool missed_tick = lateness > o_.common.dt;
      if (missed_tick) ++missed;
      if (lateness > 1e-3) ++late;
      try {
        if (k > 0) step_to(k);
      } catch (const SolverError& e) {
        return fail(e);
      }
      const bool stale = k > 0 && mono_s() - last_rudder_mono > o_.common.timeout_s;
      pub_time[k] = mono_s();
      publish(k, (stale ? ship_state_t::STALE_INPUT : 0) | (missed_tick ? ship_state_t::LATE : 0));
    }
    const double end = mono_s() + 0.2;  // give the last answer a moment, then report
    while (mono_s() < end) {
      pump(lcm_, 0.02);
      rudder_state_t m;
      while (rudder_->pop(&m)) note_answer(m);
    }
    lat.report(o_.latency_file, missed, late, last_k_ + 1);
    if (!lateness_us.empty()) {
      const Percentiles q(std::move(lateness_us));
      std::fprintf(stderr, "ship: tick lateness (wake-up after the due time) p50 %.0f us, p99 %.0f us, max %.0f us\n",
                   q.p50, q.p99, q.max);
    }
    return kExitOk;
  }

  const Ship& ship_;
  const ShipNodeOptions& o_;
  lcm::LCM lcm_;
  std::unique_ptr<SignedLcm> signed_;
  Rejects rejects_;
  Stamp stamp_;
  std::unique_ptr<Inbox<rudder_state_t>> rudder_;
  /// A consumer the lockstep ship waits for (nomoto-record, nomoto-nmea).
  struct Handshake {
    std::string channel;
    std::unique_ptr<Inbox<recorder_ack_t>> acks;
    int64_t acked = -1;
  };
  std::vector<Handshake> handshakes_;
  bool pilot_seen_ = false;
  lcm::Subscription* pilot_status_ = nullptr;
  bool run_begun_ = false;
  long rudder_jumps_ = 0;  // rudder states refused by rudder_check_
  long other_ship_states_ = 0;     // SHIP_STATE heard from other sources (another ship)
  double last_other_ship_ = -1e9;  // when the last was heard (monotonic)
  int64_t last_other_source_ = 0;
  int64_t gear_answered_ = -1, pilot_answered_ = -1;  // ticks answered before this run began
  double start_rudder_ = 0.0;                          // the gear's rudder when this run began [rad]
  bool restart_ = false;
  int64_t published_k_ = -1;  // the last tick published (an ack beyond it is no ack)
  long publications_ = 0;     // states published, repeats included (lockstep's clock of silence)
  SteeringGear rudder_gear_;  // the rudder as the ship sees it: a replica of the gear
  std::shared_ptr<const Disturbance> sea_;  // the seaway (null: calm)
  Sensors sensors_;
  ShipSimulator sim_;
  long last_k_;
  double t_tick_ = 0.0;  // ship time of the current tick, k dt
  ShipState meas_;       // the measurement of the current tick
  RudderContinuity rudder_check_;  // no rudder state faster than the ship's gear
};

}  // namespace

int run_ship_node(const Ship& ship, const ShipNodeOptions& o) {
  if (!(ship.speed_mps > 0.0)) {
    std::fprintf(stderr,
                 "ship: the ship needs speed_mps (SHIP_STATE carries the speed; autopilots reject speed <= 0)\n");
    return kExitBadInput;
  }
  ShipNode node(ship, o);
  return node.run();
}

}  // namespace nomoto
