#pragma once
#include "nomoto/core/units.hpp"
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace nomoto::test {

inline std::string ships_dir() { return NOMOTO_SHIPS_DIR; }
inline std::string ship_path(const std::string& f) { return ships_dir() + "/" + f; }
inline std::string data_path(const std::string& f) { return std::string(NOMOTO_TEST_DATA_DIR) + "/" + f; }

/// The oracle with this id from tests/data/oracles.json (a copy of the project's recomputed paper numbers).
inline nlohmann::json oracle(const std::string& id) {
  std::ifstream in(data_path("oracles.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  for (const auto& o : j["oracles"])
    if (o["id"] == id) return o;
  throw std::runtime_error("no oracle " + id);
}

using nomoto::kDeg;  // (the one definition, nomoto/core/units.hpp)
using nomoto::kRad;

}  // namespace nomoto::test
