// The autopilot process's loop:
//
//   SHIP_STATE, HEADING_SETPOINT --> Autopilot (law, clamp to the gear) --> RUDDER_CMD, AUTOPILOT_STATUS
//
// Answers each state as it arrives with the same Autopilot step the
// in-process loop takes; without SHIP_STATE for the timeout it raises an
// alarm and (realtime) commands midships or holds.
#include <memory>

#include "continuity.hpp"
#include "node_util.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/pilot/autopilot.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto {
using namespace lcm_node;

namespace {

/// The autopilot process between its messages: the inboxes, what it
/// answered last, its alarms.
class PilotLoop {
 public:
  PilotLoop(const PilotNodeOptions& o, std::unique_ptr<Autopilot> pilot, lcm::LCM& lcm)
      : o_(o), pilot_(std::move(pilot)), law_(&pilot_->law()), lcm_(lcm),
        lockstep_(o.common.clock == Clock::kLockstep), ch_(o.common.channels),
        states_(lcm, ch_.ship_state, [this](const ship_state_t& m) { return check_state(m); }, rejects_,
                /*allow_repeat=*/true, Authority{true, o.common.accept_source, o.common.timeout_s}),
        setpoints_(lcm, ch_.heading_setpoint, check_setpoint, rejects_) {}

  int run() {
    if (!lockstep_) precise_timers();
    std::fprintf(stderr, "autopilot: %s, %s clock\n", o_.law.describe().c_str(), lockstep_ ? "lockstep" : "realtime");
    publish_status();  // tells the ship the autopilot is there
    while (!stop_requested()) {
      pump(lcm_, lockstep_ ? 0.05 : 0.01);
      take_setpoints();
      const bool got = answer_states();
      if (!got && mono_s() - last_state_ > o_.common.timeout_s) on_silence();
      if (mono_s() - last_status_ > 0.5) publish_status();
    }
    return kExitOk;
  }

 private:
  Verdict check_state(const ship_state_t& m) {
    if (!finite_all({m.t_sim, m.heading, m.yaw_rate, m.speed, m.rudder})) return Verdict::kNonFinite;
    if (!(m.speed > o_.speed_min_mps) || std::abs(m.yaw_rate) > kImplausibleYawRateRadps ||
        std::abs(m.rudder) > M_PI / 2 || m.t_sim < 0)
      return Verdict::kRange;
    const std::string why = continuity_.check(m);
    if (!why.empty()) {
      say_refused("autopilot", ch_.ship_state, m, why, &implausible_);
      return Verdict::kRange;
    }
    return Verdict::kOk;
  }

  static Verdict check_setpoint(const heading_setpoint_t& m) {
    if (!std::isfinite(m.setpoint)) return Verdict::kNonFinite;
    // a course is an angle: beyond +-1e4 rad (some 1,600 turns) it is no course
    return std::abs(m.setpoint) <= 1e4 ? Verdict::kOk : Verdict::kRange;
  }

  void publish_status() {
    autopilot_status_t s{};
    status_stamp_(s);
    s.answers_seq = answers_;
    s.answers_source = answers_source_;
    s.law = stale_ ? "safe" : law_->name();
    s.setpoint = std::isfinite(pilot_->setpoint()) ? pilot_->setpoint() : 0.0;
    s.error = pilot_->error();
    s.command = command_;
    s.alarms = (stale_ ? autopilot_status_t::ALARM_STALE_STATE : 0) |
               (rejects_.fresh() ? autopilot_status_t::ALARM_REJECTED : 0) |
               (rejects_.fresh_foreign() ? autopilot_status_t::ALARM_FOREIGN_SOURCE : 0) |
               (states_.authority().took_over_within(5.0) ? autopilot_status_t::ALARM_TAKEOVER : 0) |
               (mono_s() - sp_switch_ <= 5.0 ? autopilot_status_t::ALARM_SETPOINT_SOURCE : 0);
    s.rejected_nonfinite = rejects_.nonfinite;
    s.rejected_range = rejects_.range;
    s.rejected_type = rejects_.type;
    s.rejected_order = rejects_.order;
    s.status = s.alarms;
    lcm_node::publish(lcm_, ch_.autopilot_status, s);
    last_status_ = mono_s();
  }

  void publish_cmd(double angle, int64_t ans, int64_t ans_source, double t_sim, bool safe) {
    rudder_cmd_t c{};
    cmd_stamp_(c);
    c.answers_seq = ans;
    c.answers_source = ans_source;
    c.t_sim = t_sim;
    c.angle = angle;
    c.law = safe ? "safe" : law_->name();
    c.status = safe ? rudder_cmd_t::STALE_INPUT : 0;
    lcm_node::publish(lcm_, ch_.rudder_cmd, c);
  }

  /// HEADING_SETPOINT is open to every operator; an order from another
  /// source than the last one's is an alarm (two operators, or a rogue).
  void take_setpoints() {
    heading_setpoint_t sp;
    while (setpoints_.pop(&sp)) {
      if (sp_source_ != 0 && sp.source != sp_source_) {
        sp_switch_ = mono_s();
        if (worth_a_line(++sp_switches_))
          std::fprintf(stderr, "autopilot: course %.3f deg ordered by source %lld (the last order came from %lld): alarm\n",
                       sp.setpoint / kRad, (long long)sp.source, (long long)sp_source_);
      }
      sp_source_ = sp.source;
      pilot_->set_setpoint(sp.setpoint);
    }
  }

  /// Each state heard answered by the Autopilot's step; false: none heard.
  bool answer_states() {
    ship_state_t s;
    bool got = false;
    while (states_.pop(&s)) {
      got = true;
      if (std::isfinite(last_t_) && s.t_sim < last_t_ - 1e-9) {
        // the ship began a new run (it restarted): the helmsman starts again too
        std::fprintf(stderr, "autopilot: ship time went back from %.1f to %.1f s (a new run): law reset\n", last_t_,
                     s.t_sim);
        pilot_->reset();
      }
      try {
        command_ = pilot_->step(s.t_sim, s.heading, s.yaw_rate, s.rudder_at_limit);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "autopilot: %s: commanding midships\n", e.what());
        command_ = 0.0;
      }
      last_t_ = s.t_sim;
      answers_ = s.seq;
      answers_source_ = s.source;
      if (stale_) std::fprintf(stderr, "autopilot: SHIP_STATE back: steering again\n");
      stale_ = false;
      last_state_ = mono_s();
      publish_cmd(command_, s.seq, s.source, s.t_sim, false);
      publish_status();
    }
    return got;
  }

  /// No SHIP_STATE for the timeout: an alarm, and (realtime) midships or hold.
  void on_silence() {
    if (!stale_) {
      std::fprintf(stderr, "autopilot: no SHIP_STATE for %.1f s: alarm, %s\n", o_.common.timeout_s,
                   lockstep_ ? "waiting (lockstep)" : (o_.hold_on_stale ? "holding the rudder" : "midships"));
    }
    stale_ = true;
    if (!lockstep_ && mono_s() - last_status_ >= o_.common.dt) {
      if (!o_.hold_on_stale) command_ = 0.0;
      publish_cmd(command_, -1, 0, std::isfinite(last_t_) ? last_t_ : 0.0, true);
      publish_status();
    }
  }

  const PilotNodeOptions& o_;
  std::unique_ptr<Autopilot> pilot_;
  Law* law_;
  lcm::LCM& lcm_;
  const bool lockstep_;
  const Channels& ch_;
  Rejects rejects_;
  ShipStateContinuity continuity_;
  long implausible_ = 0;
  Inbox<ship_state_t> states_;
  Inbox<heading_setpoint_t> setpoints_;
  Stamp cmd_stamp_, status_stamp_;
  int64_t answers_ = -1, answers_source_ = 0;  // the last state answered, and its ship
  double last_t_ = NAN, command_ = 0.0, last_state_ = mono_s(), last_status_ = 0.0;
  bool stale_ = false;
  int64_t sp_source_ = 0;  // who gave the last course order
  double sp_switch_ = -1e9;
  int sp_switches_ = 0;
};

}  // namespace

int run_pilot_node(const PilotNodeOptions& o) {
  std::unique_ptr<Autopilot> pilot;
  try {
    pilot = std::make_unique<Autopilot>(o.law.make(), o.max_rudder_deg * kRad,
                                        std::isfinite(o.setpoint_deg) ? o.setpoint_deg * kRad : NAN);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "autopilot: %s\n", e.what());
    return kExitBadInput;
  }
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "autopilot", o.common.lcm_url)) return kExitLcm;
  const SignedLcm signed_lcm(lcm, o.common.key, "autopilot");
  PilotLoop loop(o, std::move(pilot), lcm);
  std::fprintf(stderr, "autopilot: LCM: %s\n", deliver_only_subscribed(lcm, o.common.lcm_url).c_str());
  return loop.run();
}

}  // namespace nomoto
