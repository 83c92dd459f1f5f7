// The acceptance rule (rule.hpp): README "The rule", docs/diagnosis.md.
#include "rule.hpp"

#include <algorithm>
#include <cmath>

#include "nomoto/core/format.hpp"

namespace nomoto::diagnose_detail {

double explained_deg(double current_deg, double candidate_deg) {
  return std::sqrt(std::max(0.0, current_deg * current_deg - candidate_deg * candidate_deg));
}

double pass_below_deg(double current_deg, double noise_deg, double margin) {
  return std::min(current_deg * (1.0 - margin),
                  std::sqrt(std::max(0.0, current_deg * current_deg - noise_deg * noise_deg)));
}

bool lowers_enough(double current_deg, double candidate_deg, double noise_deg, double margin) {
  return candidate_deg < current_deg * (1.0 - margin) && explained_deg(current_deg, candidate_deg) >= noise_deg;
}

VerdictClass judge(const Evaluation& c, double current_deg, double noise_deg, double margin) {
  if (!c.valid) return VerdictClass::kNotRanked;
  if (!(c.validation_rms_heading_deg < current_deg * (1.0 - margin))) return VerdictClass::kNotBetter;
  if (explained_deg(current_deg, c.validation_rms_heading_deg) < noise_deg) return VerdictClass::kBelowNoise;
  if (c.vanishes) return VerdictClass::kVanishes;
  if (!c.significant) return VerdictClass::kNotSignificant;
  return VerdictClass::kAccepted;
}

VerdictClass judge_pair(const Evaluation& pair, const Evaluation& first_in_pair, double current_deg,
                        double noise_deg, double margin) {
  if (!pair.valid) return VerdictClass::kNotRanked;
  if (!lowers_enough(current_deg, pair.validation_rms_heading_deg, noise_deg, margin)) return VerdictClass::kNotBetter;
  if (pair.vanishes || first_in_pair.vanishes) return VerdictClass::kVanishes;
  if (!pair.significant || !first_in_pair.significant) return VerdictClass::kNotSignificant;
  return VerdictClass::kAccepted;
}

bool fails_only_on_significance(const Evaluation& c, double current_deg, double noise_deg, double margin) {
  return c.valid && !c.significant && !c.vanishes && std::isfinite(c.wald) &&
         lowers_enough(current_deg, c.validation_rms_heading_deg, noise_deg, margin);
}

Choice choose(const std::vector<Evaluation>& c, const std::vector<int>& pass, double margin) {
  Choice out;
  if (pass.empty()) return out;
  int best = pass[0];
  for (int i : pass)
    if (c[i].validation_rms_heading_deg < c[best].validation_rms_heading_deg) best = i;
  for (int i : pass)
    if (c[i].validation_rms_heading_deg * (1.0 - margin) <= c[best].validation_rms_heading_deg) out.tied.push_back(i);
  out.chosen = best;
  for (int i : out.tied) {
    const auto& a = c[i];
    const auto& b = c[out.chosen];
    if (a.added_parameters < b.added_parameters ||
        (a.added_parameters == b.added_parameters && a.validation_rms_heading_deg < b.validation_rms_heading_deg))
      out.chosen = i;
  }
  return out;
}

std::string not_identified(const FitResult& fit, const Model& m) {
  if (fit.stderr_.size() != fit.names.size()) return {};
  // the interval of the parameter with `role` reaches past zero (the words, else "")
  auto spans = [&](ParamRole role) -> std::string {
    const std::string n = m.role_name(role);
    for (size_t i = 0; i < fit.names.size(); ++i)
      if (fit.names[i] == n && !fit.fixed[i] && std::isfinite(fit.stderr_[i]) &&
          1.96 * fit.stderr_[i] > std::abs(fit.params[i]))
        return n + " = " + fmt(fit.params[i], 4) + " +- " + fmt(fit.stderr_[i], 3);
    return {};
  };
  const char* tail = " (95 % intervals spanning zero): the data do not determine them";
  // a second order's two time constants, both undetermined (they trade
  // against each other); T2 alone near zero is a second order that is
  // nearly first order, a result, and T in Norrbin's coordinates is exempt
  if (m.second_order() && !fit.norrbin) {
    const std::string t1 = spans(ParamRole::kTimeConstant), t2 = spans(ParamRole::kSecondTimeConstant);
    if (!t1.empty() && !t2.empty()) return "not identified: " + t1 + " and " + t2 + tail;
  }
  if (const std::string r = spans(ParamRole::kRudderRate); !r.empty())
    return "not identified: " + r + " (its 95 % interval spans zero): the data do not determine it";
  return {};
}

bool still_needed(double bigger_deg, double smaller_deg, double margin) {
  return bigger_deg < smaller_deg * (1.0 - margin);
}

}  // namespace nomoto::diagnose_detail
