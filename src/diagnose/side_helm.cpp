// A per-file residual helm that follows the rudder's side (diagnose.hpp,
// find_side_following_helm): not a helm. A neutral rudder off its zero, wind
// or a current give each run a helm that has nothing to do with the side the
// rudder was put to; one that takes the side of the rudder in every turn and
// pull-out (both sides present) is the gear's dead zone or backlash (the
// blade lags the order by half the play, against the last motion), or a
// rudder lift that is not linear: an effect outside the catalog, which the
// per-file helm stood in for.
#include <cmath>

#include "nomoto/core/format.hpp"
#include "nomoto/diagnose/diagnose.hpp"

namespace nomoto {

void find_side_following_helm(const std::vector<TimeSeries>& files, const FitResult& fit, Diagnosis* D) {
  const Model m = Model::parse(fit.model);
  const auto role = m.find_role(ParamRole::kRudderBias);
  if (!role || *role >= fit.names.size()) return;
  size_t k = fit.per_file.size();
  for (size_t q = 0; q < fit.per_file.size(); ++q)
    if (fit.per_file[q] == fit.names[*role]) k = q;
  if (k == fit.per_file.size()) return;  // one helm for every file: nothing per file to judge
  int same = 0, opposite = 0, port = 0, stbd = 0;
  for (size_t f = 0; f < files.size() && f < fit.files.size(); ++f) {
    const auto& ts = files[f];
    const auto& d = ts.has_rudder() ? ts.rudder_deg : ts.rudder_cmd_deg;
    if (d.size() != ts.size() || k >= fit.files[f].per_file_values.size()) continue;
    double mean = 0;
    for (double v : d) mean += v;
    mean /= static_cast<double>(d.size());
    if (std::abs(mean) < 5.0) continue;  // a helm to both sides (a zigzag): no side to follow
    const double b = fit.files[f].per_file_values[k], se = fit.files[f].per_file_stderr[k];
    if (!(std::abs(b) > 3.0 * se) || !(std::abs(b) > 0.1)) continue;
    (mean > 0 ? stbd : port) += 1;
    ((b > 0) == (mean > 0) ? same : opposite) += 1;
  }
  if (same + opposite < 3 || port == 0 || stbd == 0 || (same > 0 && opposite > 0)) return;
  Finding F;
  F.kind = FindingKind::kSideFollowingHelm;
  F.significant = true;
  F.hint = "the per-file residual helm takes the side of the rudder in every one-sided run (" +
           std::to_string(same + opposite) + " turns and pull-outs, to both sides: " +
           (opposite > 0 ? "always against the rudder" : "always with the rudder") +
           "): not a helm, which has nothing to do with the side the rudder is put to, but the steering gear's "
           "dead zone or backlash (the blade lags the order by half the play) or a rudder lift that is not linear "
           "in the angle, an effect outside the catalog; the helm values stand in for it";
  D->unexplained.push_back(F);
}

}  // namespace nomoto
