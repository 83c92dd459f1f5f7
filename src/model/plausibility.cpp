#include "nomoto/model/plausibility.hpp"

#include <cmath>
#include <cstdio>

namespace nomoto {
namespace {

constexpr double kKnot = 1852.0 / 3600.0;  // m/s
constexpr double kG = 9.80665;             // m/s^2
constexpr double kRadPerDeg = M_PI / 180.0;

std::string num(double v, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

/// A factor that would bring `v` into [lo, hi] and what it means, or "".
std::string unit_slip(double v, double lo, double hi, const std::vector<std::pair<double, std::string>>& slips) {
  for (const auto& [f, why] : slips)
    if (std::abs(v) * f >= lo && std::abs(v) * f <= hi) return why;
  return {};
}

void check_length(const PlausibilityInput& in, std::vector<std::string>& w, bool* ok) {
  if (!std::isfinite(in.L)) return;
  const std::string v = in.length_name + " = " + num(in.L, 4) + " m";
  if (in.L < 1.0) {
    *ok = false;
    w.push_back(v + ": no ship, nor a towing-tank model (2-7 m), is under 1 m" +
                (in.L * 1000 >= 10 ? "; if " + num(in.L, 4) + " is in km, L = " + num(in.L * 1000, 4) + " m" : ""));
  } else if (in.L > 500.0) {
    *ok = false;
    w.push_back(v + ": longer than any ship built (458 m); if " + num(in.L, 4) + " is in feet, L = " +
                num(in.L * 0.3048, 4) + " m");
  }
}

void check_speed(const PlausibilityInput& in, bool length_ok, std::vector<std::string>& w, bool* ok) {
  if (!std::isfinite(in.U) || in.U <= 0) return;
  const std::string v = in.speed_name + " = " + num(in.U, 4) + " m/s";
  const std::string knots = "; if " + num(in.U, 4) + " is in knots, U = " + num(in.U * kKnot, 4) + " m/s";
  if (std::isfinite(in.file_speed) && in.file_speed > 0 && std::abs(in.U / (in.file_speed / kKnot) - 1) < 0.01) {
    *ok = false;
    w.push_back(v + " is the ship file's " + num(in.file_speed, 4) + " m/s in knots (" + num(in.file_speed / kKnot, 4) +
                " kn): the speed is in m/s" + knots);
    return;
  }
  if (std::isfinite(in.L) && length_ok) {
    const double fn = in.U / std::sqrt(kG * in.L);
    if (fn > 0.5) {
      *ok = false;
      w.push_back(v + " gives a Froude number U/sqrt(g L) = " + num(fn, 2) + " for L = " + num(in.L, 4) +
                  " m, beyond displacement ships (0.1-0.35; a fast warship 0.5): L or U of another ship" + knots);
    }
  } else if (in.U > 15.0) {
    *ok = false;
    w.push_back(v + " (" + num(in.U / kKnot, 3) + " kn) is fast for a ship (merchant ships 5-13 m/s, a fast warship "
                "16.5)" + knots);
  }
}

void check_nondimensional(const PlausibilityInput& in, std::vector<std::string>& w) {
  const std::string where = in.source.empty() ? "" : " (" + in.source + ")";
  const std::string lu = "L = " + num(in.L, 4) + " m, U = " + num(in.U, 4) + " m/s";
  const double Kp = in.K * in.L / in.U, Tp = in.T * in.U / in.L;
  if (std::isfinite(in.K) && in.K > 0 && (Kp > 10.0 || Kp < 0.2)) {
    std::string cause = unit_slip(Kp, 0.2, 10.0, {{kRadPerDeg, "a rudder angle in radians read as degrees makes K "
                                                               "57.3 times too large"},
                                                  {1 / kRadPerDeg, "a rudder angle in degrees read as radians makes K "
                                                                   "57.3 times too small"}});
    if (cause.empty()) cause = in.result ? "a recording of another ship, or a fit that did not find this one"
                                         : "L or U of another ship, or K in another unit than 1/s";
    w.push_back("K' = K L / U = " + num(Kp) + " (K = " + num(in.K, 4) + " 1/s" + where + ", " + lu +
                ") is outside real ships' 0.2-10 (Nomoto's Table I: 0.71-1.21; a full super tanker 5.8): " + cause);
  }
  if (std::isfinite(in.T) && (std::abs(Tp) > 20.0 || (Tp > 0 && Tp < 0.1))) {
    const std::string cause = in.result ? "a recording too short or too gently steered to show this T" : "L or U of another ship, or T "
                                                                                        "in another unit than s";
    w.push_back("T' = T U / L = " + num(Tp) + " (T = " + num(in.T, 4) + " s" + where + ", " + lu +
                ") is outside real ships' 0.1-20 in magnitude (Nomoto's Table I: 0.53-2.03; a full super tanker "
                "12.2): " + cause);
  }
}

void check_dimensional(const PlausibilityInput& in, std::vector<std::string>& w) {
  const std::string where = in.source.empty() ? "" : " (" + in.source + ")";
  const double kt = in.K * in.T;
  if (std::isfinite(kt) && in.K > 0 && (std::abs(kt) > 150.0 || std::abs(kt) < 0.05)) {
    std::string cause = unit_slip(kt, 0.05, 150.0, {{kRadPerDeg, "a rudder angle in radians read as degrees makes K "
                                                                "57.3 times too large"}});
    if (cause.empty()) cause = in.result ? "a recording of another ship, or a fit that did not find this one"
                                         : "K or T in another unit than 1/s and s";
    w.push_back("K T = K' T' = " + num(kt) + " (K = " + num(in.K, 4) + " 1/s, T = " + num(in.T, 4) + " s" + where +
                ") is outside real ships' 0.05-150 in magnitude (Nomoto's Table I: 0.39-2.4; a full super tanker "
                "71): " + cause);
  }
  if (std::isfinite(in.T) && (std::abs(in.T) > 1000.0 || (in.T > 0 && in.T < 0.5)))
    w.push_back("T = " + num(in.T, 4) + " s" + where +
                " is outside real ships' 0.5-1000 s (Nomoto's Table I: 5-46 s; a full super tanker some 490 s): " +
                (in.result ? "a recording too short or too gently steered to show this T"
                           : "T in another unit than s (minutes?)"));
}

}  // namespace

std::vector<std::string> plausibility_warnings(const PlausibilityInput& in) {
  std::vector<std::string> w;
  bool length_ok = true, speed_ok = true;
  check_length(in, w, &length_ok);
  check_speed(in, length_ok, w, &speed_ok);
  if (std::isfinite(in.L) && std::isfinite(in.U) && in.L > 0 && in.U > 0) {
    if (length_ok && speed_ok) check_nondimensional(in, w);  // (K', T' of an implausible L or U say nothing more)
  } else {
    check_dimensional(in, w);
  }
  return w;
}

void first_order_indices(const std::vector<std::string>& names, const std::vector<double>& values, double* K,
                         double* T) {
  *K = *T = NAN;
  double t1 = NAN, t2 = NAN, t3 = NAN;
  for (size_t i = 0; i < names.size() && i < values.size(); ++i) {
    const std::string& n = names[i];
    if (n == "nomoto1.K" || n == "nomoto2.K") *K = values[i];
    if (n == "nomoto1.T") *T = values[i];
    if (n == "nomoto2.T1") t1 = values[i];
    if (n == "nomoto2.T2") t2 = values[i];
    if (n == "nomoto2.T3") t3 = values[i];
  }
  if (std::isfinite(t1)) *T = t1 + t2 - t3;
}

std::vector<std::string> plausibility_warnings(const Ship& ship, const std::string& source, double file_speed) {
  PlausibilityInput in;
  first_order_indices(ship.model.param_names(), ship.params, &in.K, &in.T);
  in.L = ship.length_m;
  in.U = ship.speed_mps;
  in.file_speed = file_speed;
  in.source = source;
  return plausibility_warnings(in);
}

}  // namespace nomoto
