#include "nomoto/report/json.hpp"

#include "nomoto/core/units.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

namespace nomoto {

using nlohmann::json;

json num_or_null(double v) { return std::isfinite(v) ? json(v) : json(); }

json params_by_block(const std::vector<std::string>& names, const std::vector<double>& values) {
  json j = json::object();
  for (size_t i = 0; i < names.size(); ++i) {
    const auto dot = names[i].find('.');
    j[names[i].substr(0, dot)][names[i].substr(dot + 1)] = num_or_null(values[i]);
  }
  return j;
}

json to_json(const FileFit& f) {
  return {{"file", f.file},
          {"rms_heading_deg", num_or_null(f.rms_heading_deg)},
          {"sim_rms_heading_deg", num_or_null(f.sim_rms_heading_deg)},
          {"pred_rms_heading_deg", num_or_null(f.pred_rms_heading_deg)},
          {"samples", f.samples},
          {"initial_state", {{"heading_deg", num_or_null(f.psi0_deg)}, {"yaw_rate_degps", num_or_null(f.r0_degps)}}}};
}

json fit_params_json(const FitResult& r, bool errors) {
  json j = params_by_block(r.names, errors ? r.stderr_ : r.params);
  for (size_t k = 0; k < r.per_file.size(); ++k) {
    const auto dot = r.per_file[k].find('.');
    const std::string block = r.per_file[k].substr(0, dot), key = r.per_file[k].substr(dot + 1);
    for (const auto& f : r.files) {
      const std::string file = std::filesystem::path(f.file).filename().string();
      const auto& v = errors ? f.per_file_stderr : f.per_file_values;
      if (k < v.size()) j[block][key + "@" + file] = num_or_null(v[k]);
    }
  }
  return j;
}

json covariance_json(const FitResult& r) {
  const size_t n = r.names.size();
  if (r.covariance.size() != n * n || n == 0) return json();
  json m = json::array();
  for (size_t a = 0; a < n; ++a) {
    json row = json::array();
    for (size_t b = 0; b < n; ++b) row.push_back(num_or_null(r.covariance[a * n + b]));
    m.push_back(row);
  }
  return {{"names", r.names}, {"matrix", m}};
}

json to_json(const FitResult& r) {
  json pf = json::array();
  for (const auto& f : r.files) pf.push_back(to_json(f));
  return {{"model", r.model},
          {"covariance", covariance_json(r)},
          {"params", fit_params_json(r, false)},
          {"stderr", fit_params_json(r, true)},
          {"per_file_params", r.per_file},
          {"stderr_inflation", num_or_null(r.stderr_inflation)},
          {"rms_heading_deg", num_or_null(r.rms_heading_deg)},
          {"sim_rms_heading_deg", num_or_null(r.sim_rms_heading_deg)},
          {"pred_rms_heading_deg", num_or_null(r.pred_rms_heading_deg)},
          {"per_file", pf},
          {"converged", r.converged},
          {"iterations", r.iterations},
          {"simulations", r.simulations},
          {"termination", r.termination},
          {"shooting", to_string(r.shooting)},
          {"segment_s", r.segment_s}};
}

json to_json(const ZigzagResult& z, const std::string& file, double length, double U) {
  json lines = json::array();
  for (const auto& l : z.lines) {
    json j = {{"eq", l.eq}, {"T", num_or_null(l.T)}};
    if (std::isfinite(l.K)) j["K"] = l.K;
    lines.push_back(j);
  }
  json j = {{"file", file},
            {"K", num_or_null(z.K)},
            {"T", num_or_null(z.T)},
            {"modified", z.modified},
            {"delta0_deg", num_or_null(z.delta0_deg)},
            {"psi_star_deg", num_or_null(z.psi_star_deg)},
            {"t1_s", num_or_null(z.times.t1)},
            {"reversals_s", z.times.reversals},
            {"extremes_s", z.times.extremes_t},
            {"extremes_deg", z.times.extremes_deg},
            {"zero_crossings_s", z.times.zeros_t},
            {"K_te", num_or_null(z.K_te)},
            {"T_te", num_or_null(z.T_te)},
            {"K_mean", num_or_null(z.K_mean)},
            {"T_mean", num_or_null(z.T_mean)},
            {"lines", lines},
            {"overshoots_deg", z.overshoots_deg},
            {"overshoot_times_s", z.overshoot_times_s},
            {"residual_helm",
             {{"rate_degps", num_or_null(z.residual_rate_degps)},
              {"detected", z.residual_detected},
              {"helm_deg", num_or_null(z.residual_helm_deg)},
              {"K", num_or_null(z.K_corrected)},
              {"T", num_or_null(z.T_corrected)}}}};
  if (!z.correction_warning.empty()) j["residual_helm"]["warning"] = z.correction_warning;
  if (z.modified) {
    j["K_star"] = num_or_null(z.K);
    j["T_star"] = num_or_null(z.T);
  }
  if (std::isfinite(length) && std::isfinite(U) && U > 0) {
    j["K_nd"] = num_or_null(z.K * length / U);
    j["T_nd"] = num_or_null(z.T * U / length);
  }
  return j;
}

json to_json(const FrequencyPoint& p) {
  return {{"omega", p.omega}, {"gain", p.gain()}, {"phase_deg", p.phase_deg()}, {"source", p.source}, {"file", p.file}};
}

json to_json(const Indices& ix) { return {{"K", ix.K}, {"T1", ix.T1}, {"T2", ix.T2}, {"T3", ix.T3}}; }

json to_json(const NondimIndices& ix) {
  return {{"T1_nd", ix.T1}, {"T2_nd", ix.T2}, {"T3_nd", ix.T3}, {"K_nd", ix.K}};
}

json to_json(const DfRoot& r, double L_over_U) {
  return {{"amplitude_rad", r.amplitude},
          {"omega", r.omega},
          {"omega_nd", num_or_null(r.omega * L_over_U)},
          {"stable", r.stable}};
}

json to_json(const SimulatedCycle& c, double L_over_U) {
  if (!c.found) return nullptr;
  return {{"amplitude_rad", c.amplitude_rad},
          {"omega", c.omega},
          {"omega_nd", num_or_null(c.omega * L_over_U)},
          {"K_star", num_or_null(c.K_star)},
          {"T_star", num_or_null(c.T_star)}};
}

json to_json(const KStarPoint& k) {
  return {{"ratio", k.ratio}, {"K_star", num_or_null(k.K_star)}, {"T_star", num_or_null(k.T_star)}};
}

json to_json(const SegmentError& s) {
  return {{"kind", to_string(s.kind)},
          {"t0_s", num_or_null(s.t0_s)},
          {"t1_s", num_or_null(s.t1_s)},
          {"rms_heading_deg", num_or_null(s.rms_heading_deg)},
          {"max_heading_deg", num_or_null(s.max_heading_deg)},
          {"speed_loss", num_or_null(s.speed_loss)}};
}

json to_json(const Comparison& c) {
  json files = json::array();
  for (const auto& f : c.files) {
    json segs = json::array();
    for (const auto& s : f.segments) {
      json j = to_json(s);
      j["samples"] = s.samples;
      segs.push_back(j);
    }
    files.push_back({{"file", f.file},
                     {"samples", f.samples},
                     {"rms_heading_deg", num_or_null(f.rms_heading_deg)},
                     {"max_heading_deg", num_or_null(f.max_heading_deg)},
                     {"fit_percent", num_or_null(f.fit_percent)},
                     {"initial_state", {{"heading_deg", num_or_null(f.psi0_deg)}, {"yaw_rate_degps", num_or_null(f.r0_degps)}}},
                     {"segments", segs}});
  }
  return {{"model", c.model},
          {"params", params_by_block(c.names, c.params)},
          {"rms_heading_deg", num_or_null(c.rms_heading_deg)},
          {"per_file", files}};
}

void write_json(const json& j, const std::string& out) {
  if (out.empty()) return;
  if (out == "-") {
    std::cout << j.dump(2) << "\n" << std::flush;
    return;
  }
  std::ofstream f(out);
  if (!f) throw std::runtime_error("cannot write " + out + ": " + std::strerror(errno));
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("cannot write " + out);
}

nlohmann::json to_json(const StabilityReport& r, const std::string& law) {
  nlohmann::json jc = nlohmann::json::array();
  for (const auto& c : r.cycles) jc.push_back(to_json(c));
  nlohmann::json j;
  j["law"] = law;
  j["cycles"] = jc;
  j["simulated"] = to_json(r.simulated);
  j["simulation"] = {{"offset_deg", r.simulated_offset_deg}, {"duration_s", r.duration_s}};
  j["notes"] = r.notes;
  j["agreement"] = to_json(r.agreement);
  return j;
}

nlohmann::json to_json(const KeepMetrics& m) {
  return {{"rms_heading_deg", m.rms_heading_deg},
          {"max_heading_deg", m.max_heading_deg},
          {"rms_rudder_deg", m.rms_rudder_deg},
          {"reversals_per_min", m.reversals_per_min},
          {"rudder_travel_deg_per_h", m.rudder_travel_deg_per_h},
          {"rate_limited_frac", m.rate_limited_frac}};
}

nlohmann::json to_json(const PredictedCycle& c) {
  return {{"amplitude_deg", c.amplitude_rad / kRad},
          {"omega_radps", c.omega},
          {"period_s", c.period_s},
          {"stable", c.stable},
          {"input_amplitude_deg", c.x_amplitude / kRad}};
}

nlohmann::json to_json(const SimulatedOscillation& s) {
  return {{"amplitude_deg", s.amplitude_deg}, {"period_s", num_or_null(s.period_s)}};
}

nlohmann::json to_json(const Agreement& a) { return {{"agrees", a.agrees}, {"reason", a.reason}}; }

nlohmann::json nondimensional_json(const FitResult& f, double length_m, double speed_mps) {
  const double L_U = length_m / speed_mps;
  nlohmann::json nd = {{"length_m", length_m}, {"speed_mps", speed_mps}};
  const Model model = Model::parse(f.model);
  auto at = [&](ParamRole role) -> const double* {
    const auto i = model.find_role(role);
    return i && *i < f.params.size() ? &f.params[*i] : nullptr;
  };
  if (const double* K = at(ParamRole::kGain)) nd["K_nd"] = *K * L_U;
  if (const double* T = at(ParamRole::kTimeConstant)) {
    nd["T_nd"] = *T / L_U;
    if (model.second_order()) nd["T1_nd"] = *T / L_U;
  }
  if (const double* T2 = at(ParamRole::kSecondTimeConstant)) nd["T2_nd"] = *T2 / L_U;
  if (const double* T3 = at(ParamRole::kLeadTime)) nd["T3_nd"] = *T3 / L_U;
  return nd;
}

nlohmann::json to_json(const FittedModel& m, const std::string& path) { return {{"file", path}, {"kind", m.kind}}; }

}  // namespace nomoto
