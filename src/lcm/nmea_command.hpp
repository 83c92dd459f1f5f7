#pragma once
// The NMEA bridge's input from a heading control system under test
// (private to src/lcm/): ROR (rudder order) and HTC (heading/track control
// command) sentences on a UDP port, each checked before it is used:
//  - the datagram (CommandPort): the socket is bound to one address
//    (--command-bind, loopback by default), and a datagram from a peer not
//    on the allow-list (--allow-peer ADDR[:PORT], repeatable; none given:
//    every peer that can reach the address) is dropped and counted;
//  - the sentence and its fields (decode_order, nmea_order.hpp): checksum,
//    address, strict numbers, ROR within the gear's travel, HTC's mode,
//    heading and limits;
//  - the talker: the one named (--accept-talker) or the first heard; another
//    is foreign, refused;
//  - the rate: more than `max_orders_hz` orders of the talker in the last
//    second (taken or not) are a faulty or hostile sender: every order is
//    refused until the last second holds no more, the rudder order in force
//    is dropped (midships) and the heading to steer goes back to the one in
//    force before that second (the alarm is the caller's);
//  - HTC's own limits: its rudder limit (field 6) bounds the ROR taken and
//    the order in force; its off-heading limit and rate of turn are kept for
//    the caller.
// Refused sentences are counted by reason, never used.
#include <netinet/in.h>

#include <array>
#include <cmath>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace nomoto::lcm_node {

struct CommandCounts {
  long accepted = 0, bad_sentence = 0, bad_number = 0, foreign_talker = 0, empty_field = 0, out_of_range = 0,
       over_rate = 0, other = 0;
  long foreign_peer = 0;  ///< datagrams from a peer not allowed (dropped before their sentences are read)
  long refused() const { return bad_sentence + bad_number + foreign_talker + empty_field + out_of_range + over_rate; }
  std::string describe() const;
};

struct CommandRules {
  std::string talker;           ///< "": the first heard
  double max_rudder_deg = 35;   ///< the gear's travel: ROR beyond it is refused
  double max_orders_hz = 20;    ///< orders of the talker in any second
};

/// Lines in, orders out: no socket (CommandPort gives it the datagrams' lines).
class NmeaCommandInput {
 public:
  explicit NmeaCommandInput(const CommandRules& rules);
  /// Checks and takes one sentence's text; `now` on the monotonic clock [s].
  void line(const std::string& text, double now);
  /// The rudder order in force [rad], within HTC's rudder limit, and when it
  /// came (NaN: none, or dropped by a rate alarm).
  double rudder_rad() const;
  double rudder_at() const { return rudder_at_; }
  /// A new heading to steer [deg] since the last call (NaN: none).
  double take_heading();
  /// The steering mode of the last HTC taken (H, S or T; 0: none yet).
  char mode() const { return mode_; }
  /// The last HTC's limits (NaN: not given): rudder [deg], off-heading [deg], rate of turn [deg/min].
  double rudder_limit_deg() const { return rudder_limit_deg_; }
  double off_heading_deg() const { return off_heading_deg_; }
  double rate_of_turn_dpm() const { return rate_of_turn_dpm_; }
  /// True while the last second holds more orders than the rules allow.
  bool over_rate(double now);
  const CommandCounts& counts() const { return counts_; }
  CommandCounts& counts() { return counts_; }
  const std::string& talker() const { return talker_; }
  const CommandRules& rules() const { return rules_; }

 private:
  void refuse(long* counter, const std::string& why);
  long orders_in_window(double now);
  void start_over_rate(double now);
  CommandRules rules_;
  std::string talker_;
  bool talker_named_ = false;
  double rudder_deg_ = NAN, rudder_at_ = NAN;
  double heading_ = NAN;        // the heading to steer in force
  bool heading_new_ = false;
  std::deque<std::pair<double, double>> heading_history_;  // (time taken, heading) within the last second
  double heading_settled_ = NAN;  // the heading in force before that second
  double rudder_limit_deg_ = NAN, off_heading_deg_ = NAN, rate_of_turn_dpm_ = NAN;
  char mode_ = 0;
  std::array<long, 10> bins_{};  // orders per tenth of a second, the last second
  long bin_ = -1;                // the tenth of `now` the newest bin counts
  bool over_ = false;
  CommandCounts counts_;
};

/// An IPv4 peer: ADDR or ADDR:PORT (port 0: any). False when `text` is not one.
bool parse_peer(const std::string& text, in_addr* addr, int* port);

/// The UDP socket: bound to `bind_addr`:`port`, datagrams from the peers
/// allowed (`allow` empty: every peer) read into an NmeaCommandInput.
class CommandPort {
 public:
  CommandPort(int port, const std::string& bind_addr, const std::vector<std::string>& allow);
  ~CommandPort();
  CommandPort(const CommandPort&) = delete;
  CommandPort& operator=(const CommandPort&) = delete;
  /// Reads every datagram waiting into `in`; `now` on the monotonic clock.
  void poll(NmeaCommandInput& in, double now);
  /// "UDP 127.0.0.1:10121, from 127.0.0.1 only"
  std::string describe() const;
  /// The port bound (the one the system chose for port 0).
  int port() const;

 private:
  int fd_ = -1;
  std::string where_;
  std::vector<std::pair<in_addr, int>> allow_;
};

}  // namespace nomoto::lcm_node
