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

int run_recorder_node(const RecorderNodeOptions& o) {
  // A recording is never overwritten: the file is created exclusively
  // (O_EXCL), before anything else, or the recorder refuses.
  {
    const int fd = ::open(o.path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) {
      if (errno == EEXIST)
        std::fprintf(stderr, "recorder: %s exists: a recording is never overwritten (remove it or name another)\n",
                     o.path.c_str());
      else
        std::fprintf(stderr, "recorder: cannot create %s: %s\n", o.path.c_str(), std::strerror(errno));
      return kExitBadInput;
    }
    ::close(fd);
  }
  lcm::LCM lcm(o.common.lcm_url);
  if (!opened(lcm, "recorder", o.common.lcm_url)) return kExitLcm;
  lcm::LogFile log(o.path, "w");  // the empty file just created
  if (!log.good()) {
    std::fprintf(stderr, "recorder: cannot write %s\n", o.path.c_str());
    return kExitBadInput;
  }
  const auto& ch = o.common.channels;
  struct Tick {
    bool state = false, cmd = false, rudder = false, status = false;
    bool complete() const { return state && cmd && rudder && status; }
  };
  std::map<int64_t, Tick> ticks;
  Stamp stamp;
  int64_t recorded = 0, acked = -1;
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
  } writer{&log, &recorded, nullptr};
  // Every message is written; only the authoritative source of each loop
  // channel completes a tick (a foreign ship's seq-0 states once reset the
  // recorder, and the ship then waited for an ack long enough to look silent).
  // The ship followed is the one the loop's autopilot answers: the first
  // heard until a command names another (two ships started together once
  // deadlocked: the autopilot answered one, the recorder followed the other
  // and acked neither); a switch is a new run (a restarted ship). The
  // answers' silence: in lockstep counted in the followed ship's states
  // (a third of a timeout each, as the gear and the ship count it), so that a
  // stalled ship makes no autopilot or gear silent; in realtime, seconds.
  Rejects rejects;
  long ship_states = 0;
  bool ship_lockstep = false;
  const Authority follow(true, 0, o.common.timeout_s, [&]() {
    return ship_lockstep ? ship_state_clock(ship_states, o.common.timeout_s) : mono_s();
  });
  SourceAuthority cmd_auth(follow), rudder_auth(follow), status_auth(follow);
  int64_t followed = o.common.accept_source;  // the ship followed (0: none yet); a named one is never left
  auto ack = [&](int64_t k) {
    recorder_ack_t a{};
    stamp(a);
    a.acked_seq = k;
    a.acked_source = k >= 0 ? followed : 0;  // the ship whose tick it is (a hello names none)
    a.recorded = recorded;
    lcm.publish(ch.recorder_ack, &a);
  };
  // answers complete a tick only when they name the ship followed
  auto for_our_ship = [&](int64_t answers_source) { return answers_source == followed; };
  writer.track = [&](const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
    int64_t k = -1;
    bool repeat = false;
    const int size = static_cast<int>(rbuf->data_size);
    if (chan == ch.ship_state) {
      ship_state_t m;
      if (!decode_message(&m, rbuf->data, size)) return;
      if (followed == 0) followed = m.source;
      if (m.source != followed) {
        ++rejects.foreign;
        return;
      }
      k = m.seq;
      repeat = (m.status & ship_state_t::REPEAT) != 0;
      ++ship_states;
      ship_lockstep = (m.status & ship_state_t::LOCKSTEP) != 0;
      ticks[k].state = true;
    } else if (chan == ch.rudder_cmd) {
      rudder_cmd_t m;
      if (!decode_message(&m, rbuf->data, size) || m.answers_seq < 0 || !cmd_auth.admit(m.source, chan, rejects))
        return;
      if (m.answers_source != followed && m.answers_source != 0 && o.common.accept_source == 0) {
        // the autopilot answers another ship (it restarted, or was heard first): a new run
        std::fprintf(stderr, "recorder: the autopilot answers ship %lld: following it (a new run)\n",
                     (long long)m.answers_source);
        followed = m.answers_source;
        acked = -1;
        ticks.clear();
      }
      if (!for_our_ship(m.answers_source)) return;
      k = m.answers_seq;
      ticks[k].cmd = true;
    } else if (chan == ch.rudder_state) {
      rudder_state_t m;
      if (!decode_message(&m, rbuf->data, size) || m.answers_seq < 0 || !for_our_ship(m.answers_source) ||
          !rudder_auth.admit(m.source, chan, rejects))
        return;
      k = m.answers_seq;
      ticks[k].rudder = true;
    } else if (chan == ch.autopilot_status) {
      autopilot_status_t m;
      if (!decode_message(&m, rbuf->data, size) || m.answers_seq < 0 || !for_our_ship(m.answers_source) ||
          !status_auth.admit(m.source, chan, rejects))
        return;
      k = m.answers_seq;
      ticks[k].status = true;
    } else {
      return;
    }
    auto it = ticks.find(k);
    if (it != ticks.end() && it->second.complete() && (k > acked || repeat)) {
      std::fflush(log.getFilePtr());
      ack(k);
      acked = std::max(acked, k);
      ticks.erase(ticks.begin(), ticks.upper_bound(k - 2));
    }
  };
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
               static_cast<long long>(recorded), o.path.c_str(), rejects.foreign);
  return kExitOk;
}

}  // namespace nomoto
