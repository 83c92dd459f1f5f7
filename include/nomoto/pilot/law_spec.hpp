#pragma once
/// A law described by its name and option values (degrees at the edge), as
/// the CLI and the autopilot process take it; make() builds it through the
/// law registry.

#include <map>
#include <memory>
#include <string>

#include "nomoto/pilot/law_registry.hpp"

namespace nomoto {

struct LawSpec {
  std::string law = "hysteresis";
  std::map<std::string, double> values;  ///< options given (name without --); the rest take their defaults

  /// The value of an option of this law (given or default).
  double get(const std::string& option) const;
  /// Throws std::invalid_argument for an unknown law or bad parameters.
  std::unique_ptr<Law> make() const;
  std::string describe() const;
};

}  // namespace nomoto
