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
  ShipStateContinuity continuity;
  long implausible = 0;
  Inbox<ship_state_t> states(
      lcm, ch.ship_state,
      [&](const ship_state_t& m) {
        if (!finite_all({m.t_sim, m.heading, m.yaw_rate, m.speed, m.rudder})) return Verdict::kNonFinite;
        if (!(m.speed > o.speed_min_mps) || std::abs(m.yaw_rate) > kImplausibleYawRateRadps || std::abs(m.rudder) > M_PI / 2 ||
            m.t_sim < 0)
          return Verdict::kRange;
        const std::string why = continuity.check(m);
        if (!why.empty()) {
          say_refused("autopilot", ch.ship_state, m, why, &implausible);
          return Verdict::kRange;
        }
        return Verdict::kOk;
      },
      rejects, /*allow_repeat=*/true, Authority{true, o.common.accept_source, o.common.timeout_s});
  Inbox<heading_setpoint_t> setpoints(
      lcm, ch.heading_setpoint,
      [](const heading_setpoint_t& m) {
        if (!std::isfinite(m.setpoint)) return Verdict::kNonFinite;
        // a course is an angle: beyond +-1e4 rad (some 1,600 turns) it is no course
        return std::abs(m.setpoint) <= 1e4 ? Verdict::kOk : Verdict::kRange;
      },
      rejects);
  Stamp cmd_stamp, status_stamp;
  int64_t answers = -1, answers_source = 0;  // the last state answered, and its ship
  double last_t = NAN, command = 0.0, last_state = mono_s(), last_status = 0.0;
  bool stale = false;
  int64_t sp_source = 0;  // who gave the last course order
  double sp_switch = -1e9;
  int sp_switches = 0;
  auto publish_status = [&]() {
    autopilot_status_t s{};
    status_stamp(s);
    s.answers_seq = answers;
    s.answers_source = answers_source;
    s.law = stale ? "safe" : law->name();
    s.setpoint = std::isfinite(pilot->setpoint()) ? pilot->setpoint() : 0.0;
    s.error = pilot->error();
    s.command = command;
    s.alarms = (stale ? autopilot_status_t::ALARM_STALE_STATE : 0) |
               (rejects.fresh() ? autopilot_status_t::ALARM_REJECTED : 0) |
               (rejects.fresh_foreign() ? autopilot_status_t::ALARM_FOREIGN_SOURCE : 0) |
               (states.authority().took_over_within(5.0) ? autopilot_status_t::ALARM_TAKEOVER : 0) |
               (mono_s() - sp_switch <= 5.0 ? autopilot_status_t::ALARM_SETPOINT_SOURCE : 0);
    s.rejected_nonfinite = rejects.nonfinite;
    s.rejected_range = rejects.range;
    s.rejected_type = rejects.type;
    s.rejected_order = rejects.order;
    s.status = s.alarms;
    lcm.publish(ch.autopilot_status, &s);
    last_status = mono_s();
  };
  auto publish_cmd = [&](double angle, int64_t ans, int64_t ans_source, double t_sim, bool safe) {
    rudder_cmd_t c{};
    cmd_stamp(c);
    c.answers_seq = ans;
    c.answers_source = ans_source;
    c.t_sim = t_sim;
    c.angle = angle;
    c.law = safe ? "safe" : law->name();
    c.status = safe ? rudder_cmd_t::STALE_INPUT : 0;
    lcm.publish(ch.rudder_cmd, &c);
  };
  if (!lockstep) precise_timers();
  std::fprintf(stderr, "autopilot: %s, %s clock\n", o.law.describe().c_str(), lockstep ? "lockstep" : "realtime");
  publish_status();  // tells the ship the autopilot is there
  while (!stop_requested()) {
    pump(lcm, lockstep ? 0.05 : 0.01);
    heading_setpoint_t sp;
    while (setpoints.pop(&sp)) {
      // HEADING_SETPOINT is open to every operator; an order from another
      // source than the last one's is an alarm (two operators, or a rogue)
      if (sp_source != 0 && sp.source != sp_source) {
        sp_switch = mono_s();
        if (worth_a_line(++sp_switches))
          std::fprintf(stderr, "autopilot: course %.3f deg ordered by source %lld (the last order came from %lld): alarm\n",
                       sp.setpoint / kRad, (long long)sp.source, (long long)sp_source);
      }
      sp_source = sp.source;
      pilot->set_setpoint(sp.setpoint);
    }
    ship_state_t s;
    bool got = false;
    while (states.pop(&s)) {
      got = true;
      if (std::isfinite(last_t) && s.t_sim < last_t - 1e-9) {
        // the ship began a new run (it restarted): the helmsman starts again too
        std::fprintf(stderr, "autopilot: ship time went back from %.1f to %.1f s (a new run): law reset\n", last_t,
                     s.t_sim);
        pilot->reset();
      }
      try {
        command = pilot->step(s.t_sim, s.heading, s.yaw_rate, s.rudder_at_limit);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "autopilot: %s: commanding midships\n", e.what());
        command = 0.0;
      }
      last_t = s.t_sim;
      answers = s.seq;
      answers_source = s.source;
      if (stale) std::fprintf(stderr, "autopilot: SHIP_STATE back: steering again\n");
      stale = false;
      last_state = mono_s();
      publish_cmd(command, s.seq, s.source, s.t_sim, false);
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
        publish_cmd(command, -1, 0, std::isfinite(last_t) ? last_t : 0.0, true);
        publish_status();
      }
    }
    if (mono_s() - last_status > 0.5) publish_status();
  }
  return kExitOk;
}

}  // namespace nomoto
