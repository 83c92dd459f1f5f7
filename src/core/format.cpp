#include "nomoto/core/format.hpp"

#include <cmath>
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

}  // namespace nomoto
