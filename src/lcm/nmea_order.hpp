#pragma once
// A heading control system's order decoded from one NMEA sentence's text
// (private to src/lcm/): pure, no socket, no state; the bridge's command
// input (nmea_command.hpp) decides what an order may do.
//
//  - ROR: the starboard (or single) rudder order [deg, negative to port],
//    status A, within the gear's travel;
//  - HTC (IEC 61162-1 heading/track control command), its fields:
//      1 override, 2 commanded rudder angle, 3 its direction, 4 steering
//      mode, 5 turn mode, 6 commanded rudder limit [deg], 7 commanded
//      off-heading limit [deg], 8 commanded radius of turn [nmi], 9
//      commanded rate of turn [deg/min], 10 heading to steer [deg], 11
//      off-track limit [nmi], 12 commanded track [deg], 13 heading reference;
//    steering mode H or S (the heading to steer, field 10) or T (the
//    commanded track, field 12, which a Nomoto ship without drift steers as
//    a heading), reference true; the limits of fields 6, 7 and 9 where given.
//
// Every number is strict: an optional sign, digits, an optional point and
// digits, nothing else (no blank, no hex, no exponent, no inf or nan): a
// field that is not is refused, never read in part.
#include <cmath>
#include <string>

namespace nomoto::lcm_node {

/// True with *v set when `field` is a plain decimal number: [+-]D[.D] with
/// at least one digit, at most 16 characters.
bool strict_decimal(const std::string& field, double* v);

enum class OrderRefusal {
  kNone,         ///< an order
  kNotAnOrder,   ///< a valid sentence of another type (counted, not refused)
  kBadSentence,  ///< checksum, address, length (parse_nmea)
  kBadNumber,    ///< a field that is not a plain decimal number
  kEmptyField,   ///< a field the order needs is empty, or a status not A
  kOutOfRange,   ///< a value beyond its limit, a mode or reference not taken
};

struct DecodedOrder {
  OrderRefusal refusal = OrderRefusal::kNotAnOrder;
  std::string why;          ///< what was refused, naming the field
  std::string talker, type;  ///< "AG", "ROR" / "HTC"
  double rudder_deg = NAN;  ///< ROR
  double heading_deg = NAN; ///< HTC: the heading to steer (H, S) or the track (T), [0, 360]
  char mode = 0;            ///< HTC: H, S or T
  // HTC's limits, NaN where the sentence leaves them empty
  double rudder_limit_deg = NAN;   ///< field 6, [0, 90]
  double off_heading_deg = NAN;    ///< field 7, (0, 180]
  double rate_of_turn_dpm = NAN;   ///< field 9, (0, 3600] deg/min
  bool ok() const { return refusal == OrderRefusal::kNone; }
};

/// The order in `text` (one sentence, no logger prefix); ROR beyond
/// `max_rudder_deg` is out of range.
DecodedOrder decode_order(const std::string& text, double max_rudder_deg);

/// The heading `from` turned towards `to` by at most `max_step_deg` the
/// short way round, in [0, 360) [deg]; `to` itself once within the step.
double heading_toward(double from_deg, double to_deg, double max_step_deg);

}  // namespace nomoto::lcm_node
