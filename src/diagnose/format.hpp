#pragma once
// A number in a message: `prec` significant digits.
#include <sstream>
#include <string>

namespace nomoto::diagnose_detail {
inline std::string fmt(double v, int prec = 3) {
  std::ostringstream o;
  o.precision(prec);
  o << v;
  return o.str();
}
}  // namespace nomoto::diagnose_detail
