#pragma once
// A number in a message or a table: the one formatter every part uses; a
// number read from a person (an option, an override, a field): the one parser.
#include <string>

namespace nomoto {

/// v with `significant` significant digits, as an ostream prints it
/// (1e-05, 0.0201, 1234.5; inf, nan).
std::string fmt(double v, int significant = 6);

/// A number in a table: a missing one (NaN) as a dash, an infinite one (a
/// validation that diverged) as "inf", else fmt(v, significant).
std::string cell(double v, int significant = 4);

/// `text` (blanks around it allowed) as a decimal number: [+-] digits [.
/// digits] [e [+-] digits], or with `integer` [+-] digits; finite. False
/// for anything else: empty, hex (0x23, 0x1p3), nan, inf, units, a number
/// with more after it. `v` (may be null) gets it.
bool parse_decimal(const std::string& text, double* v, bool integer = false);

}  // namespace nomoto
