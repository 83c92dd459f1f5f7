#include "nomoto/io/derivatives_file.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

namespace nomoto {

HydroDerivatives load_derivatives(const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error("cannot parse derivatives file " + path + " line " +
                             std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  HydroDerivatives d{};
  const std::map<std::string, double*> fields = {
      {"m_my", &d.m_my},     {"Y_beta", &d.Y_beta}, {"N_betadot", &d.N_betadot}, {"N_beta", &d.N_beta},
      {"Y_r", &d.Y_r},       {"Y_rdot", &d.Y_rdot}, {"N_r", &d.N_r},             {"Iz_Jz", &d.Iz_Jz},
      {"Y_delta", &d.Y_delta}, {"N_delta", &d.N_delta}};
  const toml::table* t = &tbl;
  if (auto* sub = tbl["derivatives"].as_table()) t = sub;
  for (auto&& [k, v] : *t) {
    const std::string key(k.str());
    if (key == "name" || key == "note" || key == "source") continue;
    if (v.is_table() && t == &tbl && key == "derivatives") continue;
    auto it = fields.find(key);
    if (it == fields.end()) {
      throw std::runtime_error("unknown field '" + key + "' in " + path + " line " +
                               std::to_string(v.source().begin.line) +
                               "; known: m_my Y_beta N_betadot N_beta Y_r Y_rdot N_r Iz_Jz Y_delta N_delta");
    }
  }
  for (const auto& [name, ptr] : fields) {
    auto node = (*t)[name];
    if (!node) throw std::runtime_error("missing derivative " + name + " (x 1e-3) in " + path);
    auto v = node.value<double>();
    if (!v || !std::isfinite(*v))
      throw std::runtime_error("derivative " + name + " in " + path + " line " +
                               std::to_string(node.node()->source().begin.line) + ": must be a finite number");
    *ptr = *v * 1e-3;
  }
  return d;
}

}  // namespace nomoto
