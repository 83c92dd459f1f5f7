#pragma once
// A number in a message or a table: the one formatter every part uses.
#include <string>

namespace nomoto {

/// v with `significant` significant digits, as an ostream prints it
/// (1e-05, 0.0201, 1234.5; inf, nan).
std::string fmt(double v, int significant = 6);

/// A number in a table: a missing one (NaN) as a dash, an infinite one (a
/// validation that diverged) as "inf", else fmt(v, significant).
std::string cell(double v, int significant = 4);

}  // namespace nomoto
