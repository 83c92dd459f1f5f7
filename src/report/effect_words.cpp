// The final model's effects and the diagnosis's verdicts in the user's words
// (the report's "In words", the summary): what each accepted effect means for
// the ship, with its fitted values.
#include "nomoto/report/diagnosis_report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "nomoto/core/format.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/model/effect.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

/// The fitted value of `name` (full name), NaN if the model has none.
double value(const FitResult& f, const std::string& name) {
  for (size_t i = 0; i < f.names.size() && i < f.params.size(); ++i)
    if (f.names[i] == name) return f.params[i];
  return NAN;
}

/// An angle to a side: "0.80 deg to starboard" (positive: starboard, the
/// sign convention of the rudder and the yaw), "0 deg" below the printed precision.
std::string side(double deg) {
  if (std::abs(deg) < 0.005) return "0 deg";
  char b[64];
  std::snprintf(b, sizeof b, "%.2f deg to %s", std::abs(deg), deg > 0 ? "starboard" : "port");
  return b;
}

std::string file_stem(const std::string& f) { return std::filesystem::path(f).filename().string(); }

bool accepted(const Diagnosis& d, const std::string& effect) {
  for (const auto& e : d.missing_effects)
    if (e == effect) return true;
  return false;
}

/// Course stability from Norrbin's form of a cubic model.
std::string course_stability(const FitResult& f) {
  const NorrbinForm n = norrbin_form(f);
  if (!n.valid) return {};
  if (n.n1 < 0 && n.n3_s2 > 0) {
    // the spiral loop: delta = (-r + n3 r^3) / K is not monotone for |r| < 1/sqrt(3 n3)
    const double half_width_deg = 2.0 / (3.0 * std::sqrt(3.0) * std::abs(n.K_per_s) * std::sqrt(n.n3_s2)) * kDegPerRad;
    return "the yaw is nonlinear (Norrbin's cubic, n3 = " + cell(n.n3_s2, 3) +
           " s^2) and the ship is course-unstable: with the rudder amidships it does not hold a straight course "
           "but settles into a turn of " + cell(n.loop_yaw_rate_degps, 3) + " deg/s to either side; its spiral "
           "loop spans rudder angles of +-" + cell(half_width_deg, 3) + " deg, within which it may turn either way "
           "(whichever way it was turning), so it needs steering to go straight";
  }
  if (n.n1 > 0)
    return "the yaw is nonlinear (Norrbin's cubic, n3 = " + cell(n.n3_s2, 3) +
           " s^2) and the ship is course-stable: with the rudder amidships it comes back to a straight course, "
           "with no spiral loop; the cubic " + std::string(n.n3_s2 > 0 ? "lowers" : "raises") +
           " the turn rate a large rudder gives";
  return "the yaw is nonlinear (Norrbin's cubic): course stability undecided (" + describe(n) + ")";
}

}  // namespace

std::vector<std::string> effect_words(const Diagnosis& d) {
  std::vector<std::string> out;
  const FitResult& f = d.final.fit;
  if (f.model.empty()) return out;
  if (accepted(d, "second_order")) {
    const double T1 = value(f, "nomoto2.T1"), T2 = value(f, "nomoto2.T2"), T3 = value(f, "nomoto2.T3");
    if (std::isfinite(T1))
      out.push_back("the ship answers the rudder in two stages (second order: T1 = " + cell(T1, 4) + " s, T2 = " +
                    cell(T2, 4) + " s, T3 = " + cell(T3, 4) + " s): a first-order T of T1 + T2 - T3 = " +
                    cell(T1 + T2 - T3, 4) + " s holds for slow steering, and T2 and T3 (the sway's lag and lead) "
                    "shape the first seconds after each rudder change, which a first-order model misses");
  }
  if (accepted(d, "cubic_yaw"))
    if (const std::string s = course_stability(f); !s.empty()) out.push_back(s);
  if (accepted(d, "nonlinear_rudder")) {
    const double c = value(f, "nonlinear_rudder.c");
    auto lift = [&](double deg) { return 100 * (1 - c * std::pow(deg / kDegPerRad, 2) / 6); };
    out.push_back("the rudder's lift is not linear in its angle (c = " + cell(c, 3) +
                  " 1/rad^2; sin(delta) is c = 1, above 1 the rudder stalls): at 20 deg it gives " + cell(lift(20), 3) +
                  " %, at 35 deg " + cell(lift(35), 3) + " % of the lift a linear rudder would");
  }
  if (accepted(d, "speed_dependence"))
    out.push_back("the ship's indices change with its speed (K ~ U/U0, T ~ U0/U): it slows in the turns and answers "
                  "the rudder more slowly there; the values above are at the approach speed");
  if (accepted(d, "propeller_race"))
    out.push_back("the propeller race feeds the rudder (a = " + cell(value(f, "propeller_race.a"), 3) +
                  " of its inflow's dynamic pressure at approach speed): as the ship slows in a turn the rudder keeps "
                  "more of its force than the hull's speed alone would give it");
  if (accepted(d, "rudder_rate_limit"))
    out.push_back("the steering gear moves the rudder at most " + cell(value(f, "rudder_rate_limit.rate_degps"), 3) +
                  " deg/s: the recorded rudder is the order, and the angle lags it at each reversal");
  // an effect with no words of its own here (a plugin's): its physics
  for (const auto& e : d.missing_effects) {
    if (e == "second_order" || e == "cubic_yaw" || e == "nonlinear_rudder" || e == "speed_dependence" ||
        e == "propeller_race" || e == "rudder_rate_limit" || e == "rudder_bias" || e == "sensor_delay")
      continue;
    try {
      out.push_back(e + ": " + make_effect(e)->physics());
    } catch (const std::exception&) {
      out.push_back(e + ": an effect this nomoto does not know (a plugin not loaded)");
    }
  }
  return out;
}

std::vector<std::string> verdict_words(const Diagnosis& d) {
  std::vector<std::string> out;
  const double v = d.in_sample ? d.final.rms_heading_deg : d.final.validation_rms_heading_deg;
  const std::string what = d.in_sample ? "in-sample error" : "error on the held-out manoeuvres";
  if (d.missing_effects.empty())
    out.push_back("no effect was accepted: the base model " + d.base.label + " is as good as any this ladder tried");
  else
    out.push_back("the ladder took the " + what + " from " + cell(d.in_sample ? d.base.rms_heading_deg
                                                                              : d.base.validation_rms_heading_deg, 3) +
                  " deg (" + d.base.label + ") to " + cell(v, 3) + " deg (" + d.final.label + ")");
  if (d.unexplained.empty())
    out.push_back("nothing is left unexplained: the residual is at the heading noise (" + cell(d.noise_deg, 2) + " deg)");
  else
    out.push_back(std::to_string(d.unexplained.size()) + " thing" + (d.unexplained.size() > 1 ? "s are" : " is") +
                  " left unexplained (the first: " + d.unexplained.front().hint +
                  "): see where the final model still fails");
  for (const auto& u : d.untestable) out.push_back("not testable with these data: " + u.effect + " (" + u.reason + ")");
  for (const auto& x : d.indistinguishable)
    out.push_back("these data cannot tell " + x.a + " from " + x.b + " (" + x.reason + ")");
  return out;
}

std::vector<std::string> in_words(const Diagnosis& d, double L, double U) {
  std::vector<std::string> out;
  const FitResult& f = d.final.fit;
  if (f.model.empty()) return out;
  const Model model = Model::parse(f.model);
  const bool open = d.finalists.size() > 1;  // look-alikes the data cannot tell apart
  if (open) {
    std::string names;
    for (size_t k = 1; k < d.finalists.size(); ++k) names += (k > 1 ? ", " : "") + d.finalists[k].label;
    out.push_back("these data cannot tell " + d.final.label + " from " + names +
                  ": what follows describes the reported one, not a finding against the other; next trial: " +
                  d.next_trial.manoeuvre);
  }
  const auto index = [&](ParamRole role) {  // (by what a parameter is, never by its name)
    const auto i = model.find_role(role);
    return i && *i < f.params.size() ? static_cast<int>(*i) : -1;
  };
  // the residual helm: shared or per file
  if (const int i = index(ParamRole::kRudderBias); i >= 0) {
    int per = -1;
    for (size_t k = 0; k < f.per_file.size(); ++k)
      if (f.per_file[k] == f.names[i]) per = static_cast<int>(k);
    const std::string what = ": at indicated midships the ship turns as with that much rudder; "
                             "a residual helm (the rudder's neutral off its indicated zero, or an asymmetry of "
                             "the hull or the screw)";
    if (per < 0) {
      out.push_back("the rudder's neutral sits " + side(f.params[i]) + what);
    } else {
      out.push_back("the rudder's neutral differs from run to run" + what + ":");
      for (const auto& ff : f.files) out.push_back("  " + file_stem(ff.file) + ": " + side(ff.per_file_values[per]));
    }
  }
  if (const int i = index(ParamRole::kDelay); i >= 0 && f.params[i] >= 0.005)
    out.push_back(!d.rudder_measured
                      ? "the response lags the commanded rudder by " + cell(f.params[i], 3) +
                            " s more than the fitted gear explains: a lag of the steering gear, or a delay of the "
                            "compass or gyro; with the rudder recorded only as commanded these data cannot tell which "
                            "(record rudder_deg)"
                  : open ? "if it is this model, the heading and yaw rate are measured " + cell(f.params[i], 3) +
                             " s late (a compass or gyro filter, or the bus's latency); its look-alike above holds the "
                             "same lag in the ship or the gear"
                       : "the heading and yaw rate are measured " + cell(f.params[i], 3) +
                             " s late (a compass or gyro filter, or the bus's latency): a sensor to check");
  for (auto& w : effect_words(d)) out.push_back(std::move(w));
  if (std::isfinite(L) && std::isfinite(U) && L > 0 && U > 0) {
    const double LU = L / U;
    std::string nd;
    if (const int i = index(ParamRole::kGain); i >= 0) nd += "K' = " + cell(f.params[i] * LU, 4);
    for (ParamRole r : {ParamRole::kTimeConstant, ParamRole::kSecondTimeConstant, ParamRole::kLeadTime})
      if (const int i = index(r); i >= 0) nd += ", " + model.param_info(i).name + "' = " + cell(f.params[i] / LU, 4);
    if (!nd.empty())
      out.push_back("nondimensional (L = " + cell(L, 4) + " m, U = " + cell(U, 4) + " m/s): " + nd);
  }
  return out;
}

}  // namespace nomoto
