#include "nomoto/io/model_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto {

std::string FittedModel::model_error_warning() const {
  char b[320];
  if (std::isfinite(error_deg) && std::isfinite(noise_deg) && noise_deg > 0 && error_deg > 2.0 * noise_deg) {
    std::snprintf(b, sizeof b,
                  "the model does not explain its data: its heading error %.3g deg is %.3g times the heading noise "
                  "%.3g deg; what it misses is not in these values",
                  error_deg, error_deg / noise_deg, noise_deg);
    return b;
  }
  if (unexplained) return "the diagnosis left something unexplained (see its \"unexplained\"): what the model misses "
                          "is not in these values";
  return {};
}

FittedModel load_fitted_model(const std::string& path) {
  FittedModel m;
  const bool toml = path.size() > 5 && path.compare(path.size() - 5, 5, ".toml") == 0;
  if (toml) {
    const Ship s = load_ship(path);
    m.spec = s.model.spec();
    m.params = s.params;
    m.kind = "ship";
    return m;
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path + ": not JSON (" + std::string(e.what()) +
                             "); a model is a fit --json file, a diagnosis.json or a ship file (.toml)");
  }
  const nlohmann::json* src = &j;
  m.kind = "fit";
  if (j.contains("schema")) {
    if (j["schema"] != "nomoto.diagnosis/1")
      throw std::runtime_error(path + ": unknown schema " + j["schema"].dump() + " (known: nomoto.diagnosis/1)");
    if (!j.contains("final")) throw std::runtime_error(path + ": a diagnosis without \"final\"");
    src = &j["final"];
    m.kind = "diagnosis";
    auto number = [](const nlohmann::json& o, const char* k) {
      return o.contains(k) && o[k].is_number() ? o[k].get<double>() : NAN;
    };
    m.error_deg = number(j["final"], "validation_rms_heading_deg");
    if (!std::isfinite(m.error_deg)) m.error_deg = number(j["final"], "rms_heading_deg");
    m.noise_deg = number(j, "noise_deg");
    m.unexplained = j.contains("unexplained") && j["unexplained"].is_array() && !j["unexplained"].empty();
    if (j.contains("campaign") && j["campaign"].is_object()) {
      m.max_abs_rudder_deg = number(j["campaign"], "max_abs_rudder_deg");
      m.max_abs_yaw_rate_degps = number(j["campaign"], "max_abs_yaw_rate_degps");
    }
  }
  if (!src->contains("model") || !(*src)["model"].is_string())
    throw std::runtime_error(path + ": no \"model\" (a spec string such as \"nomoto1+rudder_bias\")");
  m.spec = (*src)["model"];
  Model model = Model::parse(m.spec);
  if (!src->contains("params") || !(*src)["params"].is_object())
    throw std::runtime_error(path + ": no \"params\" object");
  const auto& p = (*src)["params"];
  for (const auto& name : model.param_names()) {
    const auto dot = name.find('.');
    const std::string block = name.substr(0, dot), key = name.substr(dot + 1);
    if (!p.contains(block) || !p[block].contains(key) || !p[block][key].is_number())
      throw std::runtime_error(path + ": params." + block + "." + key + " missing or not a number (model " +
                               m.spec + ")");
    const double v = p[block][key];
    if (!std::isfinite(v)) throw std::runtime_error(path + ": params." + block + "." + key + " is not finite");
    m.params.push_back(v);
  }
  if (src->contains("per_file_params") && (*src)["per_file_params"].is_array())
    for (const auto& n : (*src)["per_file_params"]) {
      if (!n.is_string() || !model.find_param(n.get<std::string>()))
        throw std::runtime_error(path + ": per_file_params entry " + n.dump() + " is not a parameter of " + m.spec);
      m.per_file.push_back(n.get<std::string>());
    }
  if (src->contains("covariance") && !(*src)["covariance"].is_null()) {
    const auto& c = (*src)["covariance"];
    const auto names = model.param_names();
    const size_t n = names.size();
    auto bad = [&](const std::string& why) {
      return std::runtime_error(path + ": covariance: " + why + " (model " + m.spec + ")");
    };
    if (!c.is_object() || !c.contains("names") || !c.contains("matrix")) throw bad("needs \"names\" and \"matrix\"");
    if (c["names"] != nlohmann::json(names)) throw bad("names are not the model's parameters in its order");
    if (!c["matrix"].is_array() || c["matrix"].size() != n) throw bad("matrix is not " + std::to_string(n) + " rows");
    m.covariance.assign(n * n, 0.0);
    for (size_t a = 0; a < n; ++a) {
      const auto& row = c["matrix"][a];
      if (!row.is_array() || row.size() != n) throw bad("row " + std::to_string(a + 1) + " is not " + std::to_string(n) + " numbers");
      for (size_t b = 0; b < n; ++b) {
        if (!row[b].is_number() || !std::isfinite(row[b].get<double>()))
          throw bad("row " + std::to_string(a + 1) + ", column " + std::to_string(b + 1) + " is not a finite number");
        m.covariance[a * n + b] = row[b];
      }
    }
  }
  return m;
}

}  // namespace nomoto
