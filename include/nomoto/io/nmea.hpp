#pragma once
/// NMEA 0183 (IEC 61162-1): sentences written and read, and sea-trial logs
/// of them turned into recordings.
///
/// A sentence is `$TTSSS,f1,f2,...*HH` with a two-letter talker (HE gyro,
/// AG autopilot, VW speed log, GP/GN GNSS, ...), a three-letter type, the
/// fields, and the XOR of every character between `$` and `*` in two hex
/// digits; at most 82 characters with its CR LF.
///
/// What a log reader takes (the rest is counted as other sentences):
///  - heading: HDT (true), THS (true, with its mode; V = invalid is
///    rejected), HDG (magnetic sensor heading with its deviation and
///    variation, east positive: true = sensor + deviation + variation); the
///    first of HDT, THS, HDG that the log holds makes the rows;
///  - yaw rate: ROT [deg/min, negative to port], status A;
///  - rudder: RSA's starboard (or single) rudder [deg, negative to port],
///    status A;
///  - speed through the water: VHW [knots], else over the ground: VTG, RMC;
///  - time: a logger's prefix before the `$` (ISO 8601 such as
///    2026-12-17T10:00:00.125Z, with a space for the T or no zone, or epoch
///    seconds such as 1765965600.125, then a blank, a comma, a tab or a
///    colon), else the UTC of ZDA or RMC (rows between two time sentences
///    spread evenly between them).

#include <cstdint>
#include <string>
#include <vector>

#include "nomoto/model/time_series.hpp"

namespace nomoto {

/// A knot [m/s]: speeds in the sentences are in knots.
constexpr double kKnotMps = 1852.0 / 3600.0;

/// The checksum of the characters between `$` (or `!`) and `*`.
uint8_t nmea_checksum(const std::string& body);
/// `$` + body + `*HH` (no CR LF). `body` is "TTSSS,f1,f2,...".
std::string nmea_sentence(const std::string& body);

/// A time as a logger writes it before a sentence: ISO 8601 (the T or a
/// blank between date and time; Z, +hh:mm or none for UTC) or epoch seconds
/// [s since 1970-01-01T00:00:00Z]. False when it is neither.
bool parse_utc(const std::string& text, double* utc_s);

struct NmeaSentence {
  std::string talker;               ///< "HE"
  std::string type;                 ///< "HDT"
  std::vector<std::string> fields;  ///< after the address, before the checksum
};
/// Parses one sentence (no prefix; trailing CR LF and blanks allowed).
/// False with `error` set for a missing `$`, a bad or missing checksum, a
/// malformed address or a sentence longer than 82 characters.
bool parse_nmea(const std::string& line, NmeaSentence* out, std::string* error);

// The sentences nomoto writes: values in the units of the sentence, printed
// with the decimals given (the rudder and heading to 0.01 deg, the rate of
// turn to 0.01 deg/min, speeds to 0.01 kn).
std::string nmea_hdt(const std::string& talker, double heading_deg);
std::string nmea_ths(const std::string& talker, double heading_deg, char mode);  ///< mode A E M S V
std::string nmea_rot(const std::string& talker, double rate_deg_per_min);
std::string nmea_rsa(const std::string& talker, double rudder_deg);
std::string nmea_vhw(const std::string& talker, double heading_deg, double speed_kn);
/// ZDA from seconds since the Unix epoch (UTC), local zone 00:00.
std::string nmea_zda(const std::string& talker, double utc_s);
std::string nmea_rmc(const std::string& talker, double utc_s, double lat_deg, double lon_deg, double sog_kn,
                     double cog_deg);
std::string nmea_gga(const std::string& talker, double utc_s, double lat_deg, double lon_deg);
std::string nmea_vtg(const std::string& talker, double cog_deg, double sog_kn);
/// ALR (set alarm state): the UTC of the change, the alarm's number
/// (0-999), its condition (A: in force, V: not), unacknowledged (V), its
/// text (no comma, no `*`).
std::string nmea_alr(const std::string& talker, double utc_s, int number, bool active, const std::string& text);

/// What reading a log found.
struct NmeaLogReport {
  long lines = 0, sentences = 0, rows = 0;
  long bad_checksum = 0, unparseable = 0, other = 0, invalid = 0;  ///< invalid: a status V or an empty field
  long uncovered = 0;  ///< heading rows outside the span of another sensor's samples (left out)
  std::vector<std::string> first_errors;  ///< "LOG line 12: bad checksum ..." (the first few)
  std::string heading_from, yaw_rate_from, rudder_from, speed_from, time_from;  ///< "" where none
  /// The heading is the first heading talker's; another talker's heading
  /// sentences (a second gyro) are counted here and said, never merged.
  std::string heading_talker, other_heading_talker;
  long other_heading = 0, other_heading_line = 0;
  double start_utc_s = 0;  ///< of the first row (when the log gives a date), else the first prefix time
  struct Gap {
    double t0_s, t1_s;
  };
  std::vector<Gap> gaps;  ///< intervals longer than 5 x the median between heading rows
  std::string summary() const;
};

/// A sea-trial log of NMEA lines as a recording: one row per heading
/// sentence, each with the yaw rate, rudder and speed interpolated between
/// their own sentences (a sentence without a prefix takes the time of the
/// heading row at or before it: one tick's sentences share its time); rows
/// outside the span of a sensor's samples are left out; t from the first row. Headings unwrapped as the
/// CSV reader does. `rate_hz` > 0 resamples every column to that uniform
/// rate (linear interpolation). Throws std::runtime_error naming the file
/// when it cannot be read or holds no heading sentence with a time, and
/// naming the line where the logger's time or the ZDA/RMC time goes back or
/// the heading jumps faster than a ship turns (>= 45 deg at > 30 deg/s: a
/// second gyro under the same talker, a 180 deg flip). A second heading
/// talker's sentences are not merged: the first talker's are read, the
/// others counted in the report (other_heading) and said in its summary.
TimeSeries read_nmea_log(const std::string& path, NmeaLogReport* report = nullptr, double rate_hz = 0);
/// The same on a log held in memory; `source` names it in errors.
TimeSeries parse_nmea_log(const std::string& text, const std::string& source, NmeaLogReport* report = nullptr,
                          double rate_hz = 0);
/// True when the first non-blank line of the file is an NMEA sentence,
/// with or without a logger's prefix.
bool is_nmea_log(const std::string& path);

struct NmeaLogOptions {
  double rate_hz = 10;          ///< sentences per second of each type
  double start_utc_s = 1798761600;  ///< 2027-01-01T00:00:00Z: the run's t = 0
  std::string heading_talker = "HE", rudder_talker = "AG", speed_talker = "VW", time_talker = "GP";
};
/// A recording as an NMEA log: per sample at the rate, ZDA, HDT, ROT, RSA
/// and VHW (those whose column the recording has). Throws
/// std::runtime_error naming the file it cannot write.
void write_nmea_log(const TimeSeries& ts, const std::string& path, const NmeaLogOptions& options = {});

}  // namespace nomoto
