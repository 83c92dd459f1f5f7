#pragma once
/// Ship files (`ships/*.toml`, read with toml++): see docs/architecture.md,
/// "Ship files". Errors name the file, the line, the field and the range.

#include <string>
#include <vector>

#include "nomoto/model/ship.hpp"

namespace nomoto {

/// Builds a ship from a file and NAME=VALUE overrides (applied after the
/// file). `model_spec` (may be empty) replaces the file's model. Throws
/// ShipError naming the file, the field, the value and the allowed range.
Ship load_ship(const std::string& path, const std::string& model_spec = "",
               const std::vector<std::string>& overrides = {});

/// Parses a TOML document held in memory (for tests); `source` names it in errors.
Ship parse_ship(const std::string& toml_text, const std::string& source,
                const std::string& model_spec = "", const std::vector<std::string>& overrides = {});

}  // namespace nomoto
