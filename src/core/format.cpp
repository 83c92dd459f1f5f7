#include "nomoto/core/format.hpp"

#include <sstream>

namespace nomoto {

std::string fmt(double v, int significant) {
  std::ostringstream o;
  o.precision(significant);
  o << v;
  return o.str();
}

}  // namespace nomoto
