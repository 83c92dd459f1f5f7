#pragma once
// What the LCM log readers share (log.cpp, log_checks.cpp): decoding a log
// event, a source's stream of messages, what a log holds by source, and
// the signatures of its loop messages. Private to src/lcm/.
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "log_events.hpp"
#include "nomoto/disturbance_t.hpp"
#include "nomoto/lcm/decode.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/lcm/signing.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_cmd_v1_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto::log_detail {

template <class M>
bool decode(const LogEventData* ev, M* m) {
  return decode_message(m, ev->data.data(), ev->datalen);
}

/// A RUDDER_CMD of this version, or of a recording made before commands
/// named the ship they answer (rudder_cmd_v1_t: answers_source 0).
inline bool decode_command(const LogEventData* ev, rudder_cmd_t* m) {
  if (decode(ev, m)) return true;
  rudder_cmd_v1_t v1;
  if (!decode(ev, &v1)) return false;
  *m = rudder_cmd_t{};
  m->utime = v1.utime, m->seq = v1.seq, m->source = v1.source, m->answers_seq = v1.answers_seq;
  m->answers_source = 0, m->t_sim = v1.t_sim, m->angle = v1.angle, m->law = v1.law, m->status = v1.status;
  return true;
}

/// Throws unless `path` opens and begins as an LCM log.
void check_log(const std::string& path);
/// Messages of one publisher source, with the log times of the first and last.
template <class M>
struct Stream {
  std::vector<M> msgs;
  std::vector<int64_t> at;     // log time of each [us], on the log's clock that never goes back
  std::vector<int64_t> order;  // its place in the file
  int64_t first() const { return at.front(); }
  int64_t last() const { return at.back(); }
  void add(const M& m, int64_t t, int64_t place) {
    msgs.push_back(m);
    at.push_back(t);
    order.push_back(place);
  }
};

struct LogStreams {
  std::map<int64_t, Stream<ship_state_t>> states;
  std::map<int64_t, Stream<rudder_cmd_t>> cmds;
  std::map<int64_t, std::map<int64_t, disturbance_t>> seas;
  std::map<int64_t, long> sea_messages;  ///< DISTURBANCE messages by source
  std::set<int64_t> naming_pilots;       ///< RUDDER_CMD sources whose commands name the ship they answer
  /// RUDDER_CMD sequence numbers by source, with the tick each answers
  /// (safe-state ones too): the verified stream's continuity
  std::map<int64_t, std::map<int64_t, int64_t>> cmd_seqs;
};

/// The signatures of a log's loop messages (LogReadReport): with a key, a
/// message is kept only where signed with it; a copy of one already read
/// (a replay) is dropped and counted.
class LogSignatures {
 public:
  explicit LogSignatures(std::shared_ptr<const SigningKey> key) : key_(std::move(key)) {}
  /// Whether the event may be read.
  bool keep(const LogEventData* ev, LogReadReport& rep);

 private:
  std::shared_ptr<const SigningKey> key_;
  std::map<std::string, signing::Verifier> by_channel_;
};

/// With a key: the verified stream's continuity (log_checks.cpp).
void verified_continuity(const LogStreams& S, const std::vector<LogRun>& runs, LogReadReport& rep);

}  // namespace nomoto::log_detail
