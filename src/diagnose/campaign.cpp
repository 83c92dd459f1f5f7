// What a campaign must be before the ladder fits it (check_campaign in
// nomoto/diagnose/diagnose.hpp): enough samples, something that drives the
// model, finite values, increasing time, a rudder that moves, and units and
// signs the fit can judge.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nomoto/core/format.hpp"
#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/ident/recording_check.hpp"

namespace nomoto {
namespace {

/// The same rudder and the same heading changes at the same times from each
/// file's start (to 1e-4 deg and 1e-6 s: a file written again with other
/// decimals, or with another initial course or clock, is the same run).
bool same_manoeuvre(const TimeSeries& a, const TimeSeries& b) {
  if (a.size() != b.size() || a.size() < 2) return false;
  const auto& da = a.has_rudder() ? a.rudder_deg : a.rudder_cmd_deg;
  const auto& db = b.has_rudder() ? b.rudder_deg : b.rudder_cmd_deg;
  if (da.size() != a.size() || db.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::abs((a.t_s[i] - a.t_s[0]) - (b.t_s[i] - b.t_s[0])) > 1e-6) return false;
    if (!(std::abs(da[i] - db[i]) <= 1e-4)) return false;
    double dh = std::fmod((a.heading_deg[i] - a.heading_deg[0]) - (b.heading_deg[i] - b.heading_deg[0]), 360.0);
    if (dh > 180) dh -= 360;
    if (dh < -180) dh += 360;
    if (!(std::abs(dh) <= 1e-4)) return false;
  }
  return true;
}

}  // namespace

void check_campaign(const std::vector<TimeSeries>& files) {
  if (files.empty()) throw std::invalid_argument("diagnose needs at least one file");
  bool any_helm = false;
  for (const auto& ts : files) {
    const std::string name = ts.source.empty() ? "series" : ts.source;
    if (ts.size() < 50)
      throw std::invalid_argument(name + ": " + std::to_string(ts.size()) +
                                  " samples; a diagnosis needs at least 50 per file");
    if (!ts.has_rudder() && !ts.has_rudder_cmd())
      throw std::invalid_argument(name + ": neither rudder_deg nor rudder_cmd_deg: nothing drives the model");
    for (size_t i = 0; i < ts.size(); ++i) {
      const int line = static_cast<int>(i) + 2;  // header is line 1
      auto bad = [&](double v) { return !std::isfinite(v); };
      if (bad(ts.t_s[i]) || bad(ts.heading_deg[i]) || (ts.has_rudder() && bad(ts.rudder_deg[i])) ||
          (ts.has_rudder_cmd() && !ts.has_rudder() && bad(ts.rudder_cmd_deg[i])) || (ts.has_yaw_rate() && bad(ts.yaw_rate_degps[i])) ||
          (ts.has_speed() && bad(ts.speed_mps[i])))
        throw std::invalid_argument(name + ": line " + std::to_string(line) + ": a value is not a finite number");
      if (i > 0 && !(ts.t_s[i] > ts.t_s[i - 1]))
        throw std::invalid_argument(name + ": line " + std::to_string(line) + ": time " + fmt(ts.t_s[i], 9) +
                                    " s does not increase (previous " + fmt(ts.t_s[i - 1], 9) + " s)");
    }
    const auto& d = ts.rudder_cmd_complete() || !ts.has_rudder() ? ts.rudder_cmd_deg : ts.rudder_deg;
    const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    if (*hi - *lo > 0.5) any_helm = true;
    // units and signs (a heading in radians, a yaw rate in rad/s or of the
    // wrong sign): the check every verb that reads a recording makes
    check_recording_units(ts);
  }
  // the same manoeuvre twice, whatever its bytes (another separator, more
  // decimals, another initial course or clock): a held-out file would be
  // validated against itself
  for (size_t i = 0; i < files.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (same_manoeuvre(files[j], files[i]))
        throw std::invalid_argument((files[j].source.empty() ? "series" : files[j].source) + " and " +
                                    (files[i].source.empty() ? "series" : files[i].source) +
                                    " hold the same manoeuvre (the same rudder and heading changes at the same "
                                    "times): the same manoeuvre twice (a file held out would be validated against "
                                    "itself); give each once");
  if (!any_helm)
    throw std::invalid_argument("the rudder never moves (by more than 0.5 deg) in any file: "
                                "the campaign does not excite the steering dynamics");
}

}  // namespace nomoto
