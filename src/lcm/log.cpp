#include "nomoto/core/units.hpp"
#include "nomoto/lcm/decode.hpp"
#include "nomoto/lcm/log.hpp"

#include "nomoto/io/nmea.hpp"

#include "nomoto/io/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <algorithm>
#include <climits>
#include <map>
#include <set>
#include <tuple>
#include <stdexcept>

#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/disturbance_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/autopilot_status_v1_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_cmd_v1_t.hpp"
#include "nomoto/rudder_state_v1_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "continuity.hpp"
#include "log_events.hpp"
#include "node_util.hpp"
#include "log_detail.hpp"
#include "nomoto/lcm/signing.hpp"

namespace nomoto {
using namespace log_detail;

namespace {
/// The log's clock: the events' times in file order, each the last one's plus
/// its step forward. The stamps are the recorder's wall clock; one stepped
/// back 1 h mid-run once sent 601 commands to "other sources", and one
/// stepped back 10 s dropped a whole run of a restart log. A step back counts
/// as no time; a step forward as a silence, which the take-over rule
/// survives (the followed source is heard again at once).
class LogClock {
 public:
  int64_t operator()(int64_t stamp) {
    // (in unsigned arithmetic, saturating: a damaged stamp of -9.2e18 once
    // overflowed the step; libFuzzer, UBSan)
    const uint64_t step = stamp > last_ ? static_cast<uint64_t>(stamp) - static_cast<uint64_t>(last_) : 0;
    const uint64_t room = static_cast<uint64_t>(INT64_MAX) - static_cast<uint64_t>(clock_ < 0 ? 0 : clock_);
    clock_ = !started_ ? stamp : step >= room ? INT64_MAX : clock_ + static_cast<int64_t>(step);
    started_ = true;
    last_ = stamp;
    return clock_;
  }

 private:
  bool started_ = false;
  int64_t last_ = 0, clock_ = 0;
};

/// The sources that were the loop's, by the rule the loop's consumers use
/// (SourceAuthority): the first heard is authoritative; another source
/// becomes so only once the authoritative one has been silent for
/// kTakeoverSilence_us of log time (a restarted process: a new run). Each
/// authoritative source once, in the order it took over; every other source
/// is foreign, however many messages it sent (a count once chose a fake ship
/// of 4,000 states over the real one of 3,001).
constexpr int64_t kTakeoverSilence_us = 1000000;  // the processes' default --timeout
template <class M>
std::vector<int64_t> successive(const std::map<int64_t, Stream<M>>& by_source,
                                const std::function<double(int64_t place)>& clock = {},
                                const std::function<bool(int64_t source)>& include = {}) {
  std::vector<std::tuple<int64_t, int64_t, int64_t>> events;  // (place in the file, log time, source)
  for (const auto& [src, st] : by_source)
    if (!include || include(src))
      for (size_t i = 0; i < st.at.size(); ++i) events.push_back({st.order[i], st.at[i], src});
  std::sort(events.begin(), events.end());
  // (the processes' rule, TakeoverRule, on log time or, given, another
  // clock: a lockstep ship's states)
  lcm_node::TakeoverRule rule(static_cast<double>(kTakeoverSilence_us));
  std::vector<int64_t> chosen;
  for (const auto& [place, t, src] : events) {
    const auto says = rule.hear(src, clock ? clock(place) : static_cast<double>(t));
    if ((says == lcm_node::TakeoverRule::Says::kFirst || says == lcm_node::TakeoverRule::Says::kTakesOver) &&
        std::find(chosen.begin(), chosen.end(), src) == chosen.end())
      chosen.push_back(src);
  }
  return chosen;
}
/// What a log holds, by source and in log order: the valid ship states,
/// the commands that answer a tick, the seaways (by ship, by tick).
/// Every event of the log: the valid messages into streams, the rest
/// counted in rep (invalid, events missing, where the reading ended).
LogStreams read_streams(LogEventReader& log, const Channels& ch, LogReadReport& rep,
                        std::shared_ptr<const SigningKey> key) {
  LogSignatures signatures(std::move(key));
  LogStreams S;
  auto& states = S.states;
  auto& cmds = S.cmds;
  auto& seas = S.seas;
  auto& sea_messages = S.sea_messages;
  auto& naming_pilots = S.naming_pilots;
  auto valid_state = [](const ship_state_t& m) {
    return std::isfinite(m.t_sim) && std::isfinite(m.heading) && std::isfinite(m.yaw_rate) &&
           std::isfinite(m.speed) && std::isfinite(m.rudder) && m.t_sim >= 0 && m.speed >= 0 &&
           std::abs(m.yaw_rate) <= 2.0 && std::abs(m.rudder) <= M_PI / 2 && m.seq >= 0 &&
           std::abs(m.heading) <= 1.7e5 && m.speed <= 300 && m.t_sim <= 1e10;  // (the CSV reader's physics)
  };
  int64_t last_event = -1, place = 0, last_tick = -1;
  LogClock log_clock;
  lcm_node::ShipStateContinuity continuity;
  while (const LogEventData* ev = log.next()) {
    const int64_t at = log_clock(ev->timestamp);
    ++place;
    // lcm-logger and nomoto-record number the events 0, 1, 2, ...: a jump is
    // events the reader skipped (damaged bytes); a number not after the last
    // one's, a block of the file again or out of its place
    const bool jump = last_event >= 0 && ev->eventnum > last_event + 1;
    const bool back = last_event >= 0 && ev->eventnum <= last_event;
    if (jump) rep.events_missing += ev->eventnum - last_event - 1;
    if (back) ++rep.events_back;
    if ((jump || back || log.bytes_skipped() > 0) && rep.damage_after_tick == LogReadReport::kNoDamage)
      rep.damage_after_tick = last_tick;
    last_event = std::max(last_event, ev->eventnum);
    const bool loop_message = ev->channel == ch.ship_state || ev->channel == ch.rudder_cmd || ev->channel == ch.disturbance;
    if (loop_message && !signatures.keep(ev, rep)) continue;
    if (ev->channel == ch.ship_state) {
      ship_state_t m{};
      // (and what the autopilot refuses: a copied source whose heading
      // jumps, or whose time is not its tick times its tick length, logged
      // ahead of the real tick, was once kept as that tick)
      if (!decode(ev, &m) || !valid_state(m) || !continuity.check(m).empty()) {
        ++rep.invalid;
        continue;
      }
      states[m.source].add(m, at, place);
      last_tick = m.seq;
    } else if (ev->channel == ch.rudder_cmd) {
      rudder_cmd_t m{};
      if (!decode_command(ev, &m) || !std::isfinite(m.angle) || !std::isfinite(m.t_sim)) {
        ++rep.invalid;
        continue;
      }
      S.cmd_seqs[m.source].emplace(m.seq, m.answers_seq);
      if (m.answers_seq < 0) continue;  // a safe-state command answers no tick
      cmds[m.source].add(m, at, place);
      if (m.answers_source != 0) naming_pilots.insert(m.source);
    } else if (ev->channel == ch.disturbance) {
      disturbance_t m{};
      if (!decode(ev, &m) || !std::isfinite(m.total) || !std::isfinite(m.wave) || !std::isfinite(m.wind)) {
        ++rep.invalid;
        continue;
      }
      seas[m.source].emplace(m.seq, m);
      ++sea_messages[m.source];
    }
  }
  // where the last whole event ended against the file's size (a cut event is lost)
  rep.read_to_byte = log.read_to_byte();
  rep.file_bytes = log.file_bytes();
  rep.bytes_skipped = log.bytes_skipped();
  if (rep.read_to_byte < rep.file_bytes && rep.damage_after_tick == LogReadReport::kNoDamage)
    rep.damage_after_tick = last_tick;
  return S;
}

/// The ships of the loop, in the order the loop first answered them.
std::vector<int64_t> loop_ships(const LogStreams& S) {
  const auto& states = S.states;
  const auto& cmds = S.cmds;
  const auto& naming_pilots = S.naming_pilots;
  // The ships of the loop are the ones the loop answered: commands name the
  // ship they answer, so the runs are the ships the loop's autopilots (the
  // take-over rule on RUDDER_CMD) answered, in the order they were first
  // answered; a ship nobody answered is foreign however many states it sent
  // (two ships started together once gave the second's run for the first's).
  // A recording made before commands named their ship: the take-over rule
  // on SHIP_STATE.
  std::vector<int64_t> ships;
  if (naming_pilots.empty()) {
    ships = successive(states);
  } else {
    std::map<int64_t, int64_t> first_answer;  // ship -> place of the first command answering it
    for (int64_t p : successive(cmds, {}, [&](int64_t src) { return naming_pilots.count(src) > 0; })) {
      const auto& st = cmds.at(p);
      for (size_t i = 0; i < st.msgs.size(); ++i)
        if (const int64_t s = st.msgs[i].answers_source; s != 0 && states.count(s)) {
          auto [it, fresh] = first_answer.emplace(s, st.order[i]);
          if (!fresh) it->second = std::min(it->second, st.order[i]);
        }
    }
    std::vector<std::pair<int64_t, int64_t>> by_place;
    for (const auto& [s, at] : first_answer) by_place.push_back({at, s});
    std::sort(by_place.begin(), by_place.end());
    for (const auto& [at, s] : by_place) ships.push_back(s);
  }
  return ships;
}

/// Run r of the log: ship ships[r]'s ticks with the commands answering them
/// (from the autopilots the take-over rule follows) and its seaway.
/// cmds_used: the commands it took.
LogRun make_run(const std::string& path, const LogStreams& S, const std::vector<int64_t>& ships, size_t r,
                LogReadReport& rep, long* cmds_used) {
  const auto& cmds = S.cmds;
  const auto& seas = S.seas;
  const auto& st = S.states.at(ships[r]);
    LogRun run;
    run.ship_source = ships[r];
    run.log_start_s = st.first() * 1e-6;
    run.log_end_s = st.last() * 1e-6;
    // the run's commands: those naming its ship as the one they answer (two
    // ships at once never share one); in a recording made before commands
    // named it, those logged from its first state to the next run's
    const int64_t from = st.order.front(), to = r + 1 < ships.size() ? S.states.at(ships[r + 1]).order.front() : INT64_MAX;
    std::map<int64_t, Stream<rudder_cmd_t>> window;
    for (const auto& [csrc, cst] : cmds)
      for (size_t i = 0; i < cst.msgs.size(); ++i) {
        const int64_t answered = cst.msgs[i].answers_source;
        if (answered != 0 ? answered == ships[r] : cst.order[i] >= from && cst.order[i] < to)
          window[csrc].add(cst.msgs[i], cst.at[i], cst.order[i]);
      }
    std::map<int64_t, double> cmd;  // answers_seq -> angle; a later autopilot's answer wins
    // In lockstep an autopilot is silent only while the ship publishes: its
    // silence counted in the ship's states (a third of a timeout each, the
    // waiting ship's repeat), as the gear counts it; a stalled ship makes
    // no autopilot silent
    std::function<double(int64_t)> ship_clock;
    if (!st.msgs.empty() && (st.msgs.front().status & ship_state_t::LOCKSTEP))
      ship_clock = [&st](int64_t place) {  // the ship's states logged up to this place in the file
        const auto n = std::upper_bound(st.order.begin(), st.order.end(), place) - st.order.begin();
        return lcm_node::ship_state_clock(static_cast<long>(n), static_cast<double>(kTakeoverSilence_us));
      };
    if (!window.empty()) {
      for (int64_t p : successive(window, ship_clock)) {
        run.pilot_sources.push_back(p);
        for (const auto& c : window.at(p).msgs) cmd[c.answers_seq] = c.angle;
        *cmds_used += static_cast<long>(window.at(p).msgs.size());
      }
    }
    std::map<int64_t, ship_state_t> ticks;
    for (const auto& m : st.msgs)
      if (!ticks.emplace(m.seq, m).second) ++rep.repeats;  // the first of any repeats
    run.restart = !ticks.empty() && ticks.begin()->first == 0 && (ticks.begin()->second.status & ship_state_t::RESTART);
    // the verified stream of a lockstep run has every tick, or a hole (a
    // damaged message dropped); a realtime one may lose some to the logger
    const bool lockstep = !ticks.empty() && (ticks.begin()->second.status & ship_state_t::LOCKSTEP);
    for (auto a = ticks.begin(), b = std::next(a); rep.key_given && b != ticks.end(); ++a, ++b) {
      const long gap = static_cast<long>(b->first - a->first - 1);
      if (gap > 0 && !lockstep) rep.realtime_lost += gap;
      if (gap > 0 && lockstep && rep.ticks_missing == 0) rep.first_missing_tick = a->first + 1;
      if (gap > 0 && lockstep) rep.ticks_missing += gap;
    }
    run.ended = !ticks.empty() && (ticks.rbegin()->second.status & ship_state_t::END);
    TimeSeries& ts = run.series;
    ts.source = ships.size() > 1 ? path + " (run " + std::to_string(r + 1) + ")" : path;
    double last_t = -INFINITY;
    std::vector<int64_t> kept_ticks;
    for (const auto& [k, s] : ticks) {
      if (!(s.t_sim > last_t)) {
        ++rep.out_of_order;
        continue;
      }
      last_t = s.t_sim;
      kept_ticks.push_back(k);
      // the command answering this tick; none recorded: NaN (an empty cell),
      // never 0.0 or the last one (a lost command once read as 0.0, true 10)
      auto c = cmd.find(k);
      ts.t_s.push_back(s.t_sim);
      ts.rudder_cmd_deg.push_back(c != cmd.end() ? c->second * kDeg : NAN);
      if (c == cmd.end()) ++rep.commands_missing;
      ts.rudder_deg.push_back(s.rudder * kDeg);
      ts.heading_deg.push_back(s.heading * kDeg);
      ts.yaw_rate_degps.push_back(s.yaw_rate * kDeg);
      ts.speed_mps.push_back(s.speed);
    }
    // the seaway the ship published for each tick, where it sailed in one
    if (auto sea = seas.find(ships[r]); sea != seas.end()) {
      long missing = 0;
      for (int64_t k : kept_ticks)
        if (!sea->second.count(k)) ++missing;
      if (missing == 0) {
        for (int64_t k : kept_ticks) {
          const disturbance_t& d = sea->second.at(k);
          ts.disturbance_deg.push_back(d.total * kDeg);
          ts.disturbance_wave_deg.push_back(d.wave * kDeg);
          ts.disturbance_wind_deg.push_back(d.wind * kDeg);
        }
      } else {
        rep.disturbance_missing += missing;
      }
    }
    rep.kept += static_cast<long>(run.series.size());
  return run;
}

}  // namespace

std::vector<LogRun> read_lcm_runs(const std::string& path, const Channels& ch, LogReadReport* report,
                                  std::shared_ptr<const SigningKey> key) {
  check_log(path);
  LogEventReader log(path);
  LogReadReport rep;
  rep.key_given = key != nullptr;
  const LogStreams S = read_streams(log, ch, rep, std::move(key));
  if (S.states.empty() && rep.key_given && rep.verified == 0)
    throw std::runtime_error("LCM log " + path + ": no message in it is signed with this key (" +
                             std::to_string(rep.unverified) + " unsigned or signed with another key)");
  if (S.states.empty())
    throw std::runtime_error("LCM log " + path + " holds no valid " + ch.ship_state + " messages");
  std::vector<int64_t> ships = loop_ships(S);
  // a ship the loop answered while its own ship was stalled (heard again
  // later: a restarted ship is a new source and the old one is never heard
  // again) is no run of the loop: foreign (TakeoverRule's return)
  std::map<int64_t, std::pair<int64_t, int64_t>> answered;  // ship -> first and last place of a command naming it
  for (const auto& [csrc, cst] : S.cmds)
    for (size_t i = 0; i < cst.msgs.size(); ++i)
      if (const int64_t a = cst.msgs[i].answers_source; a != 0) {
        auto [it, fresh] = answered.emplace(a, std::make_pair(cst.order[i], cst.order[i]));
        if (!fresh) it->second = {std::min(it->second.first, cst.order[i]), std::max(it->second.second, cst.order[i])};
      }
  for (size_t j = 1; j < ships.size();) {
    bool during_a_stall = false;
    for (size_t i = 0; i < j && answered.count(ships[j]); ++i)
      during_a_stall = during_a_stall ||
                       (answered.count(ships[i]) && answered.at(ships[i]).second > answered.at(ships[j]).first);
    if (during_a_stall)
      ships.erase(ships.begin() + static_cast<long>(j));
    else
      ++j;
  }
  if (ships.empty())
    throw std::runtime_error("LCM log " + path + ": none of its " + ch.ship_state +
                             " sources was answered by the commands it holds (they answer ships not recorded)");
  for (const auto& [src, st] : S.states)
    if (std::find(ships.begin(), ships.end(), src) == ships.end()) rep.foreign += static_cast<long>(st.msgs.size());
  std::vector<LogRun> runs;
  long cmds_used = 0, cmds_total = 0;
  for (const auto& [src, st] : S.cmds) cmds_total += static_cast<long>(st.msgs.size());
  for (size_t r = 0; r < ships.size(); ++r) runs.push_back(make_run(path, S, ships, r, rep, &cmds_used));
  rep.foreign += cmds_total - cmds_used;
  // a seaway published by a source that is no ship of the loop (a foreign
  // DISTURBANCE was ignored, and not counted)
  for (const auto& [src, n] : S.sea_messages)
    if (std::find(ships.begin(), ships.end(), src) == ships.end()) rep.foreign += n;
  rep.runs = static_cast<long>(runs.size());
  rep.end_missing = !runs.back().ended;
  if (rep.key_given) verified_continuity(S, runs, rep);
  rep.ship_source = runs.front().ship_source;
  rep.pilot_source = runs.front().pilot_sources.empty() ? 0 : runs.front().pilot_sources.front();
  if (report) *report = rep;
  return runs;
}

TimeSeries read_lcm_log(const std::string& path, const Channels& ch, LogReadReport* report,
                        std::shared_ptr<const SigningKey> key) {
  std::vector<LogRun> runs = read_lcm_runs(path, ch, report, std::move(key));
  if (runs.size() > 1)
    throw std::runtime_error("LCM log " + path + " holds " + std::to_string(runs.size()) +
                             " runs of the ship (its process restarted): `nomoto convert " + path +
                             " --csv OUT.csv` writes one CSV per run; analyse those");
  return std::move(runs.front().series);
}

TimeSeries read_series(const std::string& path, std::shared_ptr<const SigningKey> key) {
  // a file that cannot be opened is no LCM log: read_csv names it and the reason
  if (is_lcm_log(path)) {
    // what convert flags (exit 6) is never analysed without a word
    LogReadReport rep;
    TimeSeries ts = read_lcm_log(path, {}, &rep, std::move(key));
    if (rep.incomplete())
      throw FlawedLog(path + " is not a whole recording: " + rep.summary() +
                      " (`nomoto convert` writes what it holds to a CSV, to be analysed knowingly)");
    if (const std::string s = rep.signatures(); !s.empty()) ts.notes.push_back(s);
    return ts;
  }
  if (is_nmea_log(path)) {
    NmeaLogReport rep;
    TimeSeries ts = read_nmea_log(path, &rep);
    std::fprintf(stderr, "%s: NMEA 0183: %s\n", path.c_str(), rep.summary().c_str());
    for (const auto& e : rep.first_errors) std::fprintf(stderr, "  %s\n", e.c_str());
    return ts;
  }
  return read_csv(path);
}

}  // namespace nomoto
