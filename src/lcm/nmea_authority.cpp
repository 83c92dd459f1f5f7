// The bridge as the rudder command's authority (nmea_authority.hpp).
#include "nmea_authority.hpp"

#include <cstdio>

#include "nmea_order.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/io/nmea.hpp"
#include "nomoto/rudder_cmd_t.hpp"

namespace nomoto::lcm_node {

namespace {
double wrap180(double d) {
  d = std::fmod(d, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  return d;
}
}  // namespace

CommandAuthority::CommandAuthority(const NmeaNodeOptions& o, lcm::LCM& lcm)
    : o_(o),
      lcm_(lcm),
      in_(CommandRules{o.accept_talker, o.max_rudder_deg, o.max_order_hz}),
      port_(o.command_port, o.command_bind, o.allow_peers) {
  std::fprintf(stderr, "nmea: the rudder command's authority: ROR and HTC on %s; talker %s; at most %s orders a second\n",
               port_.describe().c_str(), o.accept_talker.empty() ? "the first heard" : o.accept_talker.c_str(),
               fmt(o.max_order_hz).c_str());
  stale_.on = true;  // (no order yet: midships)
  status(-1, 0);
}

void CommandAuthority::set_alarm(Alarm& a, bool on, const std::string& line) {
  if (on == a.on) return;
  a.on = on;
  if (on) ++a.raised;
  if (worth_a_line(static_cast<int>(a.raised))) std::fprintf(stderr, "nmea: %s\n", line.c_str());
  pending_.push_back(nmea_alr(o_.talkers.rudder, o_.start_utc_s + (std::isfinite(last_t_) ? last_t_ : 0), a.number, on, a.text));
}

void CommandAuthority::publish_setpoint() {
  heading_setpoint_t sp{};
  sp_stamp_(sp);
  sp.setpoint = heading_ * kRad;
  lcm_node::publish(lcm_, o_.common.channels.heading_setpoint, sp);
  ++setpoints_;
}

void CommandAuthority::poll() {
  const double now = mono_s();
  port_.poll(in_, now);
  set_alarm(rate_, in_.over_rate(now),
            rate_.on ? "orders within the rate again (" + std::to_string(in_.counts().over_rate) + " refused above it so far)"
                     : "orders above the rate (alarm)");
  const double h = in_.take_heading();
  if (std::isfinite(h)) {
    target_ = h;
    // a rate of turn: the setpoint turns from where it is (or the ship's heading) at the ticks; else at once
    if (!std::isfinite(in_.rate_of_turn_dpm())) {
      heading_ = h;
      publish_setpoint();
    } else if (!std::isfinite(heading_)) {
      heading_ = last_psi_;  // (NaN before the first tick: from the heading of the first)
    }
  }
  if (mono_s() - last_status_ > 0.5) status(answers_, answers_source_);
}

std::vector<std::string> CommandAuthority::take_sentences() {
  std::vector<std::string> s;
  s.swap(pending_);
  return s;
}

void CommandAuthority::answer(const ship_state_t& m, std::vector<std::string>* out) {
  poll();
  double psi = std::fmod(m.heading / kRad, 360.0);
  if (psi < 0) psi += 360;
  const double dt = std::isfinite(last_t_) && m.t_sim > last_t_ ? m.t_sim - last_t_ : 0.0;
  last_t_ = m.t_sim, last_psi_ = psi;
  if (std::isfinite(target_) && !std::isfinite(heading_)) heading_ = psi;
  if (std::isfinite(target_) && heading_ != target_) {
    const double rate = in_.rate_of_turn_dpm();
    heading_ = heading_toward(heading_, target_, std::isfinite(rate) ? rate / 60 * dt : 360.0);
    publish_setpoint();
  }
  const bool fresh = std::isfinite(in_.rudder_at()) && mono_s() - in_.rudder_at() <= o_.common.timeout_s && !rate_.on;
  char line[96];
  std::snprintf(line, sizeof line, "no valid rudder order for %.1f s: midships (alarm)", o_.common.timeout_s);
  set_alarm(stale_, !fresh, fresh ? "rudder orders coming: steering" : line);
  const double limit = in_.off_heading_deg();
  const double off = std::isfinite(heading_) ? std::abs(wrap180(psi - heading_)) : 0.0;
  set_alarm(off_heading_, std::isfinite(limit) && off > limit,
            "off heading: " + fmt(off, 3) + " deg from the heading to steer " + fmt(heading_, 4) +
                (off > limit ? ", beyond HTC's off-heading limit " : ", within HTC's off-heading limit ") + fmt(limit) +
                " deg" + (off > limit ? " (alarm)" : ""));
  rudder_cmd_t c{};
  cmd_stamp_(c);
  c.answers_seq = answers_ = m.seq;
  c.answers_source = answers_source_ = m.source;
  c.t_sim = m.t_sim;
  c.angle = command_ = fresh ? in_.rudder_rad() : 0.0;
  c.law = fresh ? "nmea" : "safe";
  c.status = fresh ? 0 : rudder_cmd_t::STALE_INPUT;
  lcm_node::publish(lcm_, o_.common.channels.rudder_cmd, c);
  status(m.seq, m.source);
  for (auto& s : take_sentences()) out->push_back(std::move(s));
  if (std::isfinite(heading_)) {
    // HTD echoes the command: its mode, the heading to steer (H, S) or the
    // track (T) in its field, the own heading in field 17
    char b[128];
    if (in_.mode() == 'T') std::snprintf(b, sizeof b, "HTD,V,,,T,N,,,,,,,%.1f,T,A,A,A,%.1f", heading_, psi);
    else std::snprintf(b, sizeof b, "HTD,V,,,%c,N,,,,,%.1f,,,T,A,A,A,%.1f", in_.mode(), heading_, psi);
    out->push_back(nmea_sentence(o_.talkers.rudder + b));
  }
}

void CommandAuthority::status(int64_t seq, int64_t source) {
  autopilot_status_t s{};
  status_stamp_(s);
  s.answers_seq = seq;
  s.answers_source = source;
  s.law = stale_.on ? "safe" : "nmea";
  s.setpoint = std::isfinite(heading_) ? heading_ * kRad : 0.0;
  s.error = std::isfinite(heading_) && std::isfinite(last_psi_) ? wrap180(last_psi_ - heading_) * kRad : 0.0;
  s.command = command_;
  const long refused = in_.counts().refused();
  s.alarms = (refused > reported_ || rate_.on ? autopilot_status_t::ALARM_REJECTED : 0) |
             (stale_.on ? autopilot_status_t::ALARM_STALE_STATE : 0) | (off_heading_.on ? autopilot_status_t::ALARM_OFF_COURSE : 0);
  reported_ = refused;
  s.rejected_range = static_cast<int32_t>(std::min<long>(refused, INT32_MAX));
  s.status = s.alarms;
  lcm_node::publish(lcm_, o_.common.channels.autopilot_status, s);
  last_status_ = mono_s();
}

std::string CommandAuthority::report() const {
  const auto& t = in_.talker();
  return "commands from talker " + (t.empty() ? std::string("(none)") : t) + ": " + in_.counts().describe() + "; " +
         std::to_string(setpoints_) + " setpoints published; alarms raised: orders above the rate " +
         std::to_string(rate_.raised) + ", off heading " + std::to_string(off_heading_.raised) + ", no valid rudder order " +
         std::to_string(stale_.raised);
}

}  // namespace nomoto::lcm_node
