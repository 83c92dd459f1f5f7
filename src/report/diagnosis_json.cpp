#include "nomoto/report/diagnosis_json.hpp"

#include <cmath>
#include <functional>

#include "nomoto/report/json.hpp"

namespace nomoto {

using nlohmann::json;

json to_json(const Evaluation& e) {
  json files = json::array();
  for (size_t f = 0; f < e.fit.files.size(); ++f) {
    const auto& ff = e.fit.files[f];
    json j = {{"file", ff.file},
              {"samples", ff.samples},
              {"rms_heading_deg", num_or_null(ff.sim_rms_heading_deg)}};
    if (f < e.validation_file_rms_deg.size())
      j["validation_rms_heading_deg"] = num_or_null(e.validation_file_rms_deg[f]);
    files.push_back(j);
  }
  json j = {{"model", e.model},
            {"label", e.label},
            {"params", fit_params_json(e.fit, false)},
            {"stderr", fit_params_json(e.fit, true)},
            {"per_file_params", e.per_file},
            {"rms_heading_deg", num_or_null(e.rms_heading_deg)},
            {"validation_rms_heading_deg",
             e.validation_stopped ? json(nullptr) : num_or_null(e.validation_rms_heading_deg)},
            {"files", files},
            {"valid", e.valid},
            {"status", e.status},
            {"added_parameters", e.added_parameters},
            {"fits", e.fits},
            {"fit", {{"converged", e.fit.converged},
                     {"termination", e.fit.termination},
                     {"shooting", to_string(e.fit.shooting)},
                     {"iterations", e.fit.iterations},
                     {"stderr_inflation", num_or_null(e.fit.stderr_inflation)}}}};
  j["fit"]["coordinates"] = e.fit.norrbin ? "norrbin" : "nomoto";
  if (e.validation_stopped) {  // it could not pass: the held-out fits stopped, the error is a lower bound
    j["validation_stopped"] = true;
    j["validation_at_least_deg"] = num_or_null(e.validation_rms_heading_deg);
    j["validation_files_done"] = e.validation_files_done;
  }
  if (const NorrbinForm n = norrbin_form(e.fit); n.valid)
    j["norrbin"] = {{"n1", n.n1},
                    {"T_s", num_or_null(n.T_s)},
                    {"K_per_s", num_or_null(n.K_per_s)},
                    {"n3_s2", num_or_null(n.n3_s2)},
                    {"course_unstable", n.n1 < 0},
                    {"loop_yaw_rate_degps", num_or_null(n.loop_yaw_rate_degps)}};
  if (!e.effect.empty()) {
    j["effect"] = e.effect;
    j["form"] = e.form;
    j["accepted"] = e.accepted;
    j["verdict"] = e.verdict;
    j["significance"] = {{"wald", num_or_null(e.wald)},
                         {"threshold", num_or_null(e.wald_threshold)},
                         {"significant", e.significant}};
  }
  return j;
}

json to_json(const Finding& f) {
  json j = {{"kind", to_string(f.kind)}, {"hint", f.hint}};
  if (f.kind == FindingKind::kPeriodic || f.kind == FindingKind::kManoeuvreHarmonic) {
    j["period_s"] = num_or_null(f.period_s);
    j["amplitude_deg"] = num_or_null(f.amplitude_deg);
    j["power_ratio"] = num_or_null(f.power_ratio);
    if (f.kind == FindingKind::kManoeuvreHarmonic) {
      j["file"] = f.file;
      j["harmonic"] = f.harmonic;
      j["manoeuvre_period_s"] = num_or_null(f.manoeuvre_period_s);
    }
  } else if (f.kind == FindingKind::kWindow) {
    j["file"] = f.file;
    j["t0_s"] = num_or_null(f.t0_s);
    j["t1_s"] = num_or_null(f.t1_s);
    j["speed_loss"] = num_or_null(f.speed_loss);
    j["segment"] = f.segment;
    j["rms_deg"] = num_or_null(f.rms_deg);
  } else if (f.kind == FindingKind::kCorrelation) {
    j["regressor"] = f.regressor;
    j["correlation"] = num_or_null(f.correlation);
    j["significant"] = f.significant;
  } else if (f.kind == FindingKind::kSensorDrift) {
    j["file"] = f.file;
    j["rate_degps"] = num_or_null(f.rate_degps);
    j["over_record_deg"] = num_or_null(f.rms_deg);
  } else if (f.kind == FindingKind::kResidual) {
    j["rms_deg"] = num_or_null(f.rms_deg);
    j["noise_deg"] = num_or_null(f.amplitude_deg);
  }
  return j;
}

json to_json(const Diagnosis& d) {
  json ladder = json::array();
  for (const auto& s : d.steps)
    for (const auto& c : s.candidates) {
      json j = to_json(c);
      j["from"] = s.from;
      j["backward"] = s.backward;
      ladder.push_back(j);
    }
  json untestable = json::array();
  for (const auto& u : d.untestable) untestable.push_back({{"effect", u.effect}, {"reason", u.reason}});
  json indist = json::array();
  for (const auto& x : d.indistinguishable) indist.push_back({{"chosen", x.a}, {"other", x.b}, {"reason", x.reason}});
  json branches = json::array();
  for (const auto& b : d.branches)
    branches.push_back({{"step", b.step},
                        {"took", b.took},
                        {"instead_of", b.instead_of},
                        {"final", b.final_label},
                        {"final_validation_rms_heading_deg", num_or_null(b.final_validation_rms_deg)},
                        {"free_parameters", b.free_parameters},
                        {"missing_effects", b.missing_effects},
                        {"fits", b.fits},
                        {"chosen", b.chosen},
                        {"why", b.why}});
  json unexplained = json::array();
  for (const auto& f : d.unexplained) unexplained.push_back(to_json(f));
  json corr = json::array();
  for (const auto& f : d.correlations) corr.push_back(to_json(f));
  json files = json::array();
  for (const auto& r : d.residuals) {
    json segs = json::array();
    for (const auto& s : r.segments) {
      json j = to_json(s);
      j["verdict"] = s.verdict;
      segs.push_back(j);
    }
    files.push_back({{"file", r.file},
                     {"rms_heading_deg", num_or_null(r.rms_deg)},
                     {"noise_deg", num_or_null(r.noise_deg)},
                     {"segments", segs}});
  }
  json path = json::array();
  for (const auto& e : d.accepted_path)
    path.push_back({{"model", e.label}, {"validation_rms_heading_deg", num_or_null(e.validation_rms_heading_deg)}});
  json finalists = json::array();
  for (const auto& f : d.finalists) finalists.push_back(to_json(f));
  json next = nullptr;
  if (!d.next_trial.manoeuvre.empty())
    next = {{"manoeuvre", d.next_trial.manoeuvre},
            {"separation_noise", num_or_null(d.next_trial.separation_noise)},
            {"duration_s", num_or_null(d.next_trial.duration_s)},
            {"models", d.next_trial.models}};
  json out = {{"schema", "nomoto.diagnosis/1"},
          {"held_out", !d.in_sample},
          {"inputs", d.inputs},
          {"base", to_json(d.base)},
          {"ladder", ladder},
          {"missing_effects", d.missing_effects},
          {"final", to_json(d.final)},
          {"path", path},
          {"untestable", untestable},
          {"indistinguishable", indist},
          {"branches", branches},
          {"finalists", finalists},
          {"next_trial", next},
          {"unexplained", unexplained},
          {"correlations", corr},
          {"files", files},
          {"noise_deg", num_or_null(d.noise_deg)},
          {"campaign",
           {{"max_abs_rudder_deg", num_or_null(d.max_abs_rudder_deg)},
            {"max_abs_yaw_rate_degps", num_or_null(d.max_abs_yaw_rate_degps)}}},
          {"residual_rms_heading_deg", num_or_null(d.residual_rms_deg)},
          {"stderr_method", d.stderr_method},
          {"rule", d.rule},
          {"fits", d.fits}};
  out["final"]["covariance"] = covariance_json(d.final.fit);  // (the final model's alone: imo draws from it)
  if (d.in_sample) {
    // one file: nothing was held out, so there is no validation error; the
    // in-sample error the ladder judged on is rms_heading_deg
    std::function<void(json&)> blank = [&](json& j) {
      if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
          if (it.key() == "validation_rms_heading_deg") *it = nullptr;
          else blank(*it);
        }
      } else if (j.is_array()) {
        for (auto& x : j) blank(x);
      }
    };
    blank(out);
    out["validation"] = "impossible: one manoeuvre, none held out; judged on the in-sample error (rms_heading_deg)";
  }
  return out;
}

}  // namespace nomoto
