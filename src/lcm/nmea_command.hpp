#pragma once
// The NMEA bridge's input from a heading control system under test
// (private to src/lcm/): ROR (rudder order) and HTC (heading/track control
// command) sentences on a UDP port, each checked before it is used:
//  - the sentence: its checksum and address (parse_nmea);
//  - the talker: the one named (--accept-talker) or the first heard; another
//    is foreign, refused;
//  - the fields: ROR's starboard (or single) order present, status A, within
//    the gear's travel; HTC's steering mode H or S (heading control: the
//    heading to steer, field 10) or T (track control: the commanded track,
//    field 12, which a Nomoto ship, without drift, steers as a heading),
//    that field present and in [0, 360], its reference true (field 13 T or
//    empty: the bridge knows no variation); modes M and R (manual, rudder
//    control) are refused: rudder orders come as ROR;
// and counted by reason when refused (never used). An order older than the
// timeout is stale: the bridge commands midships and flags it.
#include <netinet/in.h>

#include <cmath>
#include <string>

namespace nomoto::lcm_node {

struct CommandCounts {
  long accepted = 0, bad_sentence = 0, foreign_talker = 0, empty_field = 0, out_of_range = 0, other = 0;
  long refused() const { return bad_sentence + foreign_talker + empty_field + out_of_range; }
  std::string describe() const;
};

class NmeaCommandInput {
 public:
  /// Binds UDP `port` on every interface (port < 0: no socket, lines given
  /// to line() only); `max_rudder_deg` bounds ROR.
  NmeaCommandInput(int port, const std::string& accept_talker, double max_rudder_deg);
  ~NmeaCommandInput();
  int fd() const { return fd_; }
  /// Reads every datagram waiting; `now` on the monotonic clock.
  void poll(double now);
  /// The last valid rudder order [rad] and when it came (NaN: none yet).
  double rudder_rad() const { return rudder_rad_; }
  double rudder_at() const { return rudder_at_; }
  /// A heading to steer [deg] taken since the last call (NaN: none).
  double take_heading();
  /// The steering mode of the last HTC taken (H, S or T; 0: none yet).
  char mode() const { return mode_; }
  /// Checks and takes one sentence's text (as poll() does each line).
  void line(const std::string& text, double now);
  const CommandCounts& counts() const { return counts_; }
  const std::string& talker() const { return talker_; }

 private:
  void refuse(long* counter, const std::string& why);
  int fd_ = -1;
  std::string talker_;
  bool talker_named_ = false;
  double max_rad_;
  double rudder_rad_ = NAN, rudder_at_ = NAN, heading_ = NAN;
  char mode_ = 0;
  CommandCounts counts_;
};

}  // namespace nomoto::lcm_node
