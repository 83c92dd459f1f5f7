#pragma once
/// The three processes of Nomoto 1957 Fig. 1 over LCM, as library loops that
/// the thin mains in apps/ build and run (one file per node in src/lcm/).
/// The lcm/ part is the only one that sees LCM types: the dynamics never do.
///
///   RUDDER_STATE --> [ship: ShipSimulator] --> SHIP_STATE
///   SHIP_STATE, HEADING_SETPOINT --> [autopilot: Law] --> RUDDER_CMD, AUTOPILOT_STATUS
///   RUDDER_CMD --> [steering gear: SteeringGear] --> RUDDER_STATE
///
/// Clocks: realtime (the ship ticks on a monotonic clock; the others answer
/// what arrives and use the latest message they hold) or lockstep (the ship
/// publishes state k and integrates to k+1 only when the rudder state
/// answering k has arrived). Every input is validated: a non-finite or
/// out-of-range value, an undecodable message (wrong type) or a duplicated /
/// out-of-order sequence number is rejected, counted and flagged in the next
/// published status. A process that hears nothing for its timeout goes to its
/// safe state and flags it; it recovers by itself when input returns.

#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nomoto/model/ship.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/sim/integrator.hpp"

namespace nomoto {

struct SigningKey;  // nomoto/lcm/signing.hpp

enum class Clock { kRealtime, kLockstep };

struct Channels {
  std::string ship_state = "SHIP_STATE";
  std::string rudder_cmd = "RUDDER_CMD";
  std::string rudder_state = "RUDDER_STATE";
  std::string autopilot_status = "AUTOPILOT_STATUS";
  std::string heading_setpoint = "HEADING_SETPOINT";
  std::string recorder_ack = "RECORDER_ACK";
  std::string nmea_ack = "NMEA_ACK";  ///< the bridge's handshake (recorder_ack_t): a tick's sentences are on the wire
  std::string disturbance = "DISTURBANCE";
};

struct NodeCommon {
  std::string lcm_url;   ///< empty: LCM's default (udpm://239.255.76.67:7667?ttl=0 or $LCM_DEFAULT_URL)
  Clock clock = Clock::kRealtime;
  double dt = 0.1;       ///< control tick [s]
  double timeout_s = 1.0;  ///< wall time without input before the safe state
  /// The one publisher this process takes its input from (0: the first heard;
  /// another takes over once it has been silent for timeout_s, or on SIGUSR1).
  int64_t accept_source = 0;
  Channels channels;
  /// The rig's key (--key FILE): every message signed and verified with it;
  /// null: an unsigned loop, said at start (README, "Trust and exposure").
  std::shared_ptr<const SigningKey> key;
};

struct ShipNodeOptions {
  NodeCommon common;
  double duration_s = 600.0;
  double heading0_deg = 0.0;
  double max_rate_hz = 0.0;    ///< lockstep pacing [steps/s]; 0: as fast as the messages go
  double startup_wait_s = 10.0;  ///< lockstep: wait this long for the gear and autopilot to appear
  double max_wait_s = 30.0;      ///< lockstep: give up (exit kExitNoAnswer) when a tick stays unanswered this long
  std::string latency_file;    ///< realtime: write one loop latency [us] per line here
  bool wait_recorder = false;  ///< lockstep: also wait for RECORDER_ACK of each tick (nomoto-record)
  bool wait_nmea = false;      ///< lockstep: also wait for NMEA_ACK of each tick (nomoto-nmea)
  IntegratorOptions integrator{IntegratorOptions::Method::kErk};  ///< --integrator (not kAuto: the ship does not know the law)
};

struct GearNodeOptions {
  NodeCommon common;
  GearParams gear;
  double publish_hz = 10.0;    ///< realtime: also publish on this tick
};

struct PilotNodeOptions {
  NodeCommon common;
  LawSpec law;
  double setpoint_deg = NAN;   ///< NaN: the heading of the first state heard
  double max_rudder_deg = 35.0;  ///< the gear's saturation: the autopilot clamps its command to it
  bool hold_on_stale = false;  ///< stale SHIP_STATE: hold the last command (else midships)
  double speed_min_mps = 0.0;  ///< SHIP_STATE speed must exceed this
};

struct RecorderNodeOptions {
  NodeCommon common;
  std::string path;            ///< LCM log file to write (standard lcm-logger format)
  double flush_s = 0.1;        ///< flush to disk this often
};

/// The NMEA 0183 bridge (nomoto-nmea): the ship's sentences out to marine
/// equipment (README, "Marine equipment").
struct NmeaNodeOptions {
  NodeCommon common;
  std::vector<std::string> udp;  ///< HOST:PORT targets (unicast, or broadcast with `broadcast`)
  bool broadcast = false;
  int tcp_port = -1;             ///< a TCP server on this port (10110 by convention); -1: none
  bool pty = false;              ///< a pseudo-terminal (its path printed on stdout)
  std::string serial;            ///< a serial device, e.g. /dev/ttyUSB0
  int baud = 4800;               ///< of the serial line or pty (IEC 61162-1: 4800; -2: 38400)
  /// Sentences per second of ship time by name (hdt ths rot rsa vhw rmc gga
  /// vtg zda); 0 or absent: not sent.
  std::map<std::string, double> rates;
  struct Talkers {
    std::string heading = "HE", rudder = "AG", speed = "VW", gnss = "GP";
  } talkers;
  double start_lat_deg = 0, start_lon_deg = 0;  ///< the dead reckoning's start
  double start_utc_s = 1798761600;              ///< UTC of ship time 0 (2027-01-01T00:00:00Z)
  /// A heading control system's ROR and HTC on this UDP port: the bridge is
  /// then the rudder command's authority (RUDDER_CMD; run without
  /// nomoto-pilot). -1: output only.
  int command_port = -1;
  std::string command_bind = "127.0.0.1";  ///< the address the command port is bound to (IPv4)
  /// The peers whose datagrams are read, ADDR or ADDR:PORT (IPv4); empty:
  /// every peer that can reach `command_bind`.
  std::vector<std::string> allow_peers;
  std::string accept_talker;     ///< the commands' talker ("": the first heard)
  double max_rudder_deg = 35.0;  ///< ROR beyond the gear's travel is refused
  double max_order_hz = 20.0;    ///< more orders in a second: all refused while it lasts (alarm)
};
/// The sentence names the bridge knows.
std::vector<std::string> nmea_sentence_names();
/// "" or what is wrong with the options for a ship ticking every `dt`: an
/// unknown sentence, a rate above 50 Hz or the tick, no output, a serial
/// line's byte budget exceeded by the rates (ten bits a character).
std::string check_nmea_options(const NmeaNodeOptions& options, double dt);
int run_nmea_node(const NmeaNodeOptions& options);

/// Process exit codes.
enum NodeExit { kExitOk = 0, kExitBadInput = 2, kExitSolver = 3, kExitLcm = 4, kExitNoAnswer = 5 };

/// Asks every node loop in this process to stop (async-signal-safe).
void request_stop();
bool stop_requested();
/// An operator's hand-over (SIGUSR1): every consumer of this process accepts
/// the next source it hears as its authoritative one (async-signal-safe).
void request_handover();

int run_ship_node(const Ship& ship, const ShipNodeOptions& options);
int run_gear_node(const GearNodeOptions& options);
int run_pilot_node(const PilotNodeOptions& options);
/// Records every channel to an LCM log and acknowledges each complete ship
/// tick on RECORDER_ACK, so that a lockstep ship waiting for it can never
/// outrun the recorder (the stock lcm-logger drops messages under load here).
int run_recorder_node(const RecorderNodeOptions& options);

/// An operator's course order: publishes one HEADING_SETPOINT [deg] (a new
/// publisher instance each call sequence: `seq` counts from 0 per `source`).
class SetpointSender {
 public:
  explicit SetpointSender(const NodeCommon& common);
  ~SetpointSender();
  bool good() const;
  void send(double course_deg);
  /// Listens on AUTOPILOT_STATUS until an autopilot is heard or `timeout_s`
  /// passes; true if one was heard (since this sender was made).
  bool wait_for_autopilot(double timeout_s);
  /// Listens on AUTOPILOT_STATUS until a status steers `course_deg` (its
  /// setpoint within 1e-9 rad of it) or `timeout_s` passes. An autopilot
  /// that takes the order shows it in its next status (each SHIP_STATE it
  /// answers); none within the timeout: nobody took the order.
  bool confirmed(double course_deg, double timeout_s);
  /// How many statuses were heard, and the source of the last one.
  long statuses_heard() const;
  int64_t last_status_source() const;
  /// Listens on AUTOPILOT_STATUS for up to `seconds` (and returns early when
  /// `fd`, if >= 0, is readable: an operator's next line). True when a status
  /// heard meanwhile steers another course than `course_deg` (a restarted
  /// autopilot back on its start course, or another order): its course in
  /// *steered_deg.
  bool drifted(double course_deg, double seconds, int fd, double* steered_deg);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Microseconds since the Unix epoch (for utime fields).
long long wall_utime();

}  // namespace nomoto
