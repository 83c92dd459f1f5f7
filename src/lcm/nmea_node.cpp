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
#include <arpa/inet.h>
#include <termios.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "nmea_authority.hpp"
#include "nmea_wire.hpp"
#include "node_util.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/io/nmea.hpp"
#include "nomoto/recorder_ack_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto {
using namespace lcm_node;

namespace {

constexpr double kEarthRadius = 6371000.0;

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
  if (o.command_port >= 0) {
    if (o.command_port < 1 || o.command_port > 65535) return "--command-udp " + std::to_string(o.command_port) + ": a port in [1, 65535]";
    in_addr a{};
    if (inet_pton(AF_INET, o.command_bind.c_str(), &a) != 1) return "--command-bind '" + o.command_bind + "': not an IPv4 address";
    for (const auto& p : o.allow_peers) {
      int port = 0;
      if (!parse_peer(p, &a, &port)) return "--allow-peer '" + p + "': expected an IPv4 ADDR or ADDR:PORT";
    }
    if (!(o.max_order_hz >= 1 && o.max_order_hz <= 1000))
      return "--max-order-hz " + fmt(o.max_order_hz) + ": must be a number in [1, 1000] orders a second";
    if (!(o.max_rudder_deg > 0 && o.max_rudder_deg <= 90))
      return "--max-rudder-deg " + fmt(o.max_rudder_deg) + ": must be a number in (0, 90] deg";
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
    if (command) {
      command->poll();
      for (const std::string& alr : command->take_sentences()) wire.send(alr);
    }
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
        std::vector<std::string> answers;  // alarms, HTD
        command->answer(m, &answers);
        for (const std::string& a : answers) wire.send(a);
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
  if (command) std::fprintf(stderr, "nmea: %s\n", command->report().c_str());
  return kExitOk;
}

}  // namespace nomoto
