// The checks of an LCM log beside its reading (log.cpp; nomoto/lcm/log.hpp):
// its signatures, the continuity of its verified stream, and the sequence
// gaps of every stream.
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>

#include "log_detail.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/autopilot_status_v1_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/rudder_state_v1_t.hpp"

namespace nomoto {
namespace log_detail {

void check_log(const std::string& path) {
  std::ifstream probe(path);
  if (!probe) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (!is_lcm_log(path)) throw std::runtime_error("cannot read LCM log " + path + ": not an LCM log file");
}

namespace {
/// The tick a loop message is of (-1: none).
long long seq_of(const LogEventData* ev) {
    ship_state_t s{};
    rudder_cmd_t c{};
    if (decode(ev, &s)) return s.seq;
    if (decode(ev, &c)) return c.answers_seq;
    return -1;
  }
}  // namespace

bool LogSignatures::keep(const LogEventData* ev, LogReadReport& rep) {
    rep.key_given = key_ != nullptr;
    if (!key_) {
      if (signing::has_trailer(ev->data.data(), ev->datalen)) ++rep.signed_unchecked;
      return true;
    }
    auto it = by_channel_.find(ev->channel);
    if (it == by_channel_.end()) it = by_channel_.emplace(ev->channel, signing::Verifier(key_, 0.0)).first;
    switch (it->second.check(ev->channel, ev->data.data(), ev->datalen)) {
      case signing::Check::kOk:
        ++rep.verified;
        return true;
      case signing::Check::kReplay:
        if (++rep.replays == 1) rep.first_replay_tick = seq_of(ev);
        return false;
      default:
        ++rep.unverified;
        return false;
    }
  }

/// With a key, the verified stream of a recording is whole only where each
/// run's autopilots' commands follow each other (a command whose signature
/// failed, or that was cut out, leaves a jump in its source's sequence
/// numbers), every run after the first begins at tick 0, and every run but
/// the last ends with END or is followed by a restart (RESTART): a log cut
/// and spliced onto another signed run's tail once read as two whole runs.
void verified_continuity(const LogStreams& S, const std::vector<LogRun>& runs, LogReadReport& rep) {
  for (const auto& run : runs) {
    const auto& st = S.states.at(run.ship_source).msgs;
    const bool lockstep = !st.empty() && (st.front().status & ship_state_t::LOCKSTEP);
    // the ticks some command of the run's autopilots answers
    std::set<int64_t> answered;
    for (int64_t p : run.pilot_sources)
      if (const auto c = S.cmds.find(p); c != S.cmds.end())
        for (const auto& m : c->second.msgs) answered.insert(m.answers_seq);
    for (int64_t p : run.pilot_sources) {
      const auto it = S.cmd_seqs.find(p);
      if (it == S.cmd_seqs.end()) continue;
      for (auto a = it->second.begin(), b = std::next(a); b != it->second.end(); ++a, ++b) {
        const long gap = static_cast<long>(b->first - a->first - 1);
        if (gap <= 0) continue;
        // a lost command whose ticks were all answered again (the waiting
        // ship repeats its state): no hole in the data, said; else a flaw
        bool hole = false;
        for (int64_t k = std::max<int64_t>(a->second, 0); k <= b->second && !hole; ++k) hole = !answered.count(k);
        if (!lockstep || !hole) {
          rep.realtime_lost += gap;
        } else {
          if (rep.commands_lost == 0) rep.commands_lost_after_tick = a->second;
          rep.commands_lost += gap;
        }
      }
    }
  }
  for (size_t r = 0; r < runs.size() && rep.runs_broken.empty(); ++r) {
    const TimeSeries& ts = runs[r].series;
    if (r > 0 && !ts.t_s.empty() && ts.t_s.front() > 1e-9)
      rep.runs_broken = "run " + std::to_string(r + 1) + " begins at t = " + std::to_string(ts.t_s.front()) +
                        " s, not at its tick 0 (its first ticks are missing)";
    else if (r + 1 < runs.size() && !runs[r].ended && !runs[r + 1].restart)
      rep.runs_broken = "run " + std::to_string(r + 1) + " stops without END and the next is no restart (RESTART): it was cut";
  }
}

}  // namespace log_detail

using namespace log_detail;

std::vector<StreamGaps> log_gaps(const std::string& path, const Channels& ch, std::shared_ptr<const SigningKey> key) {
  check_log(path);
  LogEventReader log(path);
  LogReadReport ignored;
  LogSignatures signatures(std::move(key));
  std::map<std::pair<std::string, int64_t>, StreamGaps> streams;
  std::map<std::pair<std::string, int64_t>, int64_t> last;
  std::map<std::string, long> bad;
  // a - b, saturated (forged counts of -9.2e18 overflowed it: libFuzzer, UBSan)
  auto diff = [](int64_t a, int64_t b) {
    int64_t d = 0;
    return __builtin_sub_overflow(a, b, &d) ? (a > b ? INT64_MAX : INT64_MIN) : d;
  };
  auto note = [&](const std::string& channel, int64_t source, int64_t seq) {
    auto key = std::make_pair(channel, source);
    auto& g = streams[key];
    if (g.messages == 0) {
      g.channel = channel;
      g.source = source;
      g.first_seq = seq;
    } else {
      const int64_t step = diff(seq, last[key]);
      if (step == 0) ++g.repeats;
      else if (step > 1000000) ++g.jumps;  // a forged or reset count: not 2^62 "missing"
      else if (step > 1) g.missing += static_cast<long>(step - 1);
    }
    if (g.messages == 0 || diff(seq, last[key]) <= 1000000) last[key] = std::max(seq, g.messages ? last[key] : seq);
    g.last_seq = last[key];
    ++g.messages;
  };
  while (const LogEventData* ev = log.next()) {
    if (!signatures.keep(ev, ignored)) continue;
    // decodes the event as message type M and notes its stream; false if it is not an M
    auto track = [&](auto as_type) {
      decltype(as_type) m;
      if (!decode(ev, &m)) return false;
      note(ev->channel, m.source, m.seq);
      return true;
    };
    bool ok = true;
    // (a recording made before answers named their ship: its v1 types)
    if (ev->channel == ch.ship_state) ok = track(ship_state_t{});
    else if (ev->channel == ch.rudder_cmd) ok = track(rudder_cmd_t{}) || track(rudder_cmd_v1_t{});
    else if (ev->channel == ch.rudder_state) ok = track(rudder_state_t{}) || track(rudder_state_v1_t{});
    else if (ev->channel == ch.autopilot_status) ok = track(autopilot_status_t{}) || track(autopilot_status_v1_t{});
    else if (ev->channel == ch.heading_setpoint) ok = track(heading_setpoint_t{});
    if (!ok) ++bad[ev->channel];
  }
  std::vector<StreamGaps> out;
  for (auto& [k, g] : streams) {
    g.undecodable = bad.count(g.channel) ? bad[g.channel] : 0;
    out.push_back(g);
  }
  return out;
}

}  // namespace nomoto
