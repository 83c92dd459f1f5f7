#pragma once
// The NMEA bridge as the rudder command's authority (--command-udp; private
// to src/lcm/): each new ship state answered with the heading controller's
// rudder order in force, or midships (flagged) once it is older than the
// timeout or dropped by a rate alarm; AUTOPILOT_STATUS as an autopilot's
// (the ship waits for one); HTC's heading to steer as a HEADING_SETPOINT,
// turned towards at HTC's rate of turn where it gives one, answered by HTD.
// Alarms, each a stderr line, an AUTOPILOT_STATUS bit and an ALR sentence
// on the outputs when it comes and when it goes:
//   001 orders above the rate (ALARM_REJECTED while it lasts),
//   002 off heading: the heading further from the heading to steer than
//       HTC's off-heading limit (ALARM_OFF_COURSE),
//   003 no valid rudder order for the timeout: midships (ALARM_STALE_STATE).
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "nmea_command.hpp"
#include "node_util.hpp"
#include "nomoto/lcm/nodes.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto::lcm_node {

class CommandAuthority {
 public:
  CommandAuthority(const NmeaNodeOptions& o, lcm::LCM& lcm);
  /// Reads the port; publishes a new heading to steer and the status.
  void poll();
  /// The command answering `m`; the HTD (where a heading command is in
  /// force) and any alarm's ALR to `out`.
  void answer(const ship_state_t& m, std::vector<std::string>* out);
  /// ALRs raised or cleared between ticks (by poll), taken once.
  std::vector<std::string> take_sentences();
  const NmeaCommandInput& input() const { return in_; }
  int port() const { return port_.port(); }
  std::string report() const;

 private:
  struct Alarm {
    int number;
    const char* text;
    bool on = false;
    long raised = 0;
  };
  void set_alarm(Alarm& a, bool on, const std::string& line);
  void publish_setpoint();
  void status(int64_t seq, int64_t source);
  const NmeaNodeOptions& o_;
  lcm::LCM& lcm_;
  NmeaCommandInput in_;
  CommandPort port_;
  Stamp cmd_stamp_, status_stamp_, sp_stamp_;
  Alarm rate_{1, "ORDERS ABOVE RATE"}, off_heading_{2, "OFF HEADING"}, stale_{3, "NO VALID RUDDER ORDER"};
  int64_t answers_ = -1, answers_source_ = 0;
  double target_ = NAN;   // HTC's heading to steer [deg]
  double heading_ = NAN;  // the setpoint published, turning towards the target [deg]
  double last_t_ = NAN, last_psi_ = NAN, command_ = 0, last_status_ = 0;
  long reported_ = 0, setpoints_ = 0;
  std::vector<std::string> pending_;
};

}  // namespace nomoto::lcm_node
