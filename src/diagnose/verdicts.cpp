// The verdicts on what the final model leaves (verdicts.hpp): each
// manoeuvre segment explained, beyond a Nomoto model, or not explained, and
// the hint of each unexplained window where the speed fell.
#include "verdicts.hpp"

#include <cmath>

#include "nomoto/core/format.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto::diagnose_detail {

void write_verdicts(const std::vector<std::string>& testable, const std::string& final_spec, Diagnosis* out) {
  Diagnosis& D = *out;
  // Where the speed fell by a quarter or more and the speed-scaled indices were tried (or are in
  // the model) but the error stays, the manoeuvre is beyond a Nomoto model.
  bool speed_in_model = false;
  std::string speed_effects;  // those in the model, else those tried
  const Model final_model = Model::parse(final_spec);
  for (const auto& x : final_model.effects())
    if (x->needs_speed()) {
      speed_in_model = true;
      speed_effects += (speed_effects.empty() ? "" : ", ") + x->name();
    }
  bool speed_tried = speed_in_model;
  if (!speed_in_model)
    for (const auto& name : testable)
      if (make_effect(name)->needs_speed()) speed_effects += (speed_effects.empty() ? "" : ", ") + name;
  for (const auto& s : D.steps)
    for (const auto& c : s.candidates) speed_tried = speed_tried || (!c.effect.empty() && make_effect(c.effect)->needs_speed());
  for (auto& u : D.unexplained)
    if (u.kind == FindingKind::kWindow && speed_tried && u.speed_loss >= 0.25)
      u.hint = "speed falls " + fmt(100 * u.speed_loss, 2) + " % here" +
               (u.segment.empty() ? std::string() : " (" + u.segment + ")") +
               " and the speed-scaled indices (" + speed_effects + ", " +
               (speed_in_model ? "in the model" : "tried, not accepted") +
               ") do not follow it: with a quarter of the speed lost the drift angle and "
               "the flow change beyond what speed-scaled indices hold; a manoeuvre beyond a Nomoto model, or "
               "one the other manoeuvres pull the model away from: diagnose it apart to tell";
  // Each segment's verdict on the final model: at the noise; beyond a Nomoto
  // model where the speed has halved (Nomoto's indices linearise about the
  // approach speed; a tight turn that halves it has drift angles far outside
  // that) and the speed-scaled indices were tried; else what the model misses.
  for (auto& R : D.residuals) {
    const double noise = std::max(R.noise_deg, D.noise_deg);
    for (auto& seg : R.segments) {
      if (!std::isfinite(seg.rms_heading_deg)) continue;
      const std::string rms = fmt(seg.rms_heading_deg, 3) + " deg";
      if (seg.rms_heading_deg <= 3.0 * noise) {
        seg.verdict_class = SegmentVerdict::kExplained;
        seg.verdict = "explained: " + rms + ", at the noise (" + fmt(noise, 2) + " deg)";
      } else if (std::isfinite(seg.speed_loss) && seg.speed_loss >= 0.5 && speed_tried) {
        seg.verdict_class = SegmentVerdict::kBeyondNomoto;
        seg.verdict = "beyond a Nomoto model: " + rms + " with the speed down " + fmt(100 * seg.speed_loss, 2) +
                      " %; speed-scaled indices (" + speed_effects + (speed_in_model ? ", in the model" : ", tried") +
                      ") do not hold the drift angle and the flow of so slow a turn";
      } else if (seg.kind == SegmentKind::kRudderReleased) {
        seg.verdict_class = SegmentVerdict::kNotExplained;
        seg.verdict = "not explained: " + rms + " after the rudder was brought back: the ship's own stability "
                      "(course-unstable: it keeps turning, a spiral loop) differs from the model's";
      } else {
        seg.verdict_class = SegmentVerdict::kNotExplained;
        seg.verdict = "not explained: " + rms + ", " + fmt(seg.rms_heading_deg / noise, 2) + " times the noise";
      }
    }
  }
  // Segments beyond a Nomoto model pull the shared indices away from the others.
  bool any_beyond = false;
  for (const auto& R : D.residuals)
    for (const auto& seg : R.segments) any_beyond = any_beyond || seg.verdict_class == SegmentVerdict::kBeyondNomoto;
  if (any_beyond)
    for (auto& R : D.residuals)
      for (auto& seg : R.segments)
        if (seg.verdict_class == SegmentVerdict::kNotExplained)
          seg.verdict += "; the segments beyond a Nomoto model pull the shared indices away from this one: "
                         "diagnose the files without them apart";
}

}  // namespace nomoto::diagnose_detail
