// ROR and HTC decoded (nmea_order.hpp).
#include "nmea_order.hpp"

#include <cstdlib>

#include "nomoto/core/format.hpp"
#include "nomoto/io/nmea.hpp"

namespace nomoto::lcm_node {

bool strict_decimal(const std::string& f, double* v) {
  if (f.empty() || f.size() > 16) return false;
  size_t i = (f[0] == '+' || f[0] == '-') ? 1 : 0;
  size_t digits = 0, points = 0;
  for (size_t k = i; k < f.size(); ++k) {
    if (f[k] >= '0' && f[k] <= '9') ++digits;
    else if (f[k] == '.' && ++points == 1) continue;
    else return false;
  }
  if (digits == 0) return false;
  *v = std::strtod(f.c_str(), nullptr);  // (only digits, a sign and a point: read whole, finite)
  return true;
}

double heading_toward(double from_deg, double to_deg, double max_step_deg) {
  double d = std::fmod(to_deg - from_deg, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  double h = std::abs(d) <= max_step_deg ? to_deg : from_deg + (d > 0 ? max_step_deg : -max_step_deg);
  h = std::fmod(h, 360.0);
  return h < 0 ? h + 360 : h;
}

namespace {

/// One field: empty (false, *v untouched), a number (true), or refused.
struct Fields {
  const NmeaSentence& s;
  DecodedOrder& out;
  std::string field(size_t k) const { return k < s.fields.size() ? s.fields[k] : ""; }
  /// Field `k` (0-based) named `name`: false when empty or refused (out.refusal says which).
  bool number(size_t k, const char* name, double* v) const {
    const std::string f = field(k);
    if (f.empty()) return false;
    if (strict_decimal(f, v)) return true;
    refuse(OrderRefusal::kBadNumber, s.type + " field " + std::to_string(k + 1) + " (" + name + ") '" + f.substr(0, 20) +
                                         "': not a plain decimal number");
    return false;
  }
  void refuse(OrderRefusal r, const std::string& why) const {
    if (out.refusal != OrderRefusal::kNone) return;  // the first reason found
    out.refusal = r;
    out.why = why;
  }
  /// An optional limit in field `k`: empty, or a number in (lo, hi] (lo included with `lo_in`).
  void limit(size_t k, const char* name, double lo, bool lo_in, double hi, double* v) const {
    double x = 0;
    if (!number(k, name, &x)) return;
    if (!((lo_in ? x >= lo : x > lo) && x <= hi))
      return refuse(OrderRefusal::kOutOfRange, "HTC field " + std::to_string(k + 1) + " (" + name + ") " + fmt(x) +
                                                   ": not in " + (lo_in ? "[" : "(") + fmt(lo) + ", " + fmt(hi) + "]");
    *v = x;
  }
};

void decode_ror(const Fields& f, double max_rudder_deg) {
  DecodedOrder& o = f.out;
  double v = 0;
  if (!f.number(0, "starboard rudder order", &v)) {
    if (o.refusal == OrderRefusal::kNone) f.refuse(OrderRefusal::kEmptyField, "ROR field 1 (starboard rudder order): empty");
    return;
  }
  if (f.field(1) != "A") return f.refuse(OrderRefusal::kEmptyField, "ROR field 2 (status) '" + f.field(1) + "': not A");
  if (std::abs(v) > max_rudder_deg + 1e-9)
    return f.refuse(OrderRefusal::kOutOfRange, "ROR " + fmt(v) + " deg: beyond the gear's travel (" + fmt(max_rudder_deg) + " deg)");
  o.rudder_deg = v;
}

void decode_htc(const Fields& f) {
  DecodedOrder& o = f.out;
  const std::string mode = f.field(3);
  if (mode != "H" && mode != "S" && mode != "T")
    return f.refuse(OrderRefusal::kOutOfRange, "HTC field 4 (steering mode) '" + mode +
                                                   "': the bridge takes heading (H, S) and track (T) control; rudder orders come as ROR");
  const std::string ref = f.field(12);
  if (!ref.empty() && ref != "T")
    return f.refuse(OrderRefusal::kOutOfRange, "HTC field 13 (heading reference) '" + ref + "': only true (T); the bridge knows no variation");
  const size_t k = mode == "T" ? 11 : 9;
  const char* name = mode == "T" ? "commanded track" : "heading to steer";
  double v = 0;
  if (!f.number(k, name, &v)) {
    if (o.refusal == OrderRefusal::kNone)
      f.refuse(OrderRefusal::kEmptyField, "HTC field " + std::to_string(k + 1) + " (" + name + "): empty in mode " + mode);
    return;
  }
  if (!(v >= 0 && v <= 360))
    return f.refuse(OrderRefusal::kOutOfRange, "HTC field " + std::to_string(k + 1) + " (" + name + ") " + fmt(v) + " deg: not in [0, 360]");
  f.limit(5, "rudder limit", 0, true, 90, &o.rudder_limit_deg);
  f.limit(6, "off-heading limit", 0, false, 180, &o.off_heading_deg);
  f.limit(8, "rate of turn", 0, false, 3600, &o.rate_of_turn_dpm);
  // (the other numeric fields are not used, but a field that is not a number is not a valid sentence)
  double unused = 0;
  f.number(1, "commanded rudder angle", &unused);
  f.number(7, "radius of turn", &unused);
  f.number(10, "off-track limit", &unused);
  if (k == 9) f.number(11, "commanded track", &unused);
  else f.number(9, "heading to steer", &unused);
  if (o.refusal != OrderRefusal::kNone) return;
  o.heading_deg = v;
  o.mode = mode[0];
}

}  // namespace

DecodedOrder decode_order(const std::string& text, double max_rudder_deg) {
  DecodedOrder o;
  NmeaSentence s;
  std::string why;
  if (!parse_nmea(text, &s, &why)) {
    o.refusal = OrderRefusal::kBadSentence;
    o.why = "'" + text.substr(0, 40) + "': " + why;
    return o;
  }
  o.talker = s.talker, o.type = s.type;
  if (s.type != "ROR" && s.type != "HTC") return o;  // kNotAnOrder
  o.refusal = OrderRefusal::kNone;
  const Fields f{s, o};
  if (s.type == "ROR") decode_ror(f, max_rudder_deg);
  else decode_htc(f);
  return o;
}

}  // namespace nomoto::lcm_node
