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
  // lockstep: the autopilot's silence counted in the ship's states (see Authority)
  const Inbox<ship_state_t>* ships_seen = nullptr;
  Authority cmd_authority{true, o.common.accept_source, o.common.timeout_s};
  if (lockstep)
    cmd_authority.clock = [&ships_seen, &o]() {
      return ships_seen ? ship_state_clock(ships_seen->accepted(), o.common.timeout_s) : 0.0;
    };
  Inbox<rudder_cmd_t> cmds(
      lcm, o.common.channels.rudder_cmd,
      [](const rudder_cmd_t& m) {
        // A command beyond the gear's limit is an order to go hard over: the
        // gear saturates it and flags it; only non-finite values are refused.
        if (!finite_all({m.angle, m.t_sim})) return Verdict::kNonFinite;
        if (m.t_sim < 0) return Verdict::kRange;
        return Verdict::kOk;
      },
      rejects, false, cmd_authority);
  // The ship reports the rudder it integrates with: a gear (re)started
  // mid-run takes that angle instead of 0 until its first command, so a
  // restart never jumps the rudder (a HIL gear would read its own sensor).
  Rejects ship_rejects;
  Inbox<ship_state_t> ships(
      lcm, o.common.channels.ship_state,
      [&](const ship_state_t& m) {
        if (!finite_all({m.rudder, m.t_sim})) return Verdict::kNonFinite;
        if (std::abs(m.rudder) > o.gear.max_deg * kRad + 1e-9 || m.t_sim < 0) return Verdict::kRange;
        return Verdict::kOk;
      },
      ship_rejects, true, Authority{true, 0, o.common.timeout_s});
  ships_seen = &ships;
  SteeringGear gear(o.gear);
  Stamp stamp;
  int64_t answers = -1, answers_source = 0;  // the tick (and its ship) the last command answered
  double t_sim = 0.0, t_gear = 0.0;  // the gear's own time: ship time in lockstep, monotonic in realtime
  const double t_start = mono_s();
  double last_pub = 0.0, last_cmd = mono_s();
  bool stale = false;
  auto now_gear = [&]() { return lockstep ? t_gear : mono_s() - t_start; };
  auto publish = [&]() {
    rudder_state_t m = to_message(gear.report(now_gear()));
    stamp(m);
    m.answers_seq = answers;
    m.answers_source = answers_source;
    m.t_sim = t_sim;
    m.status = (stale ? rudder_state_t::STALE_INPUT : 0) |
               (rejects.fresh() ? rudder_state_t::REJECTED_INPUT : 0) |
               (rejects.fresh_foreign() ? rudder_state_t::FOREIGN_SOURCE : 0);
    lcm.publish(o.common.channels.rudder_state, &m);
    last_pub = mono_s();
  };
  if (!lockstep) precise_timers();
  std::fprintf(stderr, "gear: max %g deg, rate %g deg/s, lag %g s, dead zone %g deg, %s clock\n", o.gear.max_deg,
               o.gear.rate_degps, o.gear.lag_s, o.gear.deadzone_deg, lockstep ? "lockstep" : "realtime");
  bool commanded = false;
  auto adopt = [&]() {  // before the first command: the rudder the ship last reported
    ship_state_t m;
    bool got = false;
    while (ships.pop(&m)) got = true;
    if (!got || commanded) return false;
    if (lockstep) t_gear = std::max(t_gear, m.t_sim);
    t_sim = m.t_sim;
    if (std::abs(m.rudder - gear.angle(now_gear())) > 1e-12) {
      gear.reset(now_gear(), m.rudder);
      std::fprintf(stderr, "gear: took the ship's rudder %.3f deg at t = %.1f s\n", m.rudder / kRad, m.t_sim);
    }
    return true;
  };
  // a ship already running publishes within its tick (or its lockstep repeat):
  // wait for it briefly before the first answer
  for (const double w0 = mono_s(); mono_s() - w0 < 0.5 && !stop_requested();) {
    pump(lcm, 0.02);
    if (adopt()) break;
  }
  publish();  // tells the ship the gear is there
  const double period = 1.0 / o.publish_hz;
  while (!stop_requested()) {
    pump(lcm, lockstep ? 0.05 : std::min(period, 0.01));
    if (adopt()) publish();
    rudder_cmd_t c;
    while (cmds.pop(&c)) {
      if (lockstep && c.t_sim < t_gear - 1e-9) {
        // Ship time went back: the ship began a new run (it restarted). The
        // rudder stays where it is, at rest, on the new run's clock.
        const double at = gear.angle(t_gear);
        std::fprintf(stderr, "gear: ship time went back from %.1f to %.1f s (a new run): the rudder stays at %.3f deg\n",
                     t_gear, c.t_sim, at / kRad);
        gear.reset(c.t_sim, at);
        t_gear = c.t_sim;
      }
      if (lockstep) t_gear = std::max(t_gear, c.t_sim);
      const double t = now_gear();
      gear.command(t, c.angle);
      commanded = true;
      answers = c.answers_seq;
      answers_source = c.answers_source;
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

}  // namespace nomoto
