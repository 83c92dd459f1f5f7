// The Norrbin form of a fitted model with a cubic (nomoto/ident/fit.hpp).
#include <cmath>
#include <sstream>

#include "nomoto/core/units.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto {

NorrbinForm norrbin_form(const FitResult& r) {
  NorrbinForm n;
  if (r.model.empty()) return n;
  const Model model = Model::parse(r.model);
  const auto iK = model.find_role(ParamRole::kGain), iT = model.find_role(ParamRole::kTimeConstant),
             ip = model.find_role(ParamRole::kCubic);
  if (!iK || !iT || !ip || r.params.size() != model.num_params()) return n;
  const double K = r.params[*iK], T = r.params[*iT], p = r.params[*ip];
  if (!std::isfinite(T) || T == 0.0) return n;
  n.valid = true;
  n.n1 = T < 0.0 ? -1.0 : 1.0;
  n.T_s = std::abs(T);
  n.K_per_s = n.n1 * K;
  n.n3_s2 = n.n1 * p;
  if (n.n1 < 0.0 && n.n3_s2 > 0.0) n.loop_yaw_rate_degps = kDeg / std::sqrt(n.n3_s2);
  return n;
}

std::string describe(const NorrbinForm& n) {
  if (!n.valid) return {};
  std::ostringstream o;
  o.precision(4);
  o << "Norrbin form: " << n.T_s << " r' " << (n.n1 < 0 ? "- r" : "+ r") << (n.n3_s2 < 0 ? " - " : " + ")
    << std::abs(n.n3_s2) << " r^3 = " << n.K_per_s << " delta: course-" << (n.n1 < 0 ? "unstable" : "stable");
  if (std::isfinite(n.loop_yaw_rate_degps)) o << ", spiral loop to +-" << n.loop_yaw_rate_degps << " deg/s";
  return o.str();
}

}  // namespace nomoto
