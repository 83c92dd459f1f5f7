#pragma once
/// Reading LCM logs of a run (written by the stock lcm-logger): conversion to
/// the CSV time series (README, "Data format") and a completeness check (sequence gaps).

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "nomoto/lcm/nodes.hpp"
#include "nomoto/model/time_series.hpp"

namespace nomoto {

/// What read_lcm_runs kept of a recording and what it dropped, and why.
struct LogReadReport {
  long long ship_source = 0, pilot_source = 0;  ///< the first run's authoritative publishers
  long kept = 0;                ///< SHIP_STATE ticks in the series, all runs
  long runs = 0;                ///< runs of the ship (a restarted ship process begins a new one)
  long foreign = 0;             ///< SHIP_STATE / RUDDER_CMD / DISTURBANCE from other sources
  long invalid = 0;             ///< non-finite, out of range (speed < 0, |r| > 2 rad/s, t < 0), undecodable, or a state that cannot follow its source's last (a jumped heading, a time not its tick x its tick length)
  long repeats = 0;             ///< the same tick again (REPEATs, duplicates)
  long out_of_order = 0;        ///< ship time not after the previous tick's
  long disturbance_missing = 0; ///< ticks of a seaway run without their DISTURBANCE (columns then left out)
  long commands_missing = 0;    ///< ticks without a RUDDER_CMD answering them (their rudder_cmd_deg is left empty)
  /// What the file itself lost (it was cut, or bytes of it were damaged):
  long events_missing = 0;      ///< log events skipped (their event numbers jump: the reader re-synchronised past them)
  long long read_to_byte = 0, file_bytes = 0;  ///< where the reader stopped, and the file's size
  long long bytes_skipped = 0;  ///< damaged bytes between whole events (no event could be read from them)
  long events_back = 0;         ///< events whose number is not after the last one's (a block repeated or moved)
  bool end_missing = false;     ///< the last run has no END tick: it stops before the ship's end
  /// Signatures (README, "Trust and exposure"): read with the rig's key, the
  /// loop's messages (SHIP_STATE, RUDDER_CMD, DISTURBANCE) are taken only
  /// where signed with it; without a key, signed messages are read unverified.
  bool key_given = false;
  long verified = 0;            ///< messages whose signature is the key's
  long unverified = 0;          ///< with a key: unsigned or not signed with it (a rogue's, or damaged): dropped
  long signed_unchecked = 0;    ///< without a key: signed messages read without verifying them
  /// with a key: a copy of a signed message already read (its counter did
  /// not rise: a rogue's replay, recorded, or a block of the file repeated):
  /// dropped. Not a flaw by itself: a copy moved away from its place leaves
  /// a hole there, which is.
  long replays = 0;
  long long first_replay_tick = -1;
  long ticks_missing = 0;       ///< with a key: ticks of a run's ship not in the verified stream (a hole)
  long long first_missing_tick = -1;
  long commands_lost = 0;       ///< with a key: the run's autopilot's commands missing from the verified stream (its seq jumps)
  long long commands_lost_after_tick = -1;
  /// with a key: the ticks and commands the verified stream lacks where no
  /// data is lost by it: in a realtime run (the stock logger keeps up with
  /// no handshake and may lose some), or a lockstep command whose ticks were
  /// all answered again (a datagram lost in a flood); said, not a flaw
  long realtime_lost = 0;
  std::string runs_broken;      ///< with a key: a run that stops without END before the next, or a later run not from tick 0
  static constexpr long long kNoDamage = -2;
  /// The last valid SHIP_STATE tick read before the first damage (-1: none; kNoDamage: no damage).
  long long damage_after_tick = kNoDamage;
  /// The recording is not whole (any of the above; with a key, a hole in
  /// the verified stream too): convert, fit and diagnose say so and exit 6.
  bool incomplete() const {
    return events_missing > 0 || read_to_byte < file_bytes || bytes_skipped > 0 || events_back > 0 || end_missing ||
           ticks_missing > 0 || commands_lost > 0 || !runs_broken.empty();
  }
  std::string summary() const;
  /// What the signatures say, in words ("" for an unsigned log read without a key).
  std::string signatures() const;
};

/// One run of the ship in a recording: one ship process from its tick 0 on.
struct LogRun {
  TimeSeries series;
  long long ship_source = 0;
  std::vector<long long> pilot_sources;  ///< the autopilots that answered it, in order (a restarted one is a new source)
  bool restart = false;       ///< its tick 0 says RESTART: it began while the loop was running
  bool ended = false;         ///< its last tick says END: the ship finished (or failed) its scenario
  double log_start_s = 0.0, log_end_s = 0.0;  ///< log time of its first and last state [s since the epoch]
};

/// The runs of the ship in a recording, in time order. The ship's sources
/// are told apart by the rule the processes follow, replayed in log time:
/// the first heard is the ship; another becomes the next run only once it
/// has been silent for 1 s and stays so while the new one is heard for
/// 0.5 s (a restarted ship process, which counts from tick 0 again); every
/// other source is foreign (a rogue or a second ship), however many messages
/// it sent. Each run has one row per
/// SHIP_STATE tick (repeats dropped): t_s, rudder_cmd_deg (the command
/// answering that tick from the autopilot(s) of the run, chosen the same way;
/// the previous one where none did), rudder_deg, heading_deg, yaw_rate_degps,
/// speed_mps, and the disturbance columns where the ship published
/// DISTURBANCE for every tick. Invalid values and ticks whose time does not advance are dropped
/// and counted in `report`. Throws std::runtime_error naming the file when it
/// cannot be read or holds no valid SHIP_STATE.
/// With `key`, only the messages signed with it are read (LogReadReport).
std::vector<LogRun> read_lcm_runs(const std::string& path, const Channels& channels = {},
                                  LogReadReport* report = nullptr, std::shared_ptr<const SigningKey> key = nullptr);

/// The recording's one run (read_lcm_runs); a recording with several runs
/// (the ship restarted) is an error that says so: convert it, one CSV per run.
TimeSeries read_lcm_log(const std::string& path, const Channels& channels = {}, LogReadReport* report = nullptr,
                        std::shared_ptr<const SigningKey> key = nullptr);

/// A recording that is not whole (LogReadReport::incomplete: cut, damaged
/// bytes, events missing or repeated, no END): the verbs exit 6 on it.
struct FlawedLog : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A CSV, an LCM log or an NMEA 0183 log (recognised by their content), for
/// every analysis verb; an NMEA log's summary goes to stderr. An LCM log is
/// read with `key` where given (read_lcm_runs); one that is not whole
/// throws FlawedLog (what convert flags, with the tick); what its
/// signatures say is a note in the series.
TimeSeries read_series(const std::string& path, std::shared_ptr<const SigningKey> key = nullptr);
bool is_lcm_log(const std::string& path);

struct StreamGaps {
  std::string channel;
  long long source = 0;
  long messages = 0;
  long long first_seq = 0, last_seq = 0;
  long missing = 0;     ///< sequence numbers never seen
  long repeats = 0;     ///< same seq again (SHIP_STATE REPEATs)
  long undecodable = 0; ///< messages on a known channel that are not its type
  long jumps = 0;       ///< sequence jumps beyond 10^6 (counted here, not as missing)
};

/// Per channel and publisher instance (a restarted process is a new stream).
std::vector<StreamGaps> log_gaps(const std::string& path, const Channels& channels = {},
                                 std::shared_ptr<const SigningKey> key = nullptr);

}  // namespace nomoto
