#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "nomoto/io/csv.hpp"
#include "nomoto/model/suggest.hpp"

#include <cerrno>
#include <cstring>

namespace nomoto {
namespace {
/// Text quoted from a file in an error message, cut to a readable length.
std::string excerpt(const std::string& text, size_t max = 120) {
  if (text.size() <= max) return text;
  return text.substr(0, max) + "... (" + std::to_string(text.size()) + " characters)";
}

/// "%.6f" of v as printf prints it, for |v| < 2^33 (null beyond: the caller
/// uses std::to_chars): the binary value times 10^6, rounded to the nearest
/// integer, ties to even, in exact integer arithmetic. |v| = m 2^-s with m
/// the 53-bit significand; m 10^6 fits in 128 bits. A tenth of to_chars's
/// instructions (the CSV was a fifth of a PID hour's run).
__extension__ typedef unsigned __int128 u128;  // (GCC's and Clang's; __extension__: -Wpedantic allows it)
char* fixed6(char* p, double v) {
  const double a = std::abs(v);
  if (!(a < 8589934592.0)) return nullptr;
  if (std::signbit(v)) *p++ = '-';  // (printf's "-0.000000" for -0 and for what rounds to it)
  uint64_t q = 0;
  if (a > 0.0) {
    uint64_t bits = 0;
    std::memcpy(&bits, &a, sizeof bits);
    const int biased = static_cast<int>(bits >> 52);  // (the sign bit is 0)
    uint64_t m = bits & ((uint64_t{1} << 52) - 1);   // a = m 2^-s, exactly
    if (biased > 0) m |= uint64_t{1} << 52;
    const int s = 1075 - std::max(biased, 1);  // >= 20 below 2^33
    const u128 x = static_cast<u128>(m) * 1000000u;  // < 2^73
    if (s < 100) {
      q = static_cast<uint64_t>(x >> s);
      const u128 rem = x & ((static_cast<u128>(1) << s) - 1), half = static_cast<u128>(1) << (s - 1);
      if (rem > half || (rem == half && (q & 1))) ++q;
    }
  }
  const uint64_t whole = q / 1000000u;
  uint32_t frac = static_cast<uint32_t>(q % 1000000u);
  p = std::to_chars(p, p + 24, whole).ptr;
  *p++ = '.';
  for (int i = 5; i >= 0; --i, frac /= 10) p[i] = static_cast<char>('0' + frac % 10);
  return p + 6;
}
}  // namespace

std::string to_csv(const TimeSeries& ts) {
  struct Col {
    const char* name;
    const std::vector<double>* v;
  };
  std::vector<Col> cols = {{"t_s", &ts.t_s}};
  if (ts.has_rudder_cmd()) cols.push_back({"rudder_cmd_deg", &ts.rudder_cmd_deg});
  if (ts.has_rudder()) cols.push_back({"rudder_deg", &ts.rudder_deg});
  cols.push_back({"heading_deg", &ts.heading_deg});
  if (ts.has_yaw_rate()) cols.push_back({"yaw_rate_degps", &ts.yaw_rate_degps});
  if (ts.has_speed()) cols.push_back({"speed_mps", &ts.speed_mps});
  if (ts.has_disturbance()) {  // the total ahead of its parts
    cols.push_back({"disturbance_deg", &ts.disturbance_deg});
    cols.push_back({"disturbance_wave_deg", &ts.disturbance_wave_deg});
    cols.push_back({"disturbance_wind_deg", &ts.disturbance_wind_deg});
  }
  std::string out;
  for (size_t c = 0; c < cols.size(); ++c) {
    out += cols[c].name;
    out += c + 1 < cols.size() ? ',' : '\n';
  }
  // printf's "%.6f" digits: fixed6, else std::to_chars (both exact, rounded
  // to nearest, ties to even), written in place: a cell is at most 400
  // characters (%.6f of the largest double: 309 digits and 7 more, a comma)
  constexpr size_t kCell = 400;
  size_t at = out.size();
  out.resize(at + ts.size() * cols.size() * 16 + kCell);
  for (size_t i = 0; i < ts.size(); ++i) {
    for (size_t c = 0; c < cols.size(); ++c) {
      if (out.size() - at < kCell) out.resize(2 * out.size());
      char* p = out.data() + at;
      const double v = (*cols[c].v)[i];
      if (v == v) {  // a lost command (NaN) is an empty cell, never a number
        char* end = fixed6(p, v);
        p = end ? end : std::to_chars(p, p + kCell, v, std::chars_format::fixed, 6).ptr;
      }
      *p++ = c + 1 < cols.size() ? ',' : '\n';
      at = static_cast<size_t>(p - out.data());
    }
  }
  out.resize(at);
  return out;
}

void write_csv(const TimeSeries& ts, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write CSV file " + path);
  out << to_csv(ts);
  if (!out) throw std::runtime_error("error writing CSV file " + path);
}

namespace {

/// The header's column names, trimmed.
std::vector<std::string> header_names(const std::string& line, char sep) {
  std::vector<std::string> names;
  std::stringstream hs(line);
  std::string n;
  while (std::getline(hs, n, sep)) {
    while (!n.empty() && std::isspace(static_cast<unsigned char>(n.front()))) n.erase(0, 1);
    while (!n.empty() && std::isspace(static_cast<unsigned char>(n.back()))) n.pop_back();
    names.push_back(n);
  }
  return names;
}

/// The cells between separators (a trailing one ends with an empty cell;
/// "a,b," under a header of two columns is "a,b").
std::vector<std::string> row_cells(const std::string& line, size_t columns, char sep) {
  std::vector<std::string> cells;
  for (size_t from = 0;;) {
    const size_t comma = line.find(sep, from);
    cells.push_back(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  if (cells.size() == columns + 1 && cells.back().empty()) cells.pop_back();
  return cells;
}

/// The header's separator: a comma, or a semicolon or tab where the header
/// has those and no comma (a spreadsheet's export in a locale whose decimal
/// mark is the comma).
char separator_of(const std::string& header) {
  const auto n = [&](char c) { return std::count(header.begin(), header.end(), c); };
  if (n(',') == 0 && n(';') > 0) return ';';
  if (n(',') == 0 && n('\t') > 0) return '\t';
  return ',';
}

/// Where each header column goes (null: not read); a column that is not read
/// is noted, with the known name it is a near miss of. Throws for a column
/// named twice.
std::vector<std::vector<double>*> column_targets(const std::vector<std::string>& names,
                                                 const std::map<std::string, std::vector<double>*>& known,
                                                 const std::string& source, size_t lineno,
                                                 std::vector<std::string>* notes) {
  std::vector<std::vector<double>*> target(names.size(), nullptr);
  for (size_t i = 0; i < names.size(); ++i) {
    auto it = known.find(names[i]);
    if (it == known.end()) {
      // not read; a near miss of a known name (not in the header) is said with it
      std::vector<std::string> absent;
      for (const auto& [k, v] : known)
        if (std::find(names.begin(), names.end(), k) == names.end()) absent.push_back(k);
      const std::string best = closest_name(names[i], absent);
      if (!best.empty())
        notes->push_back("column " + excerpt(names[i], 40) + " is not read: did you mean " + best + "?");
      else if (!names[i].empty())
        notes->push_back("column " + excerpt(names[i], 40) + " is not read (not a column nomoto knows)");
      continue;
    }
    for (size_t j = 0; j < i; ++j)
      if (names[j] == names[i])
        throw std::runtime_error(source + " line " + std::to_string(lineno) + ": column " + excerpt(names[i], 40) +
                                 " appears twice");
    target[i] = it->second;
  }
  return target;
}

std::string format_limit(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// The largest magnitude a cell of a column can have on a ship, with the
/// unit's name: generous (a heading of many thousand degrees is a long
/// turning run, valid), yet a cell beyond it is no measurement (1e308 once
/// crashed diagnose's residual finder, and fit wrote "RMS nan").
struct Limit {
  double max;
  const char* why;
};
Limit physical_limit(const std::string& column) {
  if (column == "t_s") return {1e10, "s (over 300 years)"};
  if (column == "heading_deg") return {1e7, "deg (over 27,000 turns)"};
  if (column == "rudder_deg" || column == "rudder_cmd_deg") return {180, "deg (a rudder turns less than half a turn)"};
  if (column == "yaw_rate_degps") return {360, "deg/s (a turn a second)"};
  if (column == "speed_mps") return {300, "m/s (no ship is that fast)"};
  return {1e4, "deg (an equivalent rudder angle)"};  // the disturbance columns
}

}  // namespace

TimeSeries parse_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  size_t lineno = 0;
  // header (skip blank lines and # comments)
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] != '#') break;
  }
  if (line.empty() || line[0] == '#') throw std::runtime_error(source + ": empty CSV (no header row)");
  const char sep = separator_of(line);
  const std::vector<std::string> names = header_names(line, sep);
  TimeSeries ts;
  ts.source = source;
  if (sep != ',') ts.notes.push_back(std::string("separator ") + (sep == ';' ? "';'" : "tab") + " (the header has no comma)");
  std::map<std::string, std::vector<double>*> known = {
      {"t_s", &ts.t_s},           {"rudder_cmd_deg", &ts.rudder_cmd_deg},
      {"rudder_deg", &ts.rudder_deg}, {"heading_deg", &ts.heading_deg},
      {"yaw_rate_degps", &ts.yaw_rate_degps}, {"speed_mps", &ts.speed_mps},
      {"disturbance_deg", &ts.disturbance_deg}, {"disturbance_wave_deg", &ts.disturbance_wave_deg},
      {"disturbance_wind_deg", &ts.disturbance_wind_deg}};
  const std::vector<std::vector<double>*> target = column_targets(names, known, source, lineno, &ts.notes);
  for (const char* req : {"t_s", "heading_deg"}) {
    bool found = false;
    for (const auto& n : names) found = found || n == req;
    if (!found) {
      std::string near;
      for (const auto& n : names)
        if (!closest_name(n, {req}).empty()) near = "; " + excerpt(n, 40) + " is a near miss of it";
      throw std::runtime_error(source + ": missing required column " + std::string(req) + near +
                               " (header: " + excerpt(line) + ")");
    }
  }
  const bool has_rudder = std::find(names.begin(), names.end(), "rudder_deg") != names.end();
  const bool has_cmd = std::find(names.begin(), names.end(), "rudder_cmd_deg") != names.end();
  if (!has_rudder && has_cmd)
    ts.notes.push_back("no rudder_deg column: the commanded rudder rudder_cmd_deg drives the models (the gear between "
                       "command and rudder is then theirs to explain)");
  bool decimal_comma = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells = row_cells(line, names.size(), sep);
    if (sep != ',')  // a decimal comma where the separator is not one
      for (auto& cell : cells)
        if (std::count(cell.begin(), cell.end(), ',') == 1 && cell.find('.') == std::string::npos) {
          cell[cell.find(',')] = '.';
          decimal_comma = true;
        }
    size_t c = 0;
    std::vector<double> row(names.size(), NAN);
    for (const std::string& cell : cells) {
      if (c >= names.size())
        throw std::runtime_error(source + " line " + std::to_string(lineno) + ": more cells than the " +
                                 std::to_string(names.size()) + " header columns");
      if (target[c] == &ts.rudder_cmd_deg && cell.find_first_not_of(" \t") == std::string::npos) {
        // a tick whose command the recording lost (convert leaves it empty)
        if (!has_rudder)
          throw std::runtime_error(source + " line " + std::to_string(lineno) +
                                   ", column rudder_cmd_deg: empty, and there is no rudder_deg column to drive a model");
        ++c;
        continue;
      }
      if (target[c]) {
        char* end = nullptr;
        const double v = std::strtod(cell.c_str(), &end);
        while (end && *end && std::isspace(static_cast<unsigned char>(*end))) ++end;
        if (cell.empty() || end == cell.c_str() || *end != '\0' || !std::isfinite(v)) {
          throw std::runtime_error(source + " line " + std::to_string(lineno) + ", column " + names[c] +
                                   ": '" + excerpt(cell, 40) + "' is not a finite number");
        }
        if (const Limit lim = physical_limit(names[c]); std::abs(v) > lim.max)
          throw std::runtime_error(source + " line " + std::to_string(lineno) + ", column " + names[c] + ": '" +
                                   excerpt(cell, 40) + "' is outside the physics: |value| <= " +
                                   format_limit(lim.max) + " " + lim.why);
        row[c] = v;
      }
      ++c;
    }
    if (c != names.size())
      throw std::runtime_error(source + " line " + std::to_string(lineno) + ": " + std::to_string(c) +
                               " cells, the header has " + std::to_string(names.size()));
    for (size_t i = 0; i < names.size(); ++i)
      if (target[i] == &ts.speed_mps && row[i] < 0)
        throw std::runtime_error(source + " line " + std::to_string(lineno) + ", column speed_mps: " +
                                 std::to_string(row[i]) + " m/s is negative (a speed is >= 0)");
    for (size_t i = 0; i < names.size(); ++i)
      if (target[i]) target[i]->push_back(row[i]);
    const size_t n = ts.t_s.size();
    if (n >= 2 && !(ts.t_s[n - 1] > ts.t_s[n - 2]))
      throw std::runtime_error(source + " line " + std::to_string(lineno) + ", column t_s: time " +
                               std::to_string(ts.t_s[n - 1]) + " does not increase");
  }
  if (ts.t_s.empty()) throw std::runtime_error(source + ": no data rows");
  if (decimal_comma) ts.notes.push_back("decimal comma in the numbers (read as a point)");
  return ts;
}

TimeSeries read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_csv(ss.str(), path);
}

}  // namespace nomoto
