#include "nomoto/ident/derivatives.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

namespace nomoto {

NondimIndices indices_from_derivatives(const HydroDerivatives& d) {
  // det(M s + N) = a2 s^2 + a1 s + a0
  const double a2 = d.m_my * d.Iz_Jz + d.Y_rdot * d.N_betadot;
  const double a1 = -d.m_my * d.N_r + d.Y_beta * d.Iz_Jz + d.Y_rdot * d.N_beta + d.Y_r * d.N_betadot;
  const double a0 = -d.Y_beta * d.N_r + d.Y_r * d.N_beta;
  if (a0 == 0.0) throw std::invalid_argument("derivatives give det(N) = 0: no finite K'");
  const double c1 = -d.Y_delta, c2 = d.N_delta;
  const double b0 = d.N_beta * c1 + d.Y_beta * c2;   // numerator of r/delta
  const double b1 = d.N_betadot * c1 + d.m_my * c2;
  const double S = a1 / a0, P = a2 / a0;             // T1 + T2, T1 T2
  const double disc = S * S - 4.0 * P;
  if (disc < 0.0)
    throw std::invalid_argument("derivatives give complex time constants (an inherent periodic yawing)");
  const double q = std::sqrt(disc);
  double Ta = 0.5 * (S + q), Tb = 0.5 * (S - q);
  if (std::abs(Tb) > std::abs(Ta)) std::swap(Ta, Tb);
  NondimIndices out;
  out.T1 = Ta;
  out.T2 = Tb;
  out.K = b0 / a0;
  out.T3 = b0 != 0.0 ? b1 / b0 : 0.0;
  return out;
}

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
