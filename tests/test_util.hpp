#pragma once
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

constexpr double kDeg = 180.0 / 3.14159265358979323846;
constexpr double kRad = 3.14159265358979323846 / 180.0;

}  // namespace nomoto::test
