#include "nomoto/io/model_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto {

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
  return m;
}

}  // namespace nomoto
