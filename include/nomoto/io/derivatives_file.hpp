#pragma once
/// Files of hydrodynamic derivatives (`ships/*_derivatives.toml`).

#include <string>

#include "nomoto/model/derivatives.hpp"

namespace nomoto {

/// Reads a TOML file of the ten derivatives in units of 1e-3 (as the paper
/// prints them); throws std::runtime_error naming the file and the field.
HydroDerivatives load_derivatives(const std::string& path);

}  // namespace nomoto
