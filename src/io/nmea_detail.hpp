#pragma once
// NMEA 0183 helpers shared by the sentence code (nmea.cpp) and the log code
// (nmea_log.cpp); private to src/io.
#include <cstdint>
#include <string>

namespace nomoto::nmea_detail {

/// `v` with `decimals` digits after the point, as the sentences print numbers.
std::string fixed(double v, int decimals);
/// A whole field as a finite number; false for an empty or partial one.
bool to_number(const std::string& f, double* v);
/// hhmmss(.ss) as seconds of the day.
bool time_of_day(const std::string& f, double* s);
/// Days since 1970-01-01 of a proleptic Gregorian date.
int64_t days_from_civil(int64_t y, unsigned m, unsigned d);
/// A logger's prefix (nmea.hpp, parse_utc) in a long double: the epoch's
/// 1.8e9 s to 1e-10 s.
bool prefix_time(std::string p, long double* t);
/// Throws, naming `path` and `line`, when a heading follows the last one
/// (dt_s before) by more than any ship turns: >= 45 deg at > 30 deg/s (a
/// second gyro interleaved, a 180 deg flip); a ship's own turn passes.
void check_turn(double from_deg, double to_deg, double dt_s, long line, const std::string& path);

}  // namespace nomoto::nmea_detail
