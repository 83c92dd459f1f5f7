// The fit's data (fit_data.hpp): preparing a recording, the equation-error
// starts, the summary the effects start from.
#include "fit_data.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "signal_stats.hpp"

namespace nomoto::ident_detail {

Prepared prepare(const TimeSeries& ts, const Model& model, const FitOptions& o) {
  const std::string name = ts.source.empty() ? "series" : ts.source;
  if (ts.size() < 10) throw std::invalid_argument(name + ": fewer than 10 samples");
  const bool rate_limit = model.find_role(ParamRole::kRudderRate).has_value();  // (the fit simulates the gear)
  const std::vector<double>* input = nullptr;
  if (rate_limit && ts.has_rudder_cmd() && !ts.rudder_cmd_complete()) {
    size_t i = 0;
    while (ts.rudder_cmd_deg[i] == ts.rudder_cmd_deg[i]) ++i;
    throw std::invalid_argument(name + ": rudder_cmd_deg is empty at " + std::to_string(ts.rudder_cmd_missing()) +
                                " rows (the first at t = " + std::to_string(ts.t_s[i]) +
                                " s): the recording lost those commands, and rudder_rate_limit needs every one");
  }
  if (rate_limit && ts.has_rudder_cmd()) input = &ts.rudder_cmd_deg;
  else if (ts.has_rudder()) input = &ts.rudder_deg;
  else if (ts.has_rudder_cmd()) input = &ts.rudder_cmd_deg;
  if (!input) throw std::invalid_argument(name + ": no rudder_deg or rudder_cmd_deg column to drive the model");
  if (model.needs_speed() && !ts.has_speed())
    throw std::invalid_argument(name + ": model " + model.spec() + " needs the speed_mps column");
  Prepared d;
  d.name = name;
  d.t = ts.t_s;
  const auto psi_deg = unwrap_deg(ts.heading_deg);
  for (size_t i = 0; i < ts.size(); ++i) {
    d.psi.push_back(psi_deg[i] * kRad);
    d.delta.push_back((*input)[i] * kRad);
  }
  d.has_r = ts.has_yaw_rate() && o.use_yaw_rate;
  if (ts.has_yaw_rate())
    for (double v : ts.yaw_rate_degps) d.r.push_back(v * kRad);
  d.has_speed = ts.has_speed();
  if (d.has_speed) {
    d.speed = ts.speed_mps;
    d.u0 = ts.approach_speed_mps();
  }
  const double dt = (d.t.back() - d.t.front()) / (d.t.size() - 1);
  d.h = dt;
  for (size_t i = 1; i < d.t.size(); ++i)
    if (std::abs(d.t[i] - d.t[i - 1] - dt) > 1e-9 * dt) d.h = NAN;
  const int w = std::max(2, static_cast<int>(std::lround(1.0 / dt)));  // +-1 s
  std::vector<double> slope;
  if (input == &ts.rudder_deg && noise_from_second_differences(d.delta) > 0.005 * kRad) {
    // A measured rudder carries sensor noise; its sample-to-sample jitter would
    // make the integrator step at every sample. A local quadratic over +-0.3 s
    // keeps the gear's ramps and removes the jitter (only where there is jitter).
    std::vector<double> smooth;
    local_fit(d.t, d.delta, std::max(1, static_cast<int>(std::lround(0.3 / dt))), 2, &smooth, &slope);
    d.delta = smooth;
  }
  if (o.known_disturbance && ts.disturbance_deg.size() == ts.size())  // after any smoothing of the measured rudder
    for (size_t i = 0; i < ts.size(); ++i) d.delta[i] += ts.disturbance_deg[i] * kRad;
  for (double v : d.delta) d.max_abs_delta = std::max(d.max_abs_delta, std::abs(v));
  local_fit(d.t, d.psi, w, 2, &d.psi_s, &slope);
  if (!d.r.empty()) {
    local_fit(d.t, d.r, w, 2, &d.r_s, &d.rdot_s);
  } else {
    d.r_s = slope;
    std::vector<double> tmp;
    local_fit(d.t, d.r_s, w, 2, &tmp, &d.rdot_s);
  }
  d.sig_psi = o.sigma_heading_deg > 0 ? o.sigma_heading_deg * kRad
                                      : std::max(noise_from_second_differences(d.psi), 0.01 * kRad);
  if (d.has_r)
    d.sig_r = o.sigma_yaw_rate_degps > 0 ? o.sigma_yaw_rate_degps * kRad
                                         : std::max(noise_from_second_differences(d.r), 0.002 * kRad);
  return d;
}

void data_start(const std::vector<Prepared>& files, DataSummary* s) {
  size_t n = 0;
  double rmax = 0.0, dmax = 0.0;
  for (const auto& d : files) {
    n += d.t.size();
    for (double v : d.r_s) rmax = std::max(rmax, std::abs(v));
    dmax = std::max(dmax, d.max_abs_delta);
  }
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd y(n);
  size_t k = 0;
  const double r3 = rmax > 0.0 ? 1.0 / (rmax * rmax * rmax) : 1.0;  // column of order 1
  for (const auto& d : files)
    for (size_t i = 0; i < d.t.size(); ++i, ++k) {
      A(k, 0) = d.delta[i];
      A(k, 1) = d.r_s[i];
      A(k, 2) = 1.0;
      A(k, 3) = d.r_s[i] * d.r_s[i] * d.r_s[i] * r3;
      y(k) = d.rdot_s[i];
    }
  const Eigen::Vector3d c = A.leftCols(3).colPivHouseholderQr().solve(y);
  double T = std::abs(c(1)) > 1e-6 ? -1.0 / c(1) : 1000.0;
  double K = c(0) * T;
  double bias_deg = std::abs(c(0)) > 1e-12 ? c(2) / c(0) * kDeg : 0.0;
  if (!std::isfinite(T) || std::abs(T) < 1.0) T = 30.0;
  if (!std::isfinite(K) || K == 0.0) K = 0.05;
  if (!std::isfinite(bias_deg) || std::abs(bias_deg) > 10.0) bias_deg = 0.0;
  s->K0 = K, s->T0 = T, s->bias0_deg = bias_deg;
  s->max_abs_yaw_rate_radps = rmax;
  s->max_abs_rudder_rad = dmax;
  s->K0_cubic = s->T0_cubic = s->p0_cubic = NAN;
  // the cubic form only where the yaw rate makes r^3 differ from r (0.05 deg/s,
  // cubic_yaw's own testability bound)
  if (!(rmax > 0.05 * kRad)) return;
  const Eigen::Vector4d q = A.colPivHouseholderQr().solve(y);
  if (!(std::abs(q(1)) > 1e-6)) return;
  const double Tc = -1.0 / q(1), Kc = q(0) * Tc, pc = q(3) * r3 / q(1);
  if (std::isfinite(Tc) && std::abs(Tc) >= 1.0 && std::isfinite(Kc) && Kc != 0.0 && std::isfinite(pc))
    s->K0_cubic = Kc, s->T0_cubic = Tc, s->p0_cubic = pc;
}

DataSummary summarise(const std::vector<Prepared>& files, const std::vector<TimeSeries>& series) {
  DataSummary s;
  data_start(files, &s);
  s.rudder_measured = !series.empty();
  s.rudder_commanded = !series.empty();
  s.speed = !series.empty();
  for (const auto& ts : series) {
    s.rudder_measured = s.rudder_measured && ts.has_rudder();
    s.rudder_commanded = s.rudder_commanded && ts.rudder_cmd_complete();
    s.speed = s.speed && ts.has_speed();
  }
  double hsum = 0;
  size_t hn = 0;
  for (const auto& d : files) {
    hsum += d.t.back() - d.t.front();
    hn += d.t.size() - 1;
    if (d.has_speed && d.u0 > 0) {
      // 2nd percentile: robust to a noisy sample
      s.speed_loss = std::max(s.speed_loss, 1.0 - order_statistic(d.speed, d.speed.size() / 50) / d.u0);
    }
  }
  if (hn) s.sample_s = hsum / static_cast<double>(hn);
  return s;
}

}  // namespace nomoto::ident_detail

namespace nomoto {

DataSummary summarise_data(const std::vector<TimeSeries>& series) {
  const Model m = Model::parse("nomoto1");
  std::vector<ident_detail::Prepared> files;
  FitOptions o;
  for (const auto& ts : series) files.push_back(ident_detail::prepare(ts, m, o));
  return ident_detail::summarise(files, series);
}

}  // namespace nomoto
