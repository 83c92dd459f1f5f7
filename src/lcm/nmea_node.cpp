// The NMEA 0183 bridge's loop (nodes.hpp, run_nmea_node):
//
//   SHIP_STATE --> sentences at their rates (ship time) --> the wire (nmea_wire.hpp): UDP, TCP, a serial line or a pty
//
// Each new tick of the authoritative ship (a repeat of a waiting lockstep
// ship is not a new tick) is due sentences by ship time: a sentence of rate f
// goes out at the first tick at or after each multiple of 1/f, so that
// lockstep and realtime runs write the same sentences. The position is dead
// reckoned from the start position by the speed and the heading (a Nomoto
// ship has no drift: course over ground = heading), on the sphere's local
// tangent plane (R = 6,371 km).
#include <termios.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "nmea_command.hpp"
#include "nmea_wire.hpp"
#include "node_util.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/io/nmea.hpp"
#include "nomoto/recorder_ack_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto {
using namespace lcm_node;

namespace {

constexpr double kEarthRadius = 6371000.0;

/// The bridge as the rudder command's authority (--command-udp): each new
/// ship state answered with the heading controller's last valid order, or
/// midships (flagged) once it is older than the timeout; AUTOPILOT_STATUS
/// as an autopilot's (the ship waits for one); HTC's heading to steer as a
/// HEADING_SETPOINT, answered by HTD.
class CommandAuthority {
 public:
  CommandAuthority(const NmeaNodeOptions& o, lcm::LCM& lcm)
      : o_(o), lcm_(lcm), in_(o.command_port, o.accept_talker, o.max_rudder_deg) {
    std::fprintf(stderr, "nmea: the rudder command's authority: ROR and HTC on UDP port %d%s\n", o.command_port,
                 o.accept_talker.empty() ? "" : (", talker " + o.accept_talker).c_str());
    status(-1, 0);
  }
  void poll() {
    in_.poll(mono_s());
    const double h = in_.take_heading();
    if (std::isfinite(h)) {
      heading_ = h;
      heading_setpoint_t sp{};
      sp_stamp_(sp);
      sp.setpoint = h * kRad;
      lcm_node::publish(lcm_, o_.common.channels.heading_setpoint, sp);
    }
    if (mono_s() - last_status_ > 0.5) status(answers_, answers_source_);
  }
  /// The command answering `m`; an HTD for the outputs in *htd where a
  /// heading command is in force.
  void answer(const ship_state_t& m, std::string* htd) {
    poll();
    const bool fresh = std::isfinite(in_.rudder_at()) && mono_s() - in_.rudder_at() <= o_.common.timeout_s;
    if (fresh != fresh_) {
      std::fprintf(stderr, fresh ? "nmea: rudder orders coming: steering\n"
                                 : "nmea: no valid rudder order for %.1f s: midships (alarm)\n", o_.common.timeout_s);
      fresh_ = fresh;
    }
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
    if (std::isfinite(heading_)) {
      double psi = std::fmod(m.heading / kRad, 360.0);
      if (psi < 0) psi += 360;
      // HTD echoes the command: its mode, the heading to steer (H, S) or the
      // track (T) in its field, the own heading in field 17
      char b[128];
      if (in_.mode() == 'T') std::snprintf(b, sizeof b, "HTD,V,,,T,N,,,,,,,%.1f,T,A,A,A,%.1f", heading_, psi);
      else std::snprintf(b, sizeof b, "HTD,V,,,%c,N,,,,,%.1f,,,T,A,A,A,%.1f", in_.mode(), heading_, psi);
      *htd = nmea_sentence(o_.talkers.rudder + b);
    }
  }
  const NmeaCommandInput& input() const { return in_; }

 private:
  void status(int64_t seq, int64_t source) {
    autopilot_status_t s{};
    status_stamp_(s);
    s.answers_seq = seq;
    s.answers_source = source;
    s.law = fresh_ ? "nmea" : "safe";
    s.setpoint = std::isfinite(heading_) ? heading_ * kRad : 0.0;
    s.command = command_;
    const long refused = in_.counts().refused();
    s.alarms = (refused > reported_ ? autopilot_status_t::ALARM_REJECTED : 0) | (fresh_ ? 0 : autopilot_status_t::ALARM_STALE_STATE);
    reported_ = refused;
    s.rejected_range = static_cast<int32_t>(refused);
    s.status = s.alarms;
    lcm_node::publish(lcm_, o_.common.channels.autopilot_status, s);
    last_status_ = mono_s();
  }
  const NmeaNodeOptions& o_;
  lcm::LCM& lcm_;
  NmeaCommandInput in_;
  Stamp cmd_stamp_, status_stamp_, sp_stamp_;
  bool fresh_ = false;
  int64_t answers_ = -1, answers_source_ = 0;
  double heading_ = NAN, command_ = 0, last_status_ = 0;
  long reported_ = 0;
};

/// A tick's sentences: each due by ship time (a sentence of rate f at the
/// first tick at or after each multiple of 1/f), the position dead reckoned.
class TickSentences {
 public:
  explicit TickSentences(const NmeaNodeOptions& o) : o_(o), names_(nmea_sentence_names()) {}
  std::vector<std::string> of(const ship_state_t& m) {
    const double t = m.t_sim, psi = m.heading / kRad, u = m.speed;
    if (std::isfinite(last_t_)) {  // trapezoid on the tangent plane
      const double h = t - last_t_;
      x_ += 0.5 * h * (last_u_ * std::cos(last_heading_) + u * std::cos(m.heading));
      y_ += 0.5 * h * (last_u_ * std::sin(last_heading_) + u * std::sin(m.heading));
    }
    last_t_ = t, last_heading_ = m.heading, last_u_ = u;
    const double lat = o_.start_lat_deg + x_ / kEarthRadius / kRad;
    const double lon = o_.start_lon_deg + y_ / (kEarthRadius * std::cos(o_.start_lat_deg * kRad)) / kRad;
    const double utc = o_.start_utc_s + t, kn = u / kKnotMps;
    const auto& T = o_.talkers;
    std::vector<std::string> out;
    for (const std::string& name : names_) {
      const auto r = o_.rates.find(name);
      if (r == o_.rates.end() || !(r->second > 0)) continue;
      double& next = due_[name];
      if (t + 1e-9 < next) continue;
      next = (std::floor(t * r->second + 1e-9) + 1) / r->second;
      if (name == "zda") out.push_back(nmea_zda(T.gnss, utc));
      if (name == "hdt") out.push_back(nmea_hdt(T.heading, psi));
      if (name == "ths") out.push_back(nmea_ths(T.heading, psi, 'S'));  // S: simulator mode
      if (name == "rot") out.push_back(nmea_rot(T.heading, m.yaw_rate / kRad * 60));
      if (name == "rsa") out.push_back(nmea_rsa(T.rudder, m.rudder / kRad));
      if (name == "vhw") out.push_back(nmea_vhw(T.speed, psi, kn));
      if (name == "rmc") out.push_back(nmea_rmc(T.gnss, utc, lat, lon, kn, psi));
      if (name == "gga") out.push_back(nmea_gga(T.gnss, utc, lat, lon));
      if (name == "vtg") out.push_back(nmea_vtg(T.gnss, psi, kn));
    }
    count_ += static_cast<long>(out.size());
    return out;
  }
  long count() const { return count_; }

 private:
  const NmeaNodeOptions& o_;
  const std::vector<std::string> names_;
  std::map<std::string, double> due_;  // next ship time each sentence is due
  double x_ = 0, y_ = 0, last_t_ = NAN, last_heading_ = 0, last_u_ = 0;  // (heading in rad)
  long count_ = 0;
};

/// Lockstep: NMEA_ACK of each tick once its sentences are written (a
/// blocking line: taken by the line's reader), for a ship run with
/// --wait-nmea; a hello twice a second tells a waiting ship the bridge is
/// there. Realtime: nothing.
class TickAck {
 public:
  TickAck(lcm::LCM& lcm, const std::string& channel, bool lockstep) : lcm_(lcm), channel_(channel), on_(lockstep) {}
  void operator()(int64_t seq, int64_t source) {
    if (!on_) return;
    recorder_ack_t a{};
    stamp_(a);
    a.acked_seq = seq;
    a.acked_source = source;
    a.recorded = acked_ += seq >= 0;
    lcm_node::publish(lcm_, channel_, a);
  }
  void hello() {
    if (mono_s() - last_hello_ < 0.5) return;
    (*this)(-1, 0);
    last_hello_ = mono_s();
  }

 private:
  lcm::LCM& lcm_;
  const std::string channel_;
  const bool on_;
  Stamp stamp_;
  long acked_ = 0;
  double last_hello_ = -1e9;
};

}  // namespace

// (in the order a tick writes them: the time first, for a log's clock)
std::vector<std::string> nmea_sentence_names() { return {"zda", "hdt", "ths", "rot", "rsa", "vhw", "rmc", "gga", "vtg"}; }

/// The longest each sentence gets (its fields at their widest), for the
/// byte budget of a serial line.
static int longest(const std::string& name) {
  if (name == "rmc") return 72;
  if (name == "gga") return 74;
  if (name == "vhw" || name == "vtg") return 44;
  if (name == "zda") return 38;
  return 24;
}

std::string check_nmea_options(const NmeaNodeOptions& o, double dt) {
  const auto names = nmea_sentence_names();
  for (const auto& [name, rate] : o.rates) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      return "--rates: unknown sentence '" + name + "' (known: zda, hdt, ths, rot, rsa, vhw, rmc, gga, vtg)";
    if (!(rate >= 0 && rate <= 50)) return "--rates " + name + "=" + std::to_string(rate) + ": must be in [0, 50] Hz";
    if (rate > 1 / dt + 1e-9)
      return "--rates " + name + "=" + std::to_string(rate) + ": above the ship's tick (" + std::to_string(1 / dt) +
             " Hz): a sentence per tick at most";
  }
  if (o.udp.empty() && o.tcp_port < 0 && !o.pty && o.serial.empty() && o.command_port < 0)
    return "no output: give --udp HOST:PORT, --tcp PORT, --pty or --serial DEVICE";
  if ((o.pty || !o.serial.empty()) && baud_flag(o.baud) == B0)
    return "--baud " + std::to_string(o.baud) + ": one of 4800, 9600, 19200, 38400, 57600, 115200";
  if (o.pty || !o.serial.empty()) {
    double bytes = 0;
    for (const auto& [name, rate] : o.rates) bytes += rate * (longest(name) + 2);
    const double capacity = o.baud / 10.0;  // 8N1: ten bits a character
    if (bytes > capacity) {
      char b[256];
      std::snprintf(b, sizeof b,
                    "the sentences need %.0f bytes/s, a %d baud line carries %.0f (ten bits a character): lower --rates "
                    "or raise --baud (IEC 61162-2 runs at 38400)",
                    bytes, o.baud, capacity);
      return b;
    }
  }
  if (!(std::abs(o.start_lat_deg) <= 89 && std::abs(o.start_lon_deg) <= 180)) return "--start: latitude within +-89, longitude within +-180";
  return "";
}

int run_nmea_node(const NmeaNodeOptions& o) {
  const std::string bad = check_nmea_options(o, o.common.dt);
  if (!bad.empty()) throw std::invalid_argument(bad);
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "nomoto-nmea", o.common.lcm_url)) return kExitLcm;
  const SignedLcm signed_lcm(lcm, o.common.key, "nomoto-nmea");
  Rejects rejects;
  const bool lockstep = o.common.clock == Clock::kLockstep;
  Inbox<ship_state_t> states(
      lcm, o.common.channels.ship_state,
      [](const ship_state_t& m) {
        if (!finite_all({m.t_sim, m.heading, m.yaw_rate, m.speed, m.rudder})) return Verdict::kNonFinite;
        return m.t_sim >= 0 && std::abs(m.rudder) <= M_PI / 2 ? Verdict::kOk : Verdict::kRange;
      },
      rejects, /*allow_repeat=*/true, Authority{true, o.common.accept_source, o.common.timeout_s});
  Wire wire(o);
  std::unique_ptr<CommandAuthority> command;
  if (o.command_port >= 0) command = std::make_unique<CommandAuthority>(o, lcm);
  std::fprintf(stderr, "nmea: LCM: %s\n", deliver_only_subscribed(lcm, o.common.lcm_url).c_str());
  TickSentences sentences(o);
  std::vector<double> latency_us;
  int64_t last_seq = -1, last_source = 0;
  long resyncs = 0;
  std::fprintf(stderr, "nmea: %s clock; sentences:", lockstep ? "lockstep" : "realtime");
  for (const auto& [n, r] : o.rates)
    if (r > 0) std::fprintf(stderr, " %s %g Hz", n.c_str(), r);
  std::fprintf(stderr, "\n");
  TickAck ack(lcm, o.common.channels.nmea_ack, lockstep);
  bool ended = false;
  while (!stop_requested() && !ended) {
    pump(lcm, command ? 0.005 : 0.05);
    ack.hello();
    wire.accept_clients();
    if (command) command->poll();
    ship_state_t m;
    while (states.pop(&m)) {
      // a new ship (a take-over), or the inbox following a source that
      // restarted its count: from its seq on (the bridge once kept a
      // spoofed seq + 500,000 and went silent for the rest of the run)
      if (m.source != last_source || states.resyncs() != resyncs) last_seq = -1;
      last_source = m.source, resyncs = states.resyncs();
      if (m.seq <= last_seq) {  // a waiting ship's repeat: written already (the ack again, were it lost)
        if (m.seq == last_seq) ack(m.seq, m.source);
        continue;
      }
      last_seq = m.seq;
      for (const std::string& sentence : sentences.of(m)) wire.send(sentence);
      if (command) {
        std::string htd;
        command->answer(m, &htd);
        if (!htd.empty()) wire.send(htd);
      }
      latency_us.push_back(static_cast<double>(wall_utime() - m.utime));
      ack(m.seq, m.source);
      if (m.status & ship_state_t::END) ended = true;
    }
  }
  std::fprintf(stderr, "nmea: %ld sentences, %ld bytes, %zu ticks; SHIP_STATE to the wire p50 %.0f us, p99 %.0f us; "
                       "%d inputs rejected, %ld send errors, %ld sentences the line could not take%s\n",
               sentences.count(), wire.bytes(), latency_us.size(), quantile(latency_us, 0.5), quantile(latency_us, 0.99), rejects.total(), wire.send_errors(), wire.dropped(),
               ended ? "" : " (stopped before the ship's end)");
  if (command) std::fprintf(stderr, "nmea: commands from talker %s: %s\n", command->input().talker().empty() ? "(none)" : command->input().talker().c_str(),
                           command->input().counts().describe().c_str());
  return kExitOk;
}

}  // namespace nomoto
