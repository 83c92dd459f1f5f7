// NMEA 0183 sentences: checksums, the parser, the writers, logger times
// (nomoto/io/nmea.hpp; the logs are nmea_log.cpp).
#include "nomoto/io/nmea.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "nmea_detail.hpp"
#include "nomoto/core/format.hpp"

namespace nomoto {
namespace {

using nmea_detail::fixed;

double wrap360(double deg) {
  double h = std::fmod(deg, 360.0);
  if (h < 0) h += 360.0;
  if (h >= 360.0 - 0.5e-2) h = 0;  // (printed to 0.01: 359.996 is 0.00)
  return h;
}

// Howard Hinnant's civil-from-days and days-from-civil (proleptic Gregorian)
int64_t days_from_civil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}
void civil_from_days(int64_t z, int* y, unsigned* m, unsigned* d) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  *d = doy - (153 * mp + 2) / 5 + 1;
  *m = mp < 10 ? mp + 3 : mp - 9;
  *y = static_cast<int>(static_cast<int64_t>(yoe) + era * 400 + (*m <= 2));
}

struct Utc {
  int year;
  unsigned month, day, hour, minute;
  double second;
};
Utc utc_of(double t) {
  const double days = std::floor(t / 86400.0);
  Utc u{};
  civil_from_days(static_cast<int64_t>(days), &u.year, &u.month, &u.day);
  double s = t - days * 86400.0;
  u.hour = static_cast<unsigned>(s / 3600), s -= u.hour * 3600.0;
  u.minute = static_cast<unsigned>(s / 60), s -= u.minute * 60.0;
  u.second = s;
  return u;
}
/// hhmmss.ss, rounded without printing 60.00 seconds.
std::string hhmmss(double t) {
  t = std::round(t * 100) / 100;
  const Utc u = utc_of(t);
  char b[32];
  std::snprintf(b, sizeof b, "%02u%02u%05.2f", u.hour, u.minute, std::min(u.second, 59.99));
  return b;
}
std::string latlon(double deg, bool lat) {
  const double a = std::abs(deg);
  const int whole = static_cast<int>(a);
  const double minutes = (a - whole) * 60;
  char b[32];
  std::snprintf(b, sizeof b, lat ? "%02d%07.4f,%c" : "%03d%07.4f,%c", whole, minutes,
                lat ? (deg >= 0 ? 'N' : 'S') : (deg >= 0 ? 'E' : 'W'));
  return b;
}

bool to_number(const std::string& f, double* v) {
  // a field is a decimal number, nothing around it (no hex, no blanks: the one parser, core/format)
  return !f.empty() && f.find_first_of(" \t") == std::string::npos && parse_decimal(f, v);
}

/// hhmmss(.ss) as seconds of the day; false if malformed.
bool time_of_day(const std::string& f, double* s) {
  if (f.size() < 6) return false;
  double hh, mm, ss;
  if (!to_number(f.substr(0, 2), &hh) || !to_number(f.substr(2, 2), &mm) || !to_number(f.substr(4), &ss)) return false;
  if (hh > 23 || mm > 59 || ss >= 61) return false;
  *s = hh * 3600 + mm * 60 + ss;
  return true;
}

/// A logger's prefix: epoch seconds, or ISO 8601 date and time (T or a
/// blank between; an optional Z or +hh:mm / -hh:mm).
bool prefix_time(std::string p, long double* t) {
  while (!p.empty() && std::strchr(" \t,:;[]", p.back())) p.pop_back();
  while (!p.empty() && std::strchr(" \t[", p.front())) p.erase(0, 1);
  if (p.empty()) return false;
  if (p.find('-') == std::string::npos || p.find_first_not_of("0123456789.") == std::string::npos) {
    // (epoch seconds: the whole and the fraction apart, as a double holds 1.8e9 s only to 2e-7 s)
    const auto dot = p.find('.');
    double whole = 0, frac = 0;
    if (!to_number(p.substr(0, dot), &whole) || (dot != std::string::npos && dot + 1 < p.size() && !to_number("0" + p.substr(dot), &frac)))
      return false;
    if (!(whole >= 0 && whole <= 1e10)) return false;  // (1970 to 2286)
    *t = static_cast<long double>(whole) + frac;
    return true;
  }
  int Y, M, D, h, m;
  double s;
  char sep;
  int used = 0;
  if (std::sscanf(p.c_str(), "%4d-%2d-%2d%c%2d:%2d:%lf%n", &Y, &M, &D, &sep, &h, &m, &s, &used) < 7) return false;
  if (sep != 'T' && sep != ' ') return false;
  if (M < 1 || M > 12 || D < 1 || D > 31 || h > 23 || m > 59 || s < 0 || s >= 61) return false;
  double zone = 0;
  std::string rest = p.substr(static_cast<size_t>(used));
  if (!rest.empty() && rest != "Z") {
    int zh = 0, zm = 0;
    if (std::sscanf(rest.c_str() + 1, "%2d:%2d", &zh, &zm) < 1 || (rest[0] != '+' && rest[0] != '-')) return false;
    zone = (rest[0] == '-' ? -1 : 1) * (zh * 3600.0 + zm * 60.0);
  }
  *t = static_cast<long double>(days_from_civil(Y, static_cast<unsigned>(M), static_cast<unsigned>(D)) * 86400 + h * 3600 + m * 60) + s - zone;
  return true;
}

/// One sentence of a log, with where it was.
}  // namespace

namespace nmea_detail {
std::string fixed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}
bool to_number(const std::string& f, double* v) { return nomoto::to_number(f, v); }
bool time_of_day(const std::string& f, double* s) { return nomoto::time_of_day(f, s); }
int64_t days_from_civil(int64_t y, unsigned m, unsigned d) { return nomoto::days_from_civil(y, m, d); }
bool prefix_time(std::string p, long double* t) { return nomoto::prefix_time(std::move(p), t); }
// A heading that follows the last by more than any ship turns (>= 45 deg at > 30 deg/s: a second gyro
// interleaved, a 180 deg flip) is refused, naming the line; a ship's turn (a few deg/s) passes.
void check_turn(double from_deg, double to_deg, double dt_s, long line, const std::string& path) {
  const double d = std::remainder(to_deg - from_deg, 360.0);
  if (std::abs(d) >= 45 && std::abs(d) > 30 * dt_s)
    throw std::runtime_error(path + " line " + std::to_string(line) + ": the heading jumps " + fixed(d, 1) + " deg in " +
                             fixed(dt_s, 3) + " s (from " + fixed(from_deg, 1) + " to " + fixed(to_deg, 1) +
                             " deg): faster than any ship turns; a second heading source or a sensor's fault, not read");
}
}  // namespace nmea_detail

bool parse_utc(const std::string& text, double* utc_s) {
  long double t = 0;
  if (!prefix_time(text, &t)) return false;
  *utc_s = static_cast<double>(t);
  return true;
}

uint8_t nmea_checksum(const std::string& body) {
  uint8_t c = 0;
  for (char ch : body) c ^= static_cast<uint8_t>(ch);
  return c;
}

std::string nmea_sentence(const std::string& body) {
  char b[8];
  std::snprintf(b, sizeof b, "*%02X", nmea_checksum(body));
  return "$" + body + b;
}

bool parse_nmea(const std::string& raw, NmeaSentence* out, std::string* error) {
  std::string line = raw;
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' ' || line.back() == '\t'))
    line.pop_back();
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (line.empty() || (line[0] != '$' && line[0] != '!')) return fail("not a sentence (no leading $)");
  if (line.size() + 2 > 82) return fail("longer than 82 characters");
  const auto star = line.rfind('*');
  if (star == std::string::npos) return fail("no checksum (*HH)");
  if (line.size() != star + 3 || !std::isxdigit(static_cast<unsigned char>(line[star + 1])) ||
      !std::isxdigit(static_cast<unsigned char>(line[star + 2])))
    return fail("malformed checksum '" + line.substr(star) + "'");
  const std::string body = line.substr(1, star - 1);
  const unsigned want = static_cast<unsigned>(std::strtoul(line.substr(star + 1, 2).c_str(), nullptr, 16));
  if (nmea_checksum(body) != want) {
    char b[64];
    std::snprintf(b, sizeof b, "bad checksum (*%02X given, %02X computed)", want, nmea_checksum(body));
    return fail(b);
  }
  for (char ch : body)
    if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e || ch == '$' || ch == '!')
      return fail("a reserved or non-printable character in the sentence");
  const auto comma = body.find(',');
  const std::string address = body.substr(0, comma);
  if (address.size() != 5 || !std::all_of(address.begin(), address.end(), [](char c) { return std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)); }))
    return fail("malformed address '" + address + "' (a talker and a type: HEHDT)");
  NmeaSentence s;
  s.talker = address.substr(0, 2);
  s.type = address.substr(2);
  if (comma != std::string::npos) {
    size_t a = comma + 1;
    while (true) {
      const size_t b = body.find(',', a);
      s.fields.push_back(body.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
  }
  *out = std::move(s);
  return true;
}

std::string nmea_hdt(const std::string& talker, double h) { return nmea_sentence(talker + "HDT," + fixed(wrap360(h), 2) + ",T"); }
std::string nmea_ths(const std::string& talker, double h, char mode) {
  return nmea_sentence(talker + "THS," + fixed(wrap360(h), 2) + "," + std::string(1, mode));
}
std::string nmea_rot(const std::string& talker, double r) { return nmea_sentence(talker + "ROT," + fixed(r, 2) + ",A"); }
std::string nmea_rsa(const std::string& talker, double d) { return nmea_sentence(talker + "RSA," + fixed(d, 2) + ",A,,V"); }
std::string nmea_vhw(const std::string& talker, double h, double kn) {
  return nmea_sentence(talker + "VHW," + fixed(wrap360(h), 2) + ",T,,M," + fixed(kn, 2) + ",N," + fixed(kn * 1.852, 2) + ",K");
}
std::string nmea_zda(const std::string& talker, double t) {
  const Utc u = utc_of(std::round(t * 100) / 100);
  char b[64];
  std::snprintf(b, sizeof b, ",%02u,%02u,%04d,00,00", u.day, u.month, u.year);
  return nmea_sentence(talker + "ZDA," + hhmmss(t) + b);
}
std::string nmea_rmc(const std::string& talker, double t, double lat, double lon, double sog, double cog) {
  const Utc u = utc_of(std::round(t * 100) / 100);
  char date[16];
  std::snprintf(date, sizeof date, "%02u%02u%02d", u.day, u.month, u.year % 100);
  return nmea_sentence(talker + "RMC," + hhmmss(t) + ",A," + latlon(lat, true) + "," + latlon(lon, false) + "," +
                       fixed(sog, 2) + "," + fixed(wrap360(cog), 2) + "," + date + ",,,S");
}
std::string nmea_gga(const std::string& talker, double t, double lat, double lon) {
  return nmea_sentence(talker + "GGA," + hhmmss(t) + "," + latlon(lat, true) + "," + latlon(lon, false) +
                       ",8,12,0.8,0.0,M,0.0,M,,");
}
std::string nmea_alr(const std::string& talker, double t, int number, bool active, const std::string& text) {
  char b[32];
  std::snprintf(b, sizeof b, ",%03d,%c,V,", number, active ? 'A' : 'V');
  return nmea_sentence(talker + "ALR," + hhmmss(t) + b + text);
}
std::string nmea_vtg(const std::string& talker, double cog, double sog) {
  return nmea_sentence(talker + "VTG," + fixed(wrap360(cog), 2) + ",T,,M," + fixed(sog, 2) + ",N," + fixed(sog * 1.852, 2) + ",K,S");
}

}  // namespace nomoto
