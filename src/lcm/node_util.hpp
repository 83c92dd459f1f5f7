#pragma once
// What every LCM node shares, once: the validated inbox, the publisher's
// stamp (utime, seq, source), the count of rejected input and its "new since
// the last status" flag, the wall and monotonic clocks, opening LCM and
// pumping it. Private to src/lcm/.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <initializer_list>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <string>
#include <type_traits>

#include "delivery_filter.hpp"
#include "loop_signing.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/lcm/decode.hpp"
#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/lcm/nodes.hpp"
#include "nomoto/disturbance_t.hpp"
#include "nomoto/model/disturbance.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"

namespace nomoto::lcm_node {

/// Monotonic seconds (never the wall clock) for timeouts and pacing.
double mono_s();
/// A new publisher instance id: differs per process start.
int64_t new_source_id();

/// True when the LCM instance opened; else says so on stderr for `who`.
bool opened(lcm::LCM& lcm, const char* who, const std::string& url);
/// Waits up to `seconds` (to the nanosecond) for LCM's file descriptor; handles
/// one message once it is readable, then returns (a wake-up a message: a
/// backlog is taken over the caller's next calls, each without waiting).
void pump(lcm::LCM& lcm, double seconds);
/// Realtime processes: a timer slack of 1 ns instead of the kernel's 50 us.
void precise_timers();
/// DISTURBANCE for tick k at ship time t: the seaway's parts and the sensors' noise.
disturbance_t disturbance_message(const Disturbance& sea, long k, double t, int64_t source);

/// lcm.subscribe, noted for the kernel's delivery by channel (delivery_filter.hpp):
/// every subscription of a node goes through here (an Inbox's too).
template <class H>
lcm::Subscription* subscribe_noted(lcm::LCM& lcm, const std::string& channel,
                                   void (H::*handler)(const lcm::ReceiveBuffer*, const std::string&), H* h) {
  lcm::Subscription* s = lcm.subscribe(channel, handler, h);
  note_subscribed(lcm, channel);
  return s;
}
/// lcm.unsubscribe of a subscribe_noted subscription on `channel`.
inline void unsubscribe_noted(lcm::LCM& lcm, lcm::Subscription* s, const std::string& channel) {
  lcm.unsubscribe(s);
  note_unsubscribed(lcm, channel);
}

/// Handles every message already waiting, without blocking.
void drain(lcm::LCM& lcm);

/// Rejected input by reason, and whether any came since the last status.
struct Rejects {
  int nonfinite = 0, range = 0, type = 0, order = 0, foreign = 0;
  int signature = 0;  ///< unsigned, forged, replayed or stale in a signed loop (loop_signing.hpp)
  int total() const { return nonfinite + range + type + order + foreign + signature; }
  /// True once for each batch of messages from a foreign source since the previous call.
  bool fresh_foreign() {
    const bool f = foreign > foreign_reported_;
    foreign_reported_ = foreign;
    return f;
  }
  /// True once for each batch of rejections since the previous call.
  bool fresh() {
    const bool f = total() > reported_;
    reported_ = total();
    return f;
  }

 private:
  int reported_ = 0, foreign_reported_ = 0;
};

/// Who may feed a consumer (HIL finding: anyone on the host could take the
/// rudder). The authoritative source is the one named (accept_source != 0) or
/// the first heard; a message from another source is ignored, counted
/// (`Rejects::foreign`) and alarmed. A new source takes over only once the
/// authoritative one has been silent for `stale_s` (a restarted process keeps
/// working), or after release() (an operator's hand-over, SIGUSR1 to the process).
struct Authority {
  Authority() = default;
  Authority(bool e, int64_t accept, double stale, std::function<double()> c = {})
      : enforce(e), accept_source(accept), stale_s(stale), clock(std::move(c)) {}
  bool enforce = false;
  int64_t accept_source = 0;
  double stale_s = 1.0;
  /// The clock silence is measured on (empty: monotonic seconds). In
  /// lockstep the gear and the ship measure it in the ship's own states
  /// (timeout / 3 each: the waiting ship repeats three times a timeout), so
  /// that a ship starved of CPU, which publishes nothing, never makes its
  /// autopilot or gear look silent to them (a rogue then took the gear).
  std::function<double()> clock;
};

/// True once per request_handover() (nodes.hpp) since the caller's last look.
bool take_handover_request(long* seen);

/// A waiting lockstep ship repeats its state this many times per timeout,
/// and in lockstep a silence is counted in those states.
inline constexpr int kRepeatsPerTimeout = 3;
/// The lockstep clock of silence: `states` of the ship heard (or published),
/// each a 1 / kRepeatsPerTimeout of `timeout_s`.
inline double ship_state_clock(long states, double timeout_s) {
  return static_cast<double>(states) * timeout_s / kRepeatsPerTimeout;
}

/// The take-over rule alone, on any clock (seconds of a process, or of a
/// recording's log time): the first source heard is followed; another takes
/// over only once the followed one has been silent for `stale` and stays
/// unheard while the new one is heard for stale / 2 more (a consumer that
/// stalled itself finds every source silent when it resumes, and must not
/// follow the first message of its backlog: a paused recorder once followed a
/// fake ship so). A source that was followed and is heard again after another
/// took over was stalled, not gone (a restarted process is a new source): it
/// is followed again at once (a realtime ship stopped for 3 s once handed its
/// autopilot to a foreign ship for the rest of the run). SourceAuthority
/// applies it in the processes, read_lcm_runs replays it on a recording.
class TakeoverRule {
 public:
  enum class Says { kFollowed, kFirst, kTakesOver, kForeign, kReturns };
  explicit TakeoverRule(double stale) : stale_(stale) {}
  /// What a message from `source` at time `now` is; `may_take_over`: false
  /// where the followed source is named (it is never replaced).
  Says hear(int64_t source, double now, bool may_take_over = true) {
    if (auth_ == 0) {
      follow(source, now);
      return Says::kFirst;
    }
    if (source == auth_) {
      last_heard_ = now;
      pending_ = 0;
      return Says::kFollowed;
    }
    if (source == previous_ && may_take_over) {
      previous_ = 0;  // (the one that took over never comes back so: it is foreign)
      follow(source, now);
      return Says::kReturns;
    }
    const bool silent = now - last_heard_ > stale_;
    if (may_take_over && silent && pending_ != source) {
      pending_ = source;  // a candidate: confirmed if the old source stays unheard
      pending_since_ = now;
    }
    if (may_take_over && silent && pending_ == source && now - pending_since_ >= 0.5 * stale_) {
      previous_ = auth_;
      follow(source, now);
      return Says::kTakesOver;
    }
    return Says::kForeign;
  }
  void forget() { auth_ = previous_ = 0; }  ///< an operator's hand-over: the next source heard is followed
  int64_t source() const { return auth_; }
  double silent_for(double now) const { return now - last_heard_; }

 private:
  void follow(int64_t source, double now) {
    auth_ = source;
    last_heard_ = now;
    pending_ = 0;
  }
  double stale_;
  int64_t auth_ = 0;     // the followed source (0: none yet)
  int64_t pending_ = 0;  // a source waiting to take over from a silent one
  int64_t previous_ = 0; // the source followed before the last take-over
  double last_heard_ = 0.0, pending_since_ = 0.0;
};

/// A rejection worth a line on stderr: the first 10 of a kind, then one in
/// 1,000 (the count says how many): a flood once printed some 30,000 lines a
/// process, burying what mattered.
inline bool worth_a_line(int count) { return count <= 10 || count % 1000 == 0; }

/// The one rule of who may feed a consumer on one channel (Authority): the
/// named source, else the first heard; another source is refused (counted
/// in Rejects::foreign, logged as worth_a_line says) until the authoritative
/// one has been silent for stale_s, or an operator's hand-over. Every
/// consumer uses it: the Inbox of each process, and the recorder, which
/// writes every message but follows only the authoritative ones.
class SourceAuthority {
 public:
  explicit SourceAuthority(Authority a = {}) : a_(a), rule_(a.stale_s) {}
  /// Whether a valid message from `source` on `channel` may be used now
  /// (TakeoverRule; a named source only, where one is named).
  bool admit(int64_t source, const std::string& channel, Rejects& rejects) {
    const double now = a_.clock ? a_.clock() : mono_s();
    if (take_handover_request(&handovers_seen_)) {
      std::fprintf(stderr, "%s: hand-over requested: the next source heard becomes authoritative\n", channel.c_str());
      rule_.forget();
    }
    if (rule_.source() == 0 && a_.accept_source != 0 && source != a_.accept_source) return refuse(source, channel, rejects);
    const int64_t before = rule_.source();
    const double silent = rule_.silent_for(now);
    switch (rule_.hear(source, now, a_.accept_source == 0)) {
      case TakeoverRule::Says::kFirst:
      case TakeoverRule::Says::kFollowed:
        return true;
      case TakeoverRule::Says::kTakesOver:
        if (worth_a_line(static_cast<int>(takeovers_ + 1)))  // (a flood of sources: one line each no more)
          std::fprintf(stderr, "%s: source %lld silent for %.1f s%s: source %lld takes over (alarm); %ld so far\n",
                       channel.c_str(), (long long)before, silent, a_.clock ? " (of the ship's states)" : "",
                       (long long)source, takeovers_ + 1);
        ++takeovers_;
        last_takeover_ = mono_s();
        return true;
      case TakeoverRule::Says::kReturns:
        std::fprintf(stderr, "%s: source %lld, followed before source %lld took over, is heard again: it had stalled; "
                     "following it again (alarm)\n", channel.c_str(), (long long)source, (long long)before);
        ++takeovers_;
        last_takeover_ = mono_s();
        return true;
      case TakeoverRule::Says::kForeign:
        break;
    }
    return refuse(source, channel, rejects);
  }
  int64_t source() const { return rule_.source(); }
  long takeovers() const { return takeovers_; }
  /// A take-over within the last `seconds` (an alarm to raise while it is fresh).
  bool took_over_within(double seconds) const { return takeovers_ > 0 && mono_s() - last_takeover_ <= seconds; }

 private:
  bool refuse(int64_t source, const std::string& channel, Rejects& rejects) const {
    if (worth_a_line(++rejects.foreign))
      std::fprintf(stderr, "ignored %s from foreign source %lld (authoritative: %lld); %d so far\n", channel.c_str(),
                   (long long)source, (long long)rule_.source(), rejects.foreign);
    return false;
  }
  Authority a_;
  TakeoverRule rule_;
  double last_takeover_ = 0.0;
  long handovers_seen_ = 0, takeovers_ = 0;
};

/// utime, seq and source of every message a node publishes.
class Stamp {
 public:
  Stamp() : source_(new_source_id()) {}
  template <class M>
  void operator()(M& m) {
    m.utime = wall_utime();
    m.seq = seq_++;
    m.source = source_;
  }
  int64_t source() const { return source_; }

 private:
  int64_t source_;
  int64_t seq_ = 0;
};

/// RUDDER_STATE <-> the gear's report: the one conversion, for the gear that
/// publishes it and the ship that follows it. Stamp, answers_seq, t_sim and
/// status are the publisher's to fill.
inline rudder_state_t to_message(const RudderReport& r) {
  rudder_state_t m{};
  m.angle = r.angle;
  m.rate = r.rate;
  m.commanded = r.commanded;
  m.target = r.target;
  m.limit_flags = static_cast<int32_t>(r.flags);
  m.at_limit = m.limit_flags != 0;
  return m;
}
/// The report a RUDDER_STATE carries, taken to hold from ship time t.
inline RudderReport from_message(const rudder_state_t& m, double t) {
  RudderReport r;
  r.t = t;
  r.angle = m.angle;
  r.rate = m.rate;
  r.commanded = m.commanded;
  r.target = m.target;
  r.flags = static_cast<uint32_t>(m.limit_flags);
  return r;
}

enum class Verdict { kOk, kNonFinite, kRange };

inline bool finite_all(std::initializer_list<double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

/// Memory per source is bounded: before a new source is remembered in a map
/// already holding `max`, the source heard longest ago (its value's `heard`,
/// monotonic) is forgotten. A flood from random sources once grew a process
/// by 10 MB in 20 s.
template <class Map>
void make_room_for(Map& by_source, int64_t source, size_t max) {
  if (by_source.size() < max || by_source.count(source)) return;
  auto oldest = by_source.begin();
  for (auto i = by_source.begin(); i != by_source.end(); ++i)
    if (i->second.heard < oldest->second.heard) oldest = i;
  by_source.erase(oldest);
}

/// Sequence-number rules of an inbox, per publisher source.
inline constexpr int64_t kMaxSeqJump = 1000000;  ///< a jump beyond this is rejected (a poisoned seq)
inline constexpr int kResyncAfter = 10;          ///< this many "old" in a row from a source: it restarted its count

/// A validated subscription: decodes raw buffers itself so that a wrong type
/// (fingerprint mismatch) is counted, checks values and sequence numbers, and
/// queues what it accepts. Never uses a rejected message. Sequence numbers are
/// tracked per source: a duplicate or old seq is rejected whatever other
/// sources published in between; a jump of more than kMaxSeqJump is rejected
/// (one message must not make every later genuine one "old"); a source whose
/// messages keep arriving "old" (kResyncAfter in a row) has restarted its
/// count, and is followed from there (counted as a resync).
template <class M>
class Inbox {
 public:
  using Check = std::function<Verdict(const M&)>;
  Inbox(lcm::LCM& lcm, const std::string& channel, Check check, Rejects& rejects, bool allow_repeat = false,
        Authority authority = {})
      : lcm_(&lcm),
        check_(std::move(check)),
        rejects_(rejects),
        channel_(channel),
        allow_repeat_(allow_repeat),
        authority_(authority) {
    subscribe_noted(lcm, channel, &Inbox::handle, this)->setQueueCapacity(100000);
  }
  bool pop(M* out) {
    if (queue_.empty()) return false;
    *out = queue_.front();
    queue_.pop_front();
    return true;
  }
  double last_accept_mono() const { return last_accept_; }
  bool any() const { return last_accept_ > 0; }
  long resyncs() const { return resyncs_; }
  int64_t authoritative_source() const { return who_.source(); }
  const SourceAuthority& authority() const { return who_; }

 private:
  void handle(const lcm::ReceiveBuffer* rbuf, const std::string& /*chan*/) {
    M m;
    int size = static_cast<int>(rbuf->data_size);
    if (!admit(*lcm_, channel_, rbuf->data, &size)) {
      ++rejects_.signature;
      return;
    }
    if (!decode_message(&m, rbuf->data, size)) {
      if (worth_a_line(++rejects_.type))
        std::fprintf(stderr, "rejected a message on %s: not a %s (wrong type, fingerprint or a malformed field); %d so far\n",
                     channel_.c_str(), M::getTypeName(), rejects_.type);
      return;
    }
    const Verdict v = check_(m);
    if (v == Verdict::kNonFinite) {
      if (worth_a_line(++rejects_.nonfinite))
        std::fprintf(stderr, "rejected %s seq %lld: non-finite value; %d so far\n", channel_.c_str(), (long long)m.seq,
                     rejects_.nonfinite);
      return;
    }
    if (v == Verdict::kRange) {
      if (worth_a_line(++rejects_.range))
        std::fprintf(stderr, "rejected %s seq %lld: value out of range; %d so far\n", channel_.c_str(), (long long)m.seq,
                     rejects_.range);
      return;
    }
    if (authority_.enforce && !who_.admit(m.source, channel_, rejects_)) return;
    auto it = last_seq_.find(m.source);
    if (it != last_seq_.end()) {
      SourceSeq& ss = it->second;
      const bool repeat_ok = allow_repeat_ && m.seq == ss.last && is_repeat(m);
      if (m.seq > ss.last && m.seq - ss.last > kMaxSeqJump) {
        if (worth_a_line(++rejects_.order))
          std::fprintf(stderr, "rejected %s seq %lld: a jump of more than %lld from %lld; %d so far\n", channel_.c_str(),
                       (long long)m.seq, (long long)kMaxSeqJump, (long long)ss.last, rejects_.order);
        return;
      }
      if (m.seq <= ss.last && !repeat_ok) {
        if (++ss.old_in_a_row < kResyncAfter) {
          if (worth_a_line(++rejects_.order))
            std::fprintf(stderr, "rejected %s seq %lld: duplicated or out of order (last %lld); %d so far\n",
                         channel_.c_str(), (long long)m.seq, (long long)ss.last, rejects_.order);
          return;
        }
        if (worth_a_line(static_cast<int>(++resyncs_)))  // (a flood of them: lines rate-limited, the count said)
          std::fprintf(stderr, "%s: source %lld restarted its sequence at %lld: following it; %ld so far\n",
                       channel_.c_str(), (long long)m.source, (long long)m.seq, (long)resyncs_);
      }
    } else if (m.seq < 0 || m.seq > kMaxSeqJump * 1000) {
      if (worth_a_line(++rejects_.order))
        std::fprintf(stderr, "rejected %s seq %lld from a new source: not a plausible sequence number; %d so far\n",
                     channel_.c_str(), (long long)m.seq, rejects_.order);
      return;
    }
    make_room_for(last_seq_, m.source, kMaxSources);
    SourceSeq& ss = last_seq_[m.source];
    ss.last = m.seq;
    ss.old_in_a_row = 0;
    last_accept_ = mono_s();
    ss.heard = last_accept_;
    ++accepted_;
    queue_.push_back(m);
  }

 public:
  /// Messages accepted so far.
  long accepted() const { return accepted_; }
  /// Sources whose sequence numbers are tracked (at most kMaxSources).
  size_t sources_tracked() const { return last_seq_.size(); }
  static constexpr size_t kMaxSources = 64;

 private:
  static bool is_repeat(const M& m) {
    if constexpr (std::is_same_v<M, ship_state_t>) return (m.status & ship_state_t::REPEAT) != 0;
    return false;
  }

  lcm::LCM* lcm_;
  Check check_;
  Rejects& rejects_;
  std::string channel_;
  bool allow_repeat_;
  struct SourceSeq {
    int64_t last = -1;
    int old_in_a_row = 0;
    double heard = 0.0;  // when it was last accepted (monotonic)
  };
  std::map<int64_t, SourceSeq> last_seq_;  // per publisher source
  long resyncs_ = 0;
  Authority authority_;
  SourceAuthority who_{authority_};
  double last_accept_ = 0.0;
  long accepted_ = 0;
  std::deque<M> queue_;
};

}  // namespace nomoto::lcm_node
