#include "nomoto/core/format.hpp"
#include "nomoto/model/ship.hpp"

#include <cmath>
#include <sstream>

#include "nomoto/model/ship_description.hpp"
#include "nomoto/model/suggest.hpp"

namespace nomoto {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();


/// Scale factor from a nondimensional value to SI by the unit of the name:
/// t' = t U/L, r' = r L/U (Fujino & Motora 1970; Nomoto 1957 sec 1.1).
double nd_factor(const std::string& unit, double L, double U) {
  if (unit == "1/s" || unit == "deg/s") return U / L;
  if (unit == "s") return L / U;
  if (unit == "s^2") return (L / U) * (L / U);
  return 1.0;
}

const std::vector<std::string> kGearFields = {"max_deg", "rate_degps", "lag_s", "deadzone_deg"};

double* gear_field(GearParams& g, const std::string& f) {
  if (f == "max_deg") return &g.max_deg;
  if (f == "rate_degps") return &g.rate_degps;
  if (f == "lag_s") return &g.lag_s;
  if (f == "deadzone_deg") return &g.deadzone_deg;
  return nullptr;
}

}  // namespace

void add_overrides(ShipDescription& raw, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    const std::string where = "--param " + o;
    if (eq == std::string::npos || eq == 0) {
      throw ShipError("bad parameter override '" + o + "': expected NAME=VALUE, e.g. K=0.05");
    }
    std::string key = o.substr(0, eq);
    const std::string val = o.substr(eq + 1);
    if (key == "allow_unstable") {
      if (val != "true" && val != "false")
        throw ShipError("bad parameter override '" + o + "': allow_unstable is true or false");
      raw.allow_unstable = val == "true";
      continue;
    }
    if (key == "model") {
      raw.model = val;
      continue;
    }
    double d = NAN;
    if (!parse_decimal(val, &d)) {  // (the one parser: no hex, nan, inf)
      throw ShipError("bad parameter override '" + o + "': '" + val + "' is not a finite number");
    }
    bool nd = false;
    if (key.size() > 3 && key.compare(key.size() - 3, 3, "_nd") == 0) {
      nd = true;  // K_nd=5.82, cubic_yaw.p_nd=-20
      key = key.substr(0, key.size() - 3);
      raw.any_nd = true;
    }
    if (key.rfind("nomoto1.", 0) == 0 || key.rfind("nomoto2.", 0) == 0) key = key.substr(8);
    raw.entries.push_back({key, d, nd, where});
  }
}

Ship build_ship(const ShipDescription& raw, const std::string& source, const std::string& model_spec) {
  Ship ship;
  ship.source = source;
  ship.name = raw.name.empty() ? source : raw.name;
  ship.allow_unstable = raw.allow_unstable;
  ship.pilot = raw.pilot;
  const std::string spec = model_spec.empty() ? raw.model : model_spec;
  if (spec.empty()) {
    throw ShipError("missing ship field model in " + source +
                    ": give a spec such as model = \"nomoto1+cubic_yaw\" (or --model)");
  }
  try {
    ship.model = Model::parse(spec);
  } catch (const std::invalid_argument& e) {
    throw ShipError(std::string(e.what()) + " (in " + source + ")");
  }
  ship.params.assign(ship.model.num_params(), kNaN);

  // length and speed first: nondimensional values need them.
  for (const auto& e : raw.entries) {
    if (e.key == "length_m") ship.length_m = e.value;
    if (e.key == "speed_mps") ship.speed_mps = e.value;
  }
  if (!std::isnan(ship.length_m) && !(ship.length_m > 0.0 && std::isfinite(ship.length_m)))
    throw ShipError("invalid ship parameter length_m = " + fmt(ship.length_m) + " m in " + source +
                    ": must be > 0");
  if (!std::isnan(ship.speed_mps) && !(ship.speed_mps > 0.0 && std::isfinite(ship.speed_mps)))
    throw ShipError("invalid ship parameter speed_mps = " + fmt(ship.speed_mps) + " m/s in " + source +
                    ": must be > 0");
  if (raw.any_nd && (std::isnan(ship.length_m) || std::isnan(ship.speed_mps))) {
    throw ShipError("ship " + source +
                    " gives nondimensional values ([params_nd] or *_nd): it needs length_m and speed_mps");
  }

  for (const auto& e : raw.entries) {
    if (e.key == "length_m" || e.key == "speed_mps") continue;
    if (e.key.rfind("gear.", 0) == 0) {
      double* f = gear_field(ship.gear, e.key.substr(5));
      if (!f) {
        std::string known;
        std::vector<std::string> names;
        for (const auto& g : kGearFields) known += " gear." + g, names.push_back("gear." + g);
        throw ShipError("unknown ship field " + e.key + " in " + e.where + ": " + did_you_mean(e.key, names) +
                        "known:" + known);
      }
      *f = e.value;
      continue;
    }
    if (e.key.rfind("sea.", 0) == 0 || e.key.rfind("wind.", 0) == 0 || e.key.rfind("sensor_noise.", 0) == 0) {
      // the seaway ([sea], [wind], [sensor_noise]): the keys of --sea, --wind, --sensor-noise
      const auto dot = e.key.find('.');
      try {
        set_sea_field(ship.sea, e.key.substr(0, dot), e.key.substr(dot + 1), e.value);
      } catch (const std::invalid_argument& ex) {
        throw ShipError("ship field " + e.key + " in " + e.where + ": " + ex.what());
      }
      continue;
    }
    auto idx = ship.model.find_param(e.key);
    if (!idx) {
      std::string known;
      std::vector<std::string> names;  // a key without a block is matched against the short names
      for (const auto& n : ship.model.param_names()) {
        known += " " + n;
        names.push_back(e.key.find('.') == std::string::npos && n.find('.') != std::string::npos
                            ? n.substr(n.rfind('.') + 1)
                            : n);
      }
      throw ShipError("ship field " + e.key + " in " + e.where + " is not a parameter of model " +
                      ship.model.spec() + ": " + did_you_mean(e.key, names) + "its parameters:" + known);
    }
    double v = e.value;
    if (e.nd) v *= nd_factor(ship.model.param_info(*idx).unit, ship.length_m, ship.speed_mps);
    ship.params[*idx] = v;
  }

  const auto names = ship.model.param_names();
  for (size_t i = 0; i < names.size(); ++i) {
    if (std::isnan(ship.params[i])) {
      const ParamInfo& info = ship.model.param_info(i);
      throw ShipError("missing ship parameter " + names[i] + " [" + info.unit + "] in " + source +
                      ": model " + ship.model.spec() + " needs it (" + info.doc + ")");
    }
  }
  const std::string err = ship.model.check(ship.params, ship.allow_unstable);
  if (!err.empty()) throw ShipError("invalid ship parameter " + err + " in " + source);
  const std::string gerr = ship.gear.check();
  if (!gerr.empty()) throw ShipError("invalid ship parameter " + gerr + " in " + source);
  if (ship.model.needs_speed() && std::isnan(ship.speed_mps)) {
    throw ShipError("model " + ship.model.spec() + " in " + source +
                    " scales with speed: it needs speed_mps (the approach speed U0)");
  }
  return ship;
}

double Ship::param(const std::string& name) const {
  auto idx = model.find_param(name);
  if (!idx) throw std::invalid_argument("model " + model.spec() + " has no parameter " + name);
  return params[*idx];
}

std::string Ship::describe() const {
  std::ostringstream o;
  o << name << "  (" << source << ")\n  model " << model.spec() << ":";
  const auto names = model.param_names();
  for (size_t i = 0; i < names.size(); ++i)
    o << " " << names[i] << "=" << fmt(params[i]) << " " << model.param_info(i).unit << ";";
  o << "\n  gear: max " << fmt(gear.max_deg) << " deg, rate " << fmt(gear.rate_degps) << " deg/s";
  if (gear.lag_s > 0) o << ", lag " << fmt(gear.lag_s) << " s";
  if (gear.deadzone_deg > 0) o << ", dead zone " << fmt(gear.deadzone_deg) << " deg";
  if (sea.any()) o << "\n  seaway: " << sea.describe();
  if (pilot.given()) {
    o << "\n  pilot: " << pilot.law;
    for (const auto& [k, v] : pilot.options) o << " " << k << "=" << fmt(v);
  }
  if (!std::isnan(length_m)) o << "\n  L = " << fmt(length_m) << " m";
  if (!std::isnan(speed_mps)) o << ", U = " << fmt(speed_mps) << " m/s";
  return o.str();
}

Ship ship_from_args(const std::string& model_spec, const std::vector<std::string>& overrides) {
  ShipDescription raw;
  add_overrides(raw, overrides);
  return build_ship(raw, "command line", model_spec.empty() ? raw.model : model_spec);
}

}  // namespace nomoto
