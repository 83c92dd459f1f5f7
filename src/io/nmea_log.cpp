// NMEA 0183 logs: a sea-trial log as a recording, a recording as a log
// (nomoto/io/nmea.hpp). The reader goes in stages: the lines to sentences
// (read_events), the sentences to heading rows and each sensor's samples
// (scan), the rows' times (row_times), the recording (assemble), its gaps
// and an optional resampling.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "nmea_detail.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/io/nmea.hpp"

namespace nomoto {
namespace {

using namespace nmea_detail;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr long double kMaxClockJump_s = 30 * 86400.0L;  ///< a clock jumping forward more: refused

struct Event {
  long line;
  long double prefix_t;  ///< NaN without a prefix
  NmeaSentence s;
};

/// A log's reading so far: the report, and its first problems with line numbers.
struct Reading {
  std::string path;
  NmeaLogReport rep;
  void error(long line, const std::string& why) {
    if (rep.first_errors.size() < 5) rep.first_errors.push_back(path + " line " + std::to_string(line) + ": " + why);
  }
};

/// The lines to sentences (with their prefix times); the others counted.
std::vector<Event> read_events(const std::string& log_text, Reading& R) {
  std::istringstream in(log_text);
  NmeaLogReport& rep = R.rep;
  std::vector<Event> events;
  std::string line;
  long double last_prefix = -std::numeric_limits<long double>::infinity();
  while (std::getline(in, line)) {
    ++rep.lines;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto p = line.find_first_of("$!");
    if (p == std::string::npos) {
      ++rep.unparseable, R.error(rep.lines, "not an NMEA sentence");
      continue;
    }
    Event e{rep.lines, kNaN, {}};
    if (p > 0 && !prefix_time(line.substr(0, p), &e.prefix_t)) {
      ++rep.unparseable, R.error(rep.lines, "unreadable time prefix '" + line.substr(0, p) + "'");
      continue;
    }
    std::string why;
    if (!parse_nmea(line.substr(p), &e.s, &why)) {
      (why.rfind("bad checksum", 0) == 0 ? rep.bad_checksum : rep.unparseable) += 1;
      R.error(rep.lines, why);
      continue;
    }
    // the logger's clock going back: its rows would be dropped or misplaced
    // (41 rows once went without a word); refused, naming the line
    if (std::isfinite(static_cast<double>(e.prefix_t))) {
      if (std::isfinite(static_cast<double>(last_prefix)) && e.prefix_t - last_prefix > kMaxClockJump_s)
        throw std::runtime_error(R.path + " line " + std::to_string(rep.lines) + ": the logger's time jumps forward " +
                                 fixed(static_cast<double>(e.prefix_t - last_prefix) / 86400, 1) +
                                 " days: no trial's clock (a wrong date, or two logs joined), not read");
      if (e.prefix_t < last_prefix)
        throw std::runtime_error(R.path + " line " + std::to_string(rep.lines) + ": the logger's time goes back " +
                                 fixed(static_cast<double>(last_prefix - e.prefix_t), 3) +
                                 " s: a log whose clock runs back is not read (split it where the clock was reset)");
      last_prefix = e.prefix_t;
    }
    ++rep.sentences;
    if (line[p] == '!') {
      ++rep.other;
      continue;
    }
    events.push_back(std::move(e));
  }
  return events;
}

/// A heading sentence: a row of the recording.
struct Row {
  size_t event;
  long double prefix_t;
  double heading;
};
/// A sensor's sentence: its value, at its event.
struct Sample {
  size_t event;
  double value;
};
/// What the sentences hold, by kind.
struct Scan {
  std::vector<Row> rows;
  std::vector<std::pair<size_t, long double>> fixes;  // (event, UTC) of ZDA / RMC
  std::vector<Sample> rates, rudders, speeds;         // each sensor's own samples
  bool zda_clock = false;                             // the fixes are ZDA's (else RMC's)
};

/// A ZDA's or RMC's time: a clock going back is refused, naming the line; one
/// standing still is not used (said).
void add_time_fix(Scan& S, size_t event, long double utc, long line, Reading& R) {
  if (!S.fixes.empty() && utc - S.fixes.back().second > kMaxClockJump_s)  // (a ZDA's date 26 years on: fuzzed)
    throw std::runtime_error(R.path + " line " + std::to_string(line) + ": the time of the " + (S.zda_clock ? "ZDA" : "RMC") +
                             " sentences jumps forward " + fixed(static_cast<double>(utc - S.fixes.back().second) / 86400, 1) +
                             " days: no trial's clock (a wrong date, or two logs joined), not read");
  if (!S.fixes.empty() && utc < S.fixes.back().second)
    throw std::runtime_error(R.path + " line " + std::to_string(line) + ": the time of the " + (S.zda_clock ? "ZDA" : "RMC") +
                             " sentences goes back " + fixed(static_cast<double>(S.fixes.back().second - utc), 3) +
                             " s: a log whose clock runs back is not read (split it where the clock was reset)");
  if (!S.fixes.empty() && utc <= S.fixes.back().second) {
    ++R.rep.invalid;
    R.error(line, "time " + std::to_string(static_cast<double>(utc - S.fixes.back().second)) + " s after the last one: not used");
    return;
  }
  S.fixes.push_back({event, utc});
}

/// The sources (by preference) and, over the events, the heading rows and
/// each sensor's samples. Throws when the log has no heading sentence.
Scan scan(const std::vector<Event>& events, Reading& R) {
  NmeaLogReport& rep = R.rep;
  // the sources, by preference
  auto has = [&](const char* type) {
    return std::any_of(events.begin(), events.end(), [&](const Event& e) { return e.s.type == type; });
  };
  for (const char* t : {"HDT", "THS", "HDG"})
    if (rep.heading_from.empty() && has(t)) rep.heading_from = t;
  if (has("ROT")) rep.yaw_rate_from = "ROT";
  if (has("RSA")) rep.rudder_from = "RSA";
  for (const char* t : {"VHW", "VTG", "RMC"})
    if (rep.speed_from.empty() && has(t)) rep.speed_from = t;
  if (rep.heading_from.empty())
    throw std::runtime_error("NMEA log " + R.path + ": no heading sentence (HDT, THS or HDG) in " +
                             std::to_string(rep.sentences) + " sentences" +
                             (rep.first_errors.empty() ? "" : " (first problem: " + rep.first_errors.front() + ")"));
  // pass over the events: rows at each heading sentence, each sensor's samples
  Scan S;
  // the time sentences: ZDA where the log has it, else RMC (one clock: a
  // second of each would make two fixes of one instant)
  const bool has_zda = S.zda_clock = has("ZDA");
  auto add_fix = [&](size_t event, long double utc, long line) { add_time_fix(S, event, utc, line, R); };
  auto& rows = S.rows;
  auto& rates = S.rates;
  auto &rudders = S.rudders, &speeds = S.speeds;
  for (size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    const auto& f = e.s.fields;
    auto field = [&](size_t k) { return k < f.size() ? f[k] : std::string(); };
    auto value = [&](size_t k, double* v) { return to_number(field(k), v); };
    auto bad = [&](const std::string& why) {
      ++rep.invalid;
      R.error(e.line, e.s.talker + e.s.type + ": " + why);
    };
    const std::string& type = e.s.type;
    double v = 0;
    if (type == rep.heading_from) {
      // one heading source: the first talker's; another's (a second gyro)
      // is never merged into its rows, only counted and said
      if (rep.heading_talker.empty()) rep.heading_talker = e.s.talker;
      if (e.s.talker != rep.heading_talker) {
        if (rep.other_heading++ == 0) rep.other_heading_talker = e.s.talker, rep.other_heading_line = e.line;
        continue;
      }
      double h = 0;
      if (!value(0, &h) || h < 0 || h > 360) {
        bad("heading field '" + field(0) + "' is not in [0, 360]");
        continue;
      }
      if (type == "THS" && field(1) == "V") {
        bad("mode V (invalid)");
        continue;
      }
      if (type == "HDG") {
        double dev = 0, var = 0;
        if (value(1, &dev)) h += field(2) == "W" ? -dev : dev;
        if (value(3, &var)) h += field(4) == "W" ? -var : var;
      }
      rows.push_back({i, e.prefix_t, h});
    } else if (type == "ROT") {
      if (field(1) != "A" || !value(0, &v) || std::abs(v) > 21600)  // (a turn a second at most: the CSV's physics)
        bad("rate of turn '" + field(0) + "', status '" + field(1) + "'");
      else rates.push_back({i, v / 60});
    } else if (type == "RSA") {
      if (field(1) != "A" || !value(0, &v) || std::abs(v) > 90) bad("rudder '" + field(0) + "', status '" + field(1) + "'");
      else rudders.push_back({i, v});
    } else if (type == "VHW" || type == "VTG" || type == "RMC") {
      if (type == "RMC") {
        double tod = 0, date = 0;
        if (!has_zda && field(1) == "A" && time_of_day(field(0), &tod) && field(8).size() == 6 && value(8, &date)) {
          const int dd = static_cast<int>(date / 10000), mm = static_cast<int>(date / 100) % 100, yy = static_cast<int>(date) % 100;
          if (dd >= 1 && dd <= 31 && mm >= 1 && mm <= 12)
            add_fix(i, static_cast<long double>(days_from_civil(2000 + yy, static_cast<unsigned>(mm), static_cast<unsigned>(dd)) * 86400) + tod, e.line);
        }
      }
      if (type != rep.speed_from) continue;
      const size_t k = type == "RMC" ? 6 : 4;
      const bool valid = type == "RMC" ? field(1) == "A" : (type == "VTG" ? field(8) != "N" : true);
      double mps = kNaN;
      if (valid && value(k, &v)) mps = v * kKnotMps;
      else if (type == "VHW" && value(6, &v)) mps = v / 3.6;  // km/h only
      if (mps >= 0 && mps <= 300) speeds.push_back({i, mps});  // (the CSV's physics)
      else bad("speed '" + field(k) + "'");
    } else if (type == "ZDA") {
      double tod = 0, d = 0, m = 0, y = 0;
      if (time_of_day(field(0), &tod) && value(1, &d) && value(2, &m) && value(3, &y) && y >= 1970 && y <= 2200 && d >= 1 && d <= 31 && m >= 1 && m <= 12)
        add_fix(i, static_cast<long double>(days_from_civil(static_cast<int64_t>(y), static_cast<unsigned>(m), static_cast<unsigned>(d)) * 86400) + tod, e.line);
      else
        bad("time '" + field(0) + "' or date");
    } else if (type != "HDT" && type != "THS" && type != "HDG") {
      ++rep.other;
    }
  }
  return S;
}

/// The rows' times: the prefix where every row has one, else the time
/// sentences. Throws when the log has neither.
std::vector<long double> row_times(const Scan& S, const std::vector<Event>& events, Reading& R, bool* prefixed_out) {
  NmeaLogReport& rep = R.rep;
  const auto& rows = S.rows;
  const auto& fixes = S.fixes;
  // the rows' times: the prefix where every row has one, else the time sentences
  std::vector<long double> t(rows.size(), kNaN);
  const bool prefixed = !rows.empty() && std::all_of(rows.begin(), rows.end(), [](const Row& r) { return std::isfinite(r.prefix_t); });
  if (prefixed) {
    rep.time_from = "the logger's prefix";
    for (size_t i = 0; i < rows.size(); ++i) t[i] = rows[i].prefix_t;
  } else if (!fixes.empty()) {
    rep.time_from = S.zda_clock ? "ZDA" : "RMC";
    size_t r = 0;
    long double step = kNaN;  // between rows in the last span with two fixes
    for (size_t k = 0; k < fixes.size(); ++k) {
      const size_t from = fixes[k].first, to = k + 1 < fixes.size() ? fixes[k + 1].first : events.size();
      std::vector<size_t> in_span;
      for (; r < rows.size() && rows[r].event < to; ++r)
        if (rows[r].event > from) in_span.push_back(r);
      if (in_span.empty()) continue;
      if (k + 1 < fixes.size()) step = (fixes[k + 1].second - fixes[k].second) / in_span.size();
      // (after the last fix: the spacing before it; a log with one fix has one row)
      for (size_t j = 0; j < in_span.size(); ++j)
        t[in_span[j]] = j == 0 ? fixes[k].second : fixes[k].second + j * step;
    }
  } else {
    throw std::runtime_error("NMEA log " + R.path + ": no time: neither a logger's prefix on every line nor ZDA or RMC sentences");
  }
  *prefixed_out = prefixed;
  return t;
}

/// The recording: each row with the sensors interpolated to its time.
TimeSeries assemble(const Scan& S, const std::vector<Event>& events, const std::vector<long double>& t, bool prefixed,
                    Reading& R) {
  NmeaLogReport& rep = R.rep;
  const auto& rows = S.rows;
  const auto& rates = S.rates;
  const auto& rudders = S.rudders;
  const auto& speeds = S.speeds;
  // each event's time: its prefix, or the time of the heading row at or
  // before it (the sentences of one tick share its time)
  std::vector<long double> event_t(events.size(), kNaN);
  {
    size_t r = 0;
    long double last = kNaN;
    for (size_t i = 0; i < events.size(); ++i) {
      while (r < rows.size() && rows[r].event <= i) last = t[r++];
      event_t[i] = prefixed ? events[i].prefix_t : last;
    }
  }
  // times from here relative to the first row's (a double holds the epoch's
  // 1.8e9 s only to 2e-7 s)
  long double base = 0;
  for (const long double x : t)
    if (std::isfinite(static_cast<double>(x))) {
      base = x;
      break;
    }
  // a sensor's value at a row: linear between its own samples; rows before
  // every sensor's first sample or after its last are left out
  struct Track {
    std::vector<double> t, v;
  };
  auto track = [&](const std::vector<Sample>& samples) {
    Track tr;
    for (const auto& x : samples) {
      const double te = static_cast<double>(event_t[x.event] - base);
      if (!std::isfinite(te)) continue;
      if (!tr.t.empty() && te <= tr.t.back()) {
        if (te == tr.t.back()) tr.v.back() = x.value;  // (the later of one tick)
        continue;
      }
      tr.t.push_back(te), tr.v.push_back(x.value);
    }
    return tr;
  };
  const Track tr_rate = track(rates), tr_rudder = track(rudders), tr_speed = track(speeds);
  const bool with_rate = !tr_rate.t.empty(), with_rudder = !tr_rudder.t.empty(), with_speed = !tr_speed.t.empty();
  if (!with_rate) rep.yaw_rate_from.clear();
  if (!with_rudder) rep.rudder_from.clear();
  if (!with_speed) rep.speed_from.clear();
  auto covered = [](const Track& tr, double x) { return tr.t.empty() || (x >= tr.t.front() && x <= tr.t.back()); };
  TimeSeries ts;
  ts.source = R.path;
  std::vector<double> heading;
  size_t c_rate = 0, c_rudder = 0, c_speed = 0;
  double last_t = -std::numeric_limits<double>::infinity(), start = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const double ti = static_cast<double>(t[i] - base);
    if (ti == last_t && !heading.empty())  // (two headings of one time that disagree: in no time)
      check_turn(heading.back(), rows[i].heading, 0, events[rows[i].event].line, R.path);
    if (!std::isfinite(ti) || ti <= last_t) continue;  // (before the first fix, or not after the last row)
    if (!covered(tr_rate, ti) || !covered(tr_rudder, ti) || !covered(tr_speed, ti)) {
      ++rep.uncovered;
      continue;
    }
    if (!heading.empty()) check_turn(heading.back(), rows[i].heading, ti - last_t, events[rows[i].event].line, R.path);
    last_t = ti;
    if (ts.t_s.empty()) start = ti, rep.start_utc_s = static_cast<double>(t[i]);
    ts.t_s.push_back(ti - start);
    heading.push_back(rows[i].heading);
    if (with_rate) ts.yaw_rate_degps.push_back(interp(tr_rate.t, tr_rate.v, ti, &c_rate));
    if (with_rudder) ts.rudder_deg.push_back(interp(tr_rudder.t, tr_rudder.v, ti, &c_rudder));
    if (with_speed) ts.speed_mps.push_back(interp(tr_speed.t, tr_speed.v, ti, &c_speed));
  }
  if (ts.t_s.size() < 2)
    throw std::runtime_error("NMEA log " + R.path + ": fewer than two heading rows with a time");
  ts.heading_deg = unwrap_deg(heading);
  return ts;
}

}  // namespace

std::string NmeaLogReport::summary() const {
  std::ostringstream o;
  o << lines << " lines, " << sentences << " sentences, " << rows << " rows (heading from " << heading_from
    << ", yaw rate " << (yaw_rate_from.empty() ? "none: no ROT, the column is left out" : "from " + yaw_rate_from)
    << ", rudder " << (rudder_from.empty() ? "none: no RSA" : "from " + rudder_from) << ", speed "
    << (speed_from.empty() ? "none" : "from " + speed_from) << ", time from " << time_from << ")";
  if (bad_checksum || unparseable || invalid)
    o << "; skipped: " << bad_checksum << " bad checksums, " << unparseable << " unparseable, " << invalid
      << " invalid (status V or an empty field)";
  if (uncovered) o << "; " << uncovered << " heading rows before or after the other sensors' samples left out";
  if (other) o << "; " << other << " other sentences";
  if (other_heading)
    o << "; " << other_heading << " " << heading_from << " sentences of a second heading source (talker "
      << other_heading_talker << ", line " << other_heading_line << " the first) not used: the heading is talker "
      << heading_talker << "'s";
  if (!gaps.empty()) {
    o << "; " << gaps.size() << " gap" << (gaps.size() > 1 ? "s" : "") << " in the heading:";
    for (size_t i = 0; i < gaps.size() && i < 3; ++i) o << " " << fixed(gaps[i].t0_s, 1) << "-" << fixed(gaps[i].t1_s, 1) << " s";
    if (gaps.size() > 3) o << " ...";
  }
  return o.str();
}

bool is_nmea_log(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int n = 0; n < 50 && std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto p = line.find_first_of("$!");
    if (p == std::string::npos) return false;
    NmeaSentence s;
    long double t;
    return parse_nmea(line.substr(p), &s, nullptr) && (p == 0 || prefix_time(line.substr(0, p), &t));
  }
  return false;
}

TimeSeries read_nmea_log(const std::string& path, NmeaLogReport* report, double rate_hz) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot open NMEA log " + path + ": " + std::strerror(errno));
  std::ostringstream text;
  text << file.rdbuf();
  return parse_nmea_log(text.str(), path, report, rate_hz);
}

TimeSeries parse_nmea_log(const std::string& log_text, const std::string& path, NmeaLogReport* report, double rate_hz) {
  Reading R;
  R.path = path;
  const std::vector<Event> events = read_events(log_text, R);
  const Scan S = scan(events, R);
  bool prefixed = false;
  const std::vector<long double> t = row_times(S, events, R, &prefixed);
  TimeSeries ts = assemble(S, events, t, prefixed, R);
  NmeaLogReport& rep = R.rep;
  std::vector<double> dt;
  for (size_t i = 1; i < ts.t_s.size(); ++i) dt.push_back(ts.t_s[i] - ts.t_s[i - 1]);
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t i = 0; i < dt.size(); ++i)
    if (dt[i] > 5 * median) rep.gaps.push_back({ts.t_s[i], ts.t_s[i + 1]});
  if (rate_hz > 0) {
    TimeSeries u;
    u.source = ts.source;
    const double T = ts.t_s.back();
    const double n = T * rate_hz + 1;
    if (n > std::max(100.0 * ts.size(), 1e6))
      throw std::runtime_error("NMEA log " + path + ": " + std::to_string(ts.size()) + " rows over " + std::to_string(T) +
                               " s would be " + std::to_string(n) + " rows at " + std::to_string(rate_hz) +
                               " Hz (a jump in the log's time? see its gaps)");
    size_t cur = 0;
    std::vector<size_t> cursors(4, 0);
    for (double tq = 0; tq <= T + 1e-9; tq = (u.t_s.size()) / rate_hz) {
      u.t_s.push_back(tq);
      u.heading_deg.push_back(interp(ts.t_s, ts.heading_deg, tq, &cur));
      if (ts.has_yaw_rate()) u.yaw_rate_degps.push_back(interp(ts.t_s, ts.yaw_rate_degps, tq, &cursors[1]));
      if (ts.has_rudder()) u.rudder_deg.push_back(interp(ts.t_s, ts.rudder_deg, tq, &cursors[2]));
      if (ts.has_speed()) u.speed_mps.push_back(interp(ts.t_s, ts.speed_mps, tq, &cursors[3]));
    }
    ts = std::move(u);
    if (ts.size() < 2)
      throw std::runtime_error("NMEA log " + path + ": " + std::to_string(T) + " s of headings is less than one interval at " +
                               std::to_string(rate_hz) + " Hz");
  }
  rep.rows = static_cast<long>(ts.size());
  if (report) *report = rep;
  return ts;
}

void write_nmea_log(const TimeSeries& ts, const std::string& path, const NmeaLogOptions& o) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write NMEA log " + path + ": " + std::strerror(errno));
  double next = ts.t_s.empty() ? 0 : ts.t_s.front();
  const double step = 1.0 / o.rate_hz;
  for (size_t i = 0; i < ts.size(); ++i) {
    if (ts.t_s[i] + 1e-9 < next) continue;
    next += step;
    while (next <= ts.t_s[i] + 1e-9) next += step;
    const double h = ts.heading_deg[i];
    out << nmea_zda(o.time_talker, o.start_utc_s + ts.t_s[i]) << "\r\n" << nmea_hdt(o.heading_talker, h) << "\r\n";
    if (ts.has_yaw_rate()) out << nmea_rot(o.heading_talker, ts.yaw_rate_degps[i] * 60) << "\r\n";
    if (ts.has_rudder()) out << nmea_rsa(o.rudder_talker, ts.rudder_deg[i]) << "\r\n";
    if (ts.has_speed()) out << nmea_vhw(o.speed_talker, h, ts.speed_mps[i] / kKnotMps) << "\r\n";
  }
  if (!out) throw std::runtime_error("cannot write NMEA log " + path);
}

}  // namespace nomoto
