// The steering-gear process's loop:
//
//   RUDDER_CMD --> SteeringGear (saturation, rate limit, lag, dead zone) --> RUDDER_STATE
//
// Answers each command as it arrives (a command beyond the gear's travel is
// saturated and flagged, never refused); in realtime it also publishes on its
// own tick and holds the rudder when no command comes for the timeout.
#include "node_util.hpp"
#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto {
using namespace lcm_node;

namespace {

/// The gear process between its messages: the inboxes, the gear, what it
/// answered last.
class GearLoop {
 public:
  GearLoop(const GearNodeOptions& o, lcm::LCM& lcm)
      : o_(o), lcm_(lcm), lockstep_(o.common.clock == Clock::kLockstep),
        cmds_(lcm, o.common.channels.rudder_cmd, check_command, rejects_, false, command_authority()),
        ships_(lcm, o.common.channels.ship_state, [this](const ship_state_t& m) { return check_ship(m); },
               ship_rejects_, true, Authority{true, 0, o.common.timeout_s}),
        gear_(o.gear) {
    ships_seen_ = &ships_;
  }

  int run() {
    if (!lockstep_) precise_timers();
    std::fprintf(stderr, "gear: max %g deg, rate %g deg/s, lag %g s, dead zone %g deg, %s clock\n", o_.gear.max_deg,
                 o_.gear.rate_degps, o_.gear.lag_s, o_.gear.deadzone_deg, lockstep_ ? "lockstep" : "realtime");
    // a ship already running publishes within its tick (or its lockstep repeat):
    // wait for it briefly before the first answer
    for (const double w0 = mono_s(); mono_s() - w0 < 0.5 && !stop_requested();) {
      pump(lcm_, 0.02);
      if (adopt()) break;
    }
    publish();  // tells the ship the gear is there
    const double period = 1.0 / o_.publish_hz;
    while (!stop_requested()) {
      pump(lcm_, lockstep_ ? 0.05 : std::min(period, 0.01));
      if (adopt()) publish();
      take_commands();
      if (mono_s() - last_cmd_ > o_.common.timeout_s && !stale_) on_silence();
      if ((!lockstep_ && mono_s() - last_pub_ >= period) || (lockstep_ && mono_s() - last_pub_ > 0.5)) publish();
    }
    return kExitOk;
  }

 private:
  /// A command beyond the gear's limit is an order to go hard over: the
  /// gear saturates it and flags it; only non-finite values are refused.
  static Verdict check_command(const rudder_cmd_t& m) {
    if (!finite_all({m.angle, m.t_sim})) return Verdict::kNonFinite;
    if (m.t_sim < 0) return Verdict::kRange;
    return Verdict::kOk;
  }

  /// The ship reports the rudder it integrates with: a gear (re)started
  /// mid-run takes that angle instead of 0 until its first command, so a
  /// restart never jumps the rudder (a HIL gear would read its own sensor).
  Verdict check_ship(const ship_state_t& m) const {
    if (!finite_all({m.rudder, m.t_sim})) return Verdict::kNonFinite;
    if (std::abs(m.rudder) > o_.gear.max_deg * kRad + 1e-9 || m.t_sim < 0) return Verdict::kRange;
    return Verdict::kOk;
  }

  /// lockstep: the autopilot's silence counted in the ship's states (see Authority).
  Authority command_authority() {
    Authority a{true, o_.common.accept_source, o_.common.timeout_s};
    if (lockstep_)
      a.clock = [this]() {
        return ships_seen_ ? ship_state_clock(ships_seen_->accepted(), o_.common.timeout_s) : 0.0;
      };
    return a;
  }

  /// The gear's own time: ship time in lockstep, monotonic in realtime.
  double now_gear() const { return lockstep_ ? t_gear_ : mono_s() - t_start_; }

  void publish() {
    rudder_state_t m = to_message(gear_.report(now_gear()));
    stamp_(m);
    m.answers_seq = answers_;
    m.answers_source = answers_source_;
    m.t_sim = t_sim_;
    m.status = (stale_ ? rudder_state_t::STALE_INPUT : 0) | (rejects_.fresh() ? rudder_state_t::REJECTED_INPUT : 0) |
               (rejects_.fresh_foreign() ? rudder_state_t::FOREIGN_SOURCE : 0);
    lcm_node::publish(lcm_, o_.common.channels.rudder_state, m);
    last_pub_ = mono_s();
  }

  /// Before the first command: the rudder the ship last reported.
  bool adopt() {
    ship_state_t m;
    bool got = false;
    while (ships_.pop(&m)) got = true;
    if (!got || commanded_) return false;
    if (lockstep_) t_gear_ = std::max(t_gear_, m.t_sim);
    t_sim_ = m.t_sim;
    if (std::abs(m.rudder - gear_.angle(now_gear())) > 1e-12) {
      gear_.reset(now_gear(), m.rudder);
      std::fprintf(stderr, "gear: took the ship's rudder %.3f deg at t = %.1f s\n", m.rudder / kRad, m.t_sim);
    }
    return true;
  }

  /// Each command heard given to the gear, and answered.
  void take_commands() {
    rudder_cmd_t c;
    while (cmds_.pop(&c)) {
      if (lockstep_ && c.t_sim < t_gear_ - 1e-9) {
        // Ship time went back: the ship began a new run (it restarted). The
        // rudder stays where it is, at rest, on the new run's clock.
        const double at = gear_.angle(t_gear_);
        std::fprintf(stderr, "gear: ship time went back from %.1f to %.1f s (a new run): the rudder stays at %.3f deg\n",
                     t_gear_, c.t_sim, at / kRad);
        gear_.reset(c.t_sim, at);
        t_gear_ = c.t_sim;
      }
      if (lockstep_) t_gear_ = std::max(t_gear_, c.t_sim);
      gear_.command(now_gear(), c.angle);
      if (!commanded_) hear_ships_only_repeating();
      commanded_ = true;
      answers_ = c.answers_seq;
      answers_source_ = c.answers_source;
      t_sim_ = c.t_sim;
      stale_ = false;
      last_cmd_ = mono_s();
      publish();
    }
  }

  /// Once it steers, the gear needs the ship's states for one thing: its
  /// clock of the autopilot's silence in lockstep, which the ship's REPEATs
  /// make (a state answered is one the autopilot was not silent on). The
  /// kernel then delivers only those (delivery_filter.hpp): SHIP_STATE no
  /// longer wakes the gear at every tick, beside the autopilot that answers it.
  void hear_ships_only_repeating() {
    const int at = encoded_offset(&ship_state_t::status);
    if (at >= 0)
      note_only_flagged(lcm_, o_.common.channels.ship_state, ship_state_t::REPEAT, static_cast<uint32_t>(at));
  }

  /// No command for the timeout: an alarm, and (realtime) the rudder held.
  void on_silence() {
    stale_ = true;
    std::fprintf(stderr, "gear: no RUDDER_CMD for %.1f s: %s\n", o_.common.timeout_s,
                 lockstep_ ? "waiting (lockstep: ship time stands still)" : "holding the rudder");
    if (!lockstep_) gear_.command(now_gear(), gear_.angle(now_gear()));
  }

  const GearNodeOptions& o_;
  lcm::LCM& lcm_;
  const bool lockstep_;
  Rejects rejects_, ship_rejects_;
  const Inbox<ship_state_t>* ships_seen_ = nullptr;
  Inbox<rudder_cmd_t> cmds_;
  Inbox<ship_state_t> ships_;
  SteeringGear gear_;
  Stamp stamp_;
  int64_t answers_ = -1, answers_source_ = 0;  // the tick (and its ship) the last command answered
  double t_sim_ = 0.0, t_gear_ = 0.0;
  const double t_start_ = mono_s();
  double last_pub_ = 0.0, last_cmd_ = mono_s();
  bool stale_ = false, commanded_ = false;
};

}  // namespace

int run_gear_node(const GearNodeOptions& o) {
  const std::string gerr = o.gear.check();
  if (!gerr.empty()) {
    std::fprintf(stderr, "gear: invalid parameter %s\n", gerr.c_str());
    return kExitBadInput;
  }
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "gear", o.common.lcm_url)) return kExitLcm;
  const SignedLcm signed_lcm(lcm, o.common.key, "gear");
  GearLoop loop(o, lcm);
  std::fprintf(stderr, "gear: LCM: %s\n", deliver_only_subscribed(lcm, o.common.lcm_url).c_str());
  return loop.run();
}

}  // namespace nomoto
