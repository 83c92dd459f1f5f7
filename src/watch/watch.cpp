#include "nomoto/watch/watch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nomoto {

TimeSeries measured_only(const TimeSeries& ts) {
  TimeSeries m;
  m.t_s = ts.t_s;
  m.rudder_cmd_deg = ts.rudder_cmd_deg;
  m.rudder_deg = ts.rudder_deg;
  m.heading_deg = ts.heading_deg;
  m.yaw_rate_degps = ts.yaw_rate_degps;
  m.speed_mps = ts.speed_mps;
  m.source = ts.source;
  m.notes = ts.notes;
  return m;
}

namespace {
double wrap_deg(double a) { return a - 360.0 * std::floor((a + 180.0) / 360.0); }

/// Samples i0..i1 of a recording.
TimeSeries slice(const TimeSeries& ts, size_t i0, size_t i1) {
  auto cut = [&](const std::vector<double>& v) {
    return v.empty() ? v : std::vector<double>(v.begin() + static_cast<long>(i0), v.begin() + static_cast<long>(i1) + 1);
  };
  TimeSeries w;
  w.t_s = cut(ts.t_s);
  w.rudder_cmd_deg = cut(ts.rudder_cmd_deg);
  w.rudder_deg = cut(ts.rudder_deg);
  w.heading_deg = cut(ts.heading_deg);
  w.yaw_rate_degps = cut(ts.yaw_rate_degps);
  w.speed_mps = cut(ts.speed_mps);
  w.source = ts.source;
  return w;
}
}  // namespace

WatchResult watch_series(const TimeSeries& recording, const std::string& spec, const std::vector<double>& params,
                         const WatchOptions& o) {
  const TimeSeries ts = measured_only(recording);
  const std::string name = ts.source.empty() ? "the recording" : ts.source;
  const std::vector<double>* rudder = ts.has_rudder() ? &ts.rudder_deg : ts.has_rudder_cmd() ? &ts.rudder_cmd_deg : nullptr;
  if (!rudder) throw std::invalid_argument(name + ": no rudder (rudder_deg or rudder_cmd_deg): the watch needs it");
  if (ts.size() < 2) throw std::invalid_argument(name + ": fewer than 2 samples");
  Detector det(spec, params, o, ts.has_yaw_rate(), ts.approach_speed_mps());
  WatchResult res;
  res.threshold = det.threshold();
  res.false_alarms_per_day = o.false_alarms_per_day;
  res.t_s.reserve(ts.size());
  res.statistic.reserve(ts.size());
  std::string cur_spec = spec;
  std::vector<double> cur = params;
  bool pending = false;
  double next_try = 0;
  WatchAlarm a;
  // a named change waiting for its confirmation: the model before it, and its start
  std::string before_spec;
  std::vector<double> before;
  std::string confirming;
  double confirm_from = 0;
  // the filter's state after each sample (a window's fits start from it)
  std::vector<std::array<double, 3>> states;
  states.reserve(ts.size());
  auto start_at = [&](size_t i0) {
    auto s = i0 > 0 ? states[i0 - 1] : states[i0];
    s[0] = ts.heading_deg[i0] + wrap_deg(s[0] - ts.heading_deg[i0]);  // (a compass's heading: the same turn)
    return s;
  };
  for (size_t i = 0; i < ts.size(); ++i) {
    const double t = ts.t_s[i];
    const auto s = det.step(t, ts.heading_deg[i], ts.has_yaw_rate() ? ts.yaw_rate_degps[i] : 0.0, (*rudder)[i]);
    res.t_s.push_back(t);
    res.statistic.push_back(s.statistic);
    states.push_back(det.state_deg());
    if (!pending && s.alarm) {
      pending = true;
      next_try = 0;
      a = WatchAlarm{};
      a.file = ts.source;
      a.detected_s = t;
      a.began_s = s.began_s;
      a.statistic = s.statistic;
      a.threshold = det.threshold();
      a.direction = s.direction;
    }
    if (!confirming.empty() && t >= confirm_from + o.confirm_s) {
      size_t i0 = i;
      while (i0 > 0 && ts.t_s[i0 - 1] >= confirm_from) --i0;
      const Naming n = name_change(slice(ts, i0, i), before_spec, before, o, {}, start_at(i0));
      if (n.effect == confirming) {
        cur_spec = n.spec;
        cur = n.values;
        det.rebase(cur_spec, cur);
      }
      confirming.clear();
    }
    if (!pending || t < a.began_s + o.min_window_s || t < next_try) continue;
    // named from the samples since the change began, up to now
    const double from = std::max(a.began_s, t - o.max_window_s);
    size_t i0 = i;
    while (i0 > 0 && ts.t_s[i0 - 1] >= from) --i0;
    std::map<std::string, double> floor;  // the interval at least the seaway's
    for (const auto& e : det.directions()) floor[e] = det.seaway_se(e, t - from);
    const Naming n = name_change(slice(ts, i0, i), cur_spec, cur, o, floor, start_at(i0));
    if (n.spec.empty() && t + o.retry_s <= a.began_s + o.name_by_s) {
      next_try = t + o.retry_s;  // (not named yet: a longer window)
      continue;
    }
    a.t_s = t;
    a.effect = n.effect;
    a.params = n.params;
    res.alarms.push_back(a);
    pending = false;
    if (!n.spec.empty()) {
      before_spec = cur_spec;
      before = cur;
      confirming = n.effect;
      confirm_from = a.began_s;
      cur_spec = n.spec;
      cur = n.values;
      det.rebase(cur_spec, cur, confirm_from + o.confirm_s);
    } else {
      det.rewarm(t);
    }
  }
  return res;
}

}  // namespace nomoto
