#include "nomoto/model/ship.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

namespace nomoto {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// One value given for the ship, with where it came from.
struct Entry {
  std::string key;     ///< "K", "cubic_yaw.p", "gear.rate_degps", "length_m", ...
  double value = kNaN;
  bool nd = false;     ///< from a *_nd table: nondimensional
  std::string where;   ///< "ships/x.toml line 12" or "--param K=0.05"
};

struct Raw {
  std::string name, model;
  bool allow_unstable = false;
  std::vector<Entry> entries;
  bool any_nd = false;
};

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

double number(const toml::node& n, const std::string& key, const std::string& where) {
  if (auto v = n.value<double>()) return *v;
  throw ShipError("ship field " + key + " in " + where + ": must be a number");
}

std::string line_of(const std::string& source, const toml::node& n) {
  return source + " line " + std::to_string(n.source().begin.line);
}

Raw read_toml(const std::string& text, const std::string& source) {
  toml::table tbl;
  try {
    tbl = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ShipError("cannot parse ship file " + source + " line " +
                    std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  Raw raw;
  for (auto&& [k, v] : tbl) {
    const std::string key(k.str());
    const std::string where = line_of(source, v);
    if (key == "name") {
      raw.name = v.value<std::string>().value_or("");
    } else if (key == "model") {
      auto s = v.value<std::string>();
      if (!s) throw ShipError("ship field model in " + where + ": must be a string such as \"nomoto1\"");
      raw.model = *s;
    } else if (key == "allow_unstable") {
      auto b = v.value<bool>();
      if (!b) throw ShipError("ship field allow_unstable in " + where + ": must be true or false");
      raw.allow_unstable = *b;
    } else if (key == "length_m" || key == "speed_mps") {
      raw.entries.push_back({key, number(v, key, where), false, where});
    } else if (v.is_table()) {
      std::string block = key;
      bool nd = false;
      if (block.size() > 3 && block.compare(block.size() - 3, 3, "_nd") == 0) {
        nd = true;
        block = block.substr(0, block.size() - 3);
        raw.any_nd = true;
      }
      for (auto&& [pk, pv] : *v.as_table()) {
        const std::string pkey(pk.str());
        const std::string pwhere = line_of(source, pv);
        const std::string full = block == "params" ? pkey : block + "." + pkey;
        raw.entries.push_back({full, number(pv, "[" + key + "] " + pkey, pwhere), nd, pwhere});
      }
    } else {
      throw ShipError("unknown ship field '" + key + "' in " + where +
                      "; known: name, model, length_m, speed_mps, allow_unstable, [params], "
                      "[params_nd], [gear], one table per effect");
    }
  }
  return raw;
}

void read_overrides(Raw& raw, const std::vector<std::string>& overrides) {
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
    char* end = nullptr;
    const double d = std::strtod(val.c_str(), &end);
    if (val.empty() || end != val.c_str() + val.size()) {
      throw ShipError("bad parameter override '" + o + "': '" + val + "' is not a number");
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

Ship build(const Raw& raw, const std::string& source, const std::string& model_spec) {
  Ship ship;
  ship.source = source;
  ship.name = raw.name.empty() ? source : raw.name;
  ship.allow_unstable = raw.allow_unstable;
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
        for (const auto& g : kGearFields) known += " gear." + g;
        throw ShipError("unknown ship field " + e.key + " in " + e.where + "; known:" + known);
      }
      *f = e.value;
      continue;
    }
    auto idx = ship.model.find_param(e.key);
    if (!idx) {
      std::string known;
      for (const auto& n : ship.model.param_names()) known += " " + n;
      throw ShipError("ship field " + e.key + " in " + e.where + " is not a parameter of model " +
                      ship.model.spec() + "; its parameters:" + known);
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
                    " has speed_dependence: it needs speed_mps (the approach speed U0)");
  }
  return ship;
}

}  // namespace

std::string GearParams::check() const {
  auto bad = [](const std::string& f, double v, const std::string& unit, const std::string& rule) {
    return "gear." + f + " = " + fmt(v) + " " + unit + ": must be " + rule;
  };
  if (!(std::isfinite(max_deg) && max_deg > 0.0 && max_deg <= 90.0))
    return bad("max_deg", max_deg, "deg", "in (0, 90]");
  if (!(std::isfinite(rate_degps) && rate_degps > 0.0 && rate_degps <= 1e4))
    return bad("rate_degps", rate_degps, "deg/s", "in (0, 10000] (1000 stands for an ideal relay)");
  if (!(std::isfinite(lag_s) && lag_s >= 0.0 && lag_s <= 100.0))
    return bad("lag_s", lag_s, "s", "in [0, 100] (0: no lag)");
  if (!(std::isfinite(deadzone_deg) && deadzone_deg >= 0.0 && deadzone_deg < max_deg))
    return bad("deadzone_deg", deadzone_deg, "deg", "in [0, max_deg)");
  return {};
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
  if (!std::isnan(length_m)) o << "\n  L = " << fmt(length_m) << " m";
  if (!std::isnan(speed_mps)) o << ", U = " << fmt(speed_mps) << " m/s";
  return o.str();
}

Ship parse_ship(const std::string& toml_text, const std::string& source,
                const std::string& model_spec, const std::vector<std::string>& overrides) {
  Raw raw = read_toml(toml_text, source);
  read_overrides(raw, overrides);
  return build(raw, source, model_spec);
}

Ship load_ship(const std::string& path, const std::string& model_spec,
               const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ShipError("cannot open ship file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_ship(ss.str(), path, model_spec, overrides);
}

Ship ship_from_args(const std::string& model_spec, const std::vector<std::string>& overrides) {
  Raw raw;
  read_overrides(raw, overrides);
  return build(raw, "command line", model_spec.empty() ? raw.model : model_spec);
}

}  // namespace nomoto
