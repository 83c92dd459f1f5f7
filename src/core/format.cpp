#include "nomoto/core/format.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace nomoto {

std::string fmt(double v, int significant) {
  std::ostringstream o;
  o.precision(significant);
  o << v;
  return o.str();
}

std::string cell(double v, int significant) {
  if (!std::isfinite(v)) return std::isinf(v) ? "inf" : "-";
  return fmt(v, significant);
}

bool parse_decimal(const std::string& text, double* v, bool integer) {
  const size_t a = text.find_first_not_of(" \t\r\n"), b = text.find_last_not_of(" \t\r\n");
  if (a == std::string::npos) return false;
  const std::string s = text.substr(a, b - a + 1);
  size_t i = 0;
  const size_t n = s.size();
  auto digits = [&] {
    const size_t from = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i;
    return i - from;
  };
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  size_t d = digits();
  if (!integer && i < n && s[i] == '.') {
    ++i;
    d += digits();
  }
  if (d == 0) return false;
  if (!integer && i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  if (i != n) return false;
  const double x = std::strtod(s.c_str(), nullptr);
  if (!std::isfinite(x)) return false;
  if (v) *v = x;
  return true;
}

}  // namespace nomoto
