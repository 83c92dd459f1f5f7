#include "nomoto/ident/compare.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nomoto {

std::vector<SegmentError> manoeuvre_segments(const TimeSeries& ts) {
  std::vector<SegmentError> segs;
  const auto& d = ts.has_rudder() ? ts.rudder_deg : ts.rudder_cmd_deg;
  if (d.empty() || ts.size() < 2) return segs;
  // the rudder is measured from where it stood at the start (a neutral
  // rudder off zero: the residual helm of a real ship)
  const double d0 = d.front();
  double range = 0;
  for (double v : d) range = std::max(range, std::abs(v - d0));
  if (range <= 0) {
    SegmentError all;
    all.kind = SegmentKind::kNoHelm;
    all.t0_s = ts.t_s.front();
    all.t1_s = ts.t_s.back();
    return {all};
  }
  // start of helm: the rudder 1 % of its travel away from where it stood
  size_t i0 = 0;
  while (i0 < d.size() && std::abs(d[i0] - d0) < 0.01 * range) ++i0;
  // a stretch before the helm is its own segment when it lasts a second or more
  const bool before = i0 < d.size() && ts.t_s[i0] - ts.t_s.front() >= 1.0;
  // the helm ends where the rudder last stood a tenth of its travel away: a
  // rudder brought back to where it stood and left there for 5 s or more is
  // released (a record ending within a zigzag's swing is not)
  size_t k_end = d.size() - 1;
  while (k_end > i0 && std::abs(d[k_end] - d0) < 0.1 * range) --k_end;
  const bool released = k_end > i0 && k_end + 1 < d.size() && ts.t_s.back() - ts.t_s[k_end] >= 5.0;
  std::vector<double> cuts = {ts.t_s.front()};
  if (before) cuts.push_back(ts.t_s[i0]);
  // reversals: the rudder crossing to the other side of where it stood, with hysteresis
  int sign = i0 < d.size() ? (d[i0] > d0 ? 1 : -1) : 0;
  const size_t helm_last = released ? k_end : d.size() - 1;
  for (size_t i = i0; i <= helm_last && i < d.size(); ++i)
    if (sign != 0 && (d[i] - d0) * sign < -0.1 * range) {
      // the crossing: the last sample of the old sign
      size_t k = i;
      while (k > i0 && (d[k - 1] - d0) * sign < 0) --k;
      cuts.push_back(ts.t_s[k]);
      sign = -sign;
    }
  const size_t reversals = cuts.size() - (before ? 2 : 1);
  if (reversals == 0 && i0 < d.size()) {
    // a turn: transient until the yaw rate is within 10 % of its value at the end of the helm
    std::vector<double> r = ts.yaw_rate_degps;
    if (r.empty()) {
      r.resize(ts.size(), 0.0);
      for (size_t i = 1; i + 1 < ts.size(); ++i)
        r[i] = (ts.heading_deg[i + 1] - ts.heading_deg[i - 1]) / (ts.t_s[i + 1] - ts.t_s[i - 1]);
    }
    // (the helm held: until the rudder starts back)
    size_t hold = helm_last;
    if (released)
      while (hold > i0 && std::abs(d[hold] - d0) < 0.9 * range) --hold;
    const size_t n_helm = hold + 1 - i0;
    const size_t tail = std::max<size_t>(1, n_helm / 10);
    double r_end = 0;
    for (size_t i = hold + 1 - tail; i <= hold; ++i) r_end += r[i] / tail;
    size_t k = hold;
    while (k > i0 && std::abs(r[k] - r_end) <= 0.1 * std::abs(r_end)) --k;
    if (k < hold && std::abs(r_end) > 0) cuts.push_back(ts.t_s[k + 1]);
  }
  if (released) cuts.push_back(ts.t_s[k_end + 1]);
  cuts.push_back(ts.t_s.back() + 1e-9);
  const double u0 = ts.approach_speed_mps();
  for (size_t s = 0; s + 1 < cuts.size(); ++s) {
    SegmentError e;
    e.t0_s = cuts[s];
    e.t1_s = std::min(cuts[s + 1], ts.t_s.back());
    const bool last = s + 2 == cuts.size();
    if (before && s == 0) e.kind = SegmentKind::kBeforeHelm;
    else if (released && last) e.kind = SegmentKind::kRudderReleased;
    else if (reversals > 0) e.kind = SegmentKind::kHalfCycle;
    else e.kind = s + (released ? 3 : 2) == cuts.size() ? SegmentKind::kSteady : SegmentKind::kTransient;
    if (ts.has_speed()) {
      double u_min = INFINITY;
      for (size_t i = 0; i < ts.size(); ++i)
        if (ts.t_s[i] >= e.t0_s && ts.t_s[i] <= e.t1_s) u_min = std::min(u_min, ts.speed_mps[i]);
      if (u0 > 0 && std::isfinite(u_min)) e.speed_loss = std::max(0.0, 1.0 - u_min / u0);
    }
    segs.push_back(e);
  }
  return segs;
}

Comparison compare_model(const std::vector<TimeSeries>& files, const std::string& spec,
                         const std::vector<double>& params, const std::vector<std::string>& per_file) {
  Comparison c;
  c.model = spec;
  const Model model = Model::parse(spec);
  c.names = model.param_names();
  if (params.size() != model.num_params())
    throw std::invalid_argument("model " + spec + " has " + std::to_string(model.num_params()) + " parameters, " +
                                std::to_string(params.size()) + " given");
  c.params = params;
  FitOptions o;
  o.shooting = Shooting::kSingle;
  o.per_file = per_file;
  const FitResult r = evaluate_model(files, spec, params, o);
  if (r.files.size() != files.size()) {
    c.note = "the simulation diverged (" + r.termination + ")";
    return c;
  }
  double ss = 0;
  size_t n = 0;
  for (size_t f = 0; f < files.size(); ++f) {
    const TimeSeries& ts = files[f];
    const FileFit& ff = r.files[f];
    FileComparison fc;
    fc.file = ts.source.empty() ? "series " + std::to_string(f + 1) : ts.source;
    fc.psi0_deg = ff.psi0_deg;
    fc.r0_degps = ff.r0_degps;
    fc.t_s = ts.t_s;
    fc.measured_heading_deg = unwrap_deg(ts.heading_deg);
    fc.model_heading_deg = ff.model_heading_deg;
    if (fc.model_heading_deg.size() != ts.size()) {
      c.note = fc.file + ": no whole-run simulation";
      return c;
    }
    double se = 0, mean = 0, sv = 0, mx = 0;
    for (size_t i = 0; i < ts.size(); ++i) mean += fc.measured_heading_deg[i] / ts.size();
    for (size_t i = 0; i < ts.size(); ++i) {
      const double e = fc.model_heading_deg[i] - fc.measured_heading_deg[i];
      se += e * e;
      sv += (fc.measured_heading_deg[i] - mean) * (fc.measured_heading_deg[i] - mean);
      mx = std::max(mx, std::abs(e));
    }
    fc.samples = ts.size();
    fc.rms_heading_deg = std::sqrt(se / ts.size());
    fc.max_heading_deg = mx;
    fc.fit_percent = sv > 0 ? 100.0 * (1.0 - std::sqrt(se / sv)) : NAN;
    fc.segments = manoeuvre_segments(ts);
    for (auto& s : fc.segments) {
      double sse = 0, smx = 0;
      size_t k = 0;
      for (size_t i = 0; i < ts.size(); ++i)
        if (ts.t_s[i] >= s.t0_s && ts.t_s[i] < s.t1_s + 1e-9) {
          const double e = fc.model_heading_deg[i] - fc.measured_heading_deg[i];
          sse += e * e, smx = std::max(smx, std::abs(e)), ++k;
        }
      s.samples = k;
      s.rms_heading_deg = k ? std::sqrt(sse / k) : NAN;
      s.max_heading_deg = k ? smx : NAN;
    }
    ss += se;
    n += ts.size();
    c.files.push_back(std::move(fc));
  }
  c.rms_heading_deg = std::sqrt(ss / n);
  c.ok = true;
  return c;
}

const char* to_string(SegmentKind k) {
  switch (k) {
    case SegmentKind::kNoHelm: return "no helm";
    case SegmentKind::kBeforeHelm: return "before helm";
    case SegmentKind::kHalfCycle: return "half-cycle";
    case SegmentKind::kTransient: return "transient";
    case SegmentKind::kSteady: return "steady";
    case SegmentKind::kRudderReleased: return "rudder released";
  }
  return "?";
}

}  // namespace nomoto
