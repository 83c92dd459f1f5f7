// The handshake recorder: every channel to a standard LCM log, and an
// acknowledgement of each complete ship tick on RECORDER_ACK.
//
//   every channel --> lcm::LogFile (lcm-logger's format) ; complete tick k --> RECORDER_ACK
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>

#include "node_util.hpp"
#include "nomoto/lcm/decode.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/recorder_ack_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto {
using namespace lcm_node;

namespace {

/// A recording is never overwritten: the file is created exclusively
/// (O_EXCL), before anything else, or the recorder refuses. False: refused
/// (said on stderr).
bool create_exclusively(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST)
      std::fprintf(stderr, "recorder: %s exists: a recording is never overwritten (remove it or name another)\n",
                   path.c_str());
    else
      std::fprintf(stderr, "recorder: cannot create %s: %s\n", path.c_str(), std::strerror(errno));
    return false;
  }
  ::close(fd);
  return true;
}

/// Which ticks of the ship followed are complete. Every message is written;
/// only the authoritative source of each loop channel completes a tick (a
/// foreign ship's seq-0 states once reset the recorder, and the ship then
/// waited for an ack long enough to look silent). The ship followed is the
/// one the loop's autopilot answers: the first heard until a command names
/// another (two ships started together once deadlocked: the autopilot
/// answered one, the recorder followed the other and acked neither); a
/// switch is a new run (a restarted ship). The answers' silence: in lockstep
/// counted in the followed ship's states (a third of a timeout each, as the
/// gear and the ship count it), so that a stalled ship makes no autopilot or
/// gear silent; in realtime, seconds.
class TickTracker {
 public:
  explicit TickTracker(const RecorderNodeOptions& o)
      : o_(o), ch_(o.common.channels),
        follow_(true, 0, o.common.timeout_s,
                [this]() { return ship_lockstep_ ? ship_state_clock(ship_states_, o_.common.timeout_s) : mono_s(); }),
        cmd_auth_(follow_), rudder_auth_(follow_), status_auth_(follow_), followed_(o.common.accept_source) {}

  /// The tick this message completes, to be acknowledged now (-1: none).
  int64_t track(lcm::LCM& lcm, const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
    const int64_t k = tick_of(lcm, rbuf, chan);
    if (k == kNone) return -1;
    auto it = ticks_.find(k);
    if (it == ticks_.end() || !it->second.complete() || !(k > acked_ || repeat_)) return -1;
    acked_ = std::max(acked_, k);
    ticks_.erase(ticks_.begin(), ticks_.upper_bound(k - 2));
    return k;
  }
  /// The ship whose ticks are acknowledged (0: none yet).
  int64_t followed() const { return followed_; }
  int foreign() const { return rejects_.foreign; }

 private:
  struct Tick {
    bool state = false, cmd = false, rudder = false, status = false;
    bool complete() const { return state && cmd && rudder && status; }
  };
  static constexpr int64_t kNone = INT64_MIN;

  /// The tick the message is part of (kNone: none of the followed ship's).
  int64_t tick_of(lcm::LCM& lcm, const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
    int size = static_cast<int>(rbuf->data_size);
    repeat_ = false;
    // (every message is written; in a signed loop only verified ones count)
    const bool read = chan == ch_.ship_state || chan == ch_.rudder_cmd || chan == ch_.rudder_state ||
                      chan == ch_.autopilot_status;
    if (!read || !admit(lcm, chan, rbuf->data, &size)) return kNone;
    // answers complete a tick only when they name the ship followed
    auto ours = [&](int64_t answers_source) { return answers_source == followed_; };
    if (chan == ch_.ship_state) {
      ship_state_t m;
      if (!decode_message(&m, rbuf->data, size)) return kNone;
      if (followed_ == 0) followed_ = m.source;
      if (m.source != followed_) {
        ++rejects_.foreign;
        return kNone;
      }
      repeat_ = (m.status & ship_state_t::REPEAT) != 0;
      ++ship_states_;
      ship_lockstep_ = (m.status & ship_state_t::LOCKSTEP) != 0;
      ticks_[m.seq].state = true;
      return m.seq;
    }
    if (chan == ch_.rudder_cmd) {
      rudder_cmd_t m;
      if (!decode_message(&m, rbuf->data, size) || m.answers_seq < 0 || !cmd_auth_.admit(m.source, chan, rejects_))
        return kNone;
      if (m.answers_source != followed_ && m.answers_source != 0 && o_.common.accept_source == 0) {
        // the autopilot answers another ship (it restarted, or was heard first): a new run
        std::fprintf(stderr, "recorder: the autopilot answers ship %lld: following it (a new run)\n",
                     (long long)m.answers_source);
        followed_ = m.answers_source;
        acked_ = -1;
        ticks_.clear();
      }
      if (!ours(m.answers_source)) return kNone;
      ticks_[m.answers_seq].cmd = true;
      return m.answers_seq;
    }
    if (chan == ch_.rudder_state) {
      rudder_state_t m;
      if (!decode_message(&m, rbuf->data, size) || m.answers_seq < 0 || !ours(m.answers_source) ||
          !rudder_auth_.admit(m.source, chan, rejects_))
        return kNone;
      ticks_[m.answers_seq].rudder = true;
      return m.answers_seq;
    }
    if (chan == ch_.autopilot_status) {
      autopilot_status_t m;
      if (!decode_message(&m, rbuf->data, size) || m.answers_seq < 0 || !ours(m.answers_source) ||
          !status_auth_.admit(m.source, chan, rejects_))
        return kNone;
      ticks_[m.answers_seq].status = true;
      return m.answers_seq;
    }
    return kNone;
  }

  const RecorderNodeOptions& o_;
  const Channels& ch_;
  Rejects rejects_;
  long ship_states_ = 0;
  bool ship_lockstep_ = false;
  const Authority follow_;
  SourceAuthority cmd_auth_, rudder_auth_, status_auth_;
  int64_t followed_;  // the ship followed (0: none yet); a named one is never left
  std::map<int64_t, Tick> ticks_;
  int64_t acked_ = -1;
  bool repeat_ = false;
};

}  // namespace

int run_recorder_node(const RecorderNodeOptions& o) {
  if (!create_exclusively(o.path)) return kExitBadInput;
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "recorder", o.common.lcm_url)) return kExitLcm;
  const SignedLcm signed_lcm(lcm, o.common.key, "recorder");
  lcm::LogFile log(o.path, "w");  // the empty file just created
  if (!log.good()) {
    std::fprintf(stderr, "recorder: cannot write %s\n", o.path.c_str());
    return kExitBadInput;
  }
  const auto& ch = o.common.channels;
  Stamp stamp;
  int64_t recorded = 0;
  TickTracker tracker(o);
  auto ack = [&](int64_t k) {
    recorder_ack_t a{};
    stamp(a);
    a.acked_seq = k;
    a.acked_source = k >= 0 ? tracker.followed() : 0;  // the ship whose tick it is (a hello names none)
    a.recorded = recorded;
    lcm_node::publish(lcm, ch.recorder_ack, a);
  };
  struct Writer {
    lcm::LogFile* log;
    int64_t* recorded;
    std::function<void(const lcm::ReceiveBuffer*, const std::string&)> track;
    void handle(const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
      lcm::LogEvent ev;
      ev.eventnum = *recorded;
      ev.timestamp = rbuf->recv_utime;
      ev.channel = chan;
      ev.datalen = static_cast<int32_t>(rbuf->data_size);
      ev.data = rbuf->data;
      if (log->writeEvent(&ev) == 0) ++*recorded;
      track(rbuf, chan);
    }
  } writer{&log, &recorded, [&](const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
             const int64_t k = tracker.track(lcm, rbuf, chan);
             if (k < 0) return;
             std::fflush(log.getFilePtr());  // (the tick is on disk before it is acknowledged)
             ack(k);
           }};
  auto* sub = lcm.subscribe(".*", &Writer::handle, &writer);
  sub->setQueueCapacity(100000);
  std::fprintf(stderr, "recorder: writing every channel to %s\n", o.path.c_str());
  double last_flush = mono_s(), last_hello = 0.0;
  while (!stop_requested()) {
    pump(lcm, 0.05);
    if (mono_s() - last_flush > o.flush_s) {
      std::fflush(log.getFilePtr());
      last_flush = mono_s();
    }
    if (mono_s() - last_hello > 0.5) {  // tells a waiting (or restarted) ship the recorder is there
      ack(-1);
      last_hello = mono_s();
    }
  }
  drain(lcm);
  std::fflush(log.getFilePtr());
  std::fprintf(stderr, "recorder: %lld messages written to %s (%d from foreign sources written but not followed)\n",
               static_cast<long long>(recorded), o.path.c_str(), tracker.foreign());
  return kExitOk;
}

}  // namespace nomoto
