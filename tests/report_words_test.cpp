// The report's words (issue 39, finding 7): every effect a final model can
// hold is said in words with its fitted values (the second order's stages,
// the cubic's course stability and spiral loop, the rudder's lift, the speed
// effects, the gear's rate), and every verdict of the diagnosis.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "nomoto/model/model.hpp"
#include "nomoto/report/diagnosis_report.hpp"

namespace {
using nomoto::Diagnosis;

/// A diagnosis whose final model is `spec` with these values (in param_names order).
Diagnosis with_final(const std::string& spec, const std::vector<double>& values, std::vector<std::string> effects) {
  Diagnosis d;
  d.final.fit.model = spec;
  d.final.fit.names = nomoto::Model::parse(spec).param_names();
  d.final.fit.params = values;
  d.final.fit.stderr_.assign(values.size(), 0.01);
  d.missing_effects = std::move(effects);
  d.base.label = "nomoto1";
  d.final.label = "nomoto1+" + d.missing_effects.front();
  d.base.validation_rms_heading_deg = 8.1;
  d.final.validation_rms_heading_deg = 0.05;
  d.noise_deg = 0.05;
  return d;
}
std::string all(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}
}  // namespace

TEST(ReportWords, SecondOrderIsTwoStagesWithItsFirstOrderT) {
  const auto w = all(nomoto::in_words(with_final("nomoto2", {0.09, 45, 6, 10}, {"second_order"})));
  EXPECT_NE(w.find("two stages (second order: T1 = 45 s, T2 = 6 s, T3 = 10 s)"), std::string::npos) << w;
  EXPECT_NE(w.find("T1 + T2 - T3 = 41 s"), std::string::npos) << w;
}

TEST(ReportWords, TheCubicSaysCourseStabilityAndTheSpiralLoop) {
  // unstable: T < 0; Norrbin: 20 r' - r + 2000 r^3 = 0.05 delta; loop to 1/sqrt(n3) rad/s = 1.28 deg/s,
  // rudder half-width 2 / (3 sqrt(3) K sqrt(n3)) = 0.172 rad = 9.86 deg
  auto w = all(nomoto::in_words(with_final("nomoto1+cubic_yaw", {-0.05, -20, -2000}, {"cubic_yaw"})));
  EXPECT_NE(w.find("course-unstable"), std::string::npos) << w;
  EXPECT_NE(w.find("a turn of 1.28 deg/s to either side"), std::string::npos) << w;
  EXPECT_NE(w.find("spans rudder angles of +-9.86 deg"), std::string::npos) << w;
  w = all(nomoto::in_words(with_final("nomoto1+cubic_yaw", {0.05, 30, 500}, {"cubic_yaw"})));
  EXPECT_NE(w.find("course-stable"), std::string::npos) << w;
  EXPECT_NE(w.find("no spiral loop"), std::string::npos) << w;
}

TEST(ReportWords, TheRudderLiftTheSpeedEffectsAndTheGearsRate) {
  auto w = all(nomoto::in_words(with_final("nomoto1+nonlinear_rudder", {0.05, 30, 1.0}, {"nonlinear_rudder"})));
  // 1 - c delta^2 / 6 at 35 deg (0.611 rad): 93.8 %
  EXPECT_NE(w.find("at 35 deg 93.8 %"), std::string::npos) << w;
  w = all(nomoto::in_words(with_final("nomoto1+speed_dependence", {0.05, 30}, {"speed_dependence"})));
  EXPECT_NE(w.find("change with its speed"), std::string::npos) << w;
  w = all(nomoto::in_words(with_final("nomoto1+propeller_race", {0.05, 30, 0.3}, {"propeller_race"})));
  EXPECT_NE(w.find("propeller race feeds the rudder (a = 0.3"), std::string::npos) << w;
  w = all(nomoto::in_words(with_final("nomoto1+rudder_rate_limit", {0.05, 30, 2.3}, {"rudder_rate_limit"})));
  EXPECT_NE(w.find("at most 2.3 deg/s"), std::string::npos) << w;
  w = all(nomoto::in_words(with_final("nomoto1+sensor_delay", {0.05, 30, 1.5}, {"sensor_delay"})));
  EXPECT_NE(w.find("1.5 s late"), std::string::npos) << w;
}

TEST(ReportWords, EveryVerdictIsSaid) {
  Diagnosis d = with_final("nomoto1+rudder_bias", {0.05, 30, 0.8}, {"rudder_bias"});
  auto w = all(nomoto::verdict_words(d));
  EXPECT_NE(w.find("from 8.1 deg (nomoto1) to 0.05 deg (nomoto1+rudder_bias)"), std::string::npos) << w;
  EXPECT_NE(w.find("nothing is left unexplained"), std::string::npos) << w;
  d.untestable.push_back({"propeller_race", "the speed falls by less than 10 %"});
  d.indistinguishable.push_back({"second_order", "sensor_delay", "the same lag at these frequencies"});
  nomoto::Finding u;
  u.hint = "a periodic yaw the rudder does not explain";
  d.unexplained.push_back(u);
  w = all(nomoto::verdict_words(d));
  EXPECT_NE(w.find("not testable with these data: propeller_race (the speed falls by less than 10 %)"),
            std::string::npos) << w;
  EXPECT_NE(w.find("cannot tell second_order from sensor_delay"), std::string::npos) << w;
  EXPECT_NE(w.find("1 thing is left unexplained (the first: a periodic yaw"), std::string::npos) << w;
  d.missing_effects.clear();
  EXPECT_NE(all(nomoto::verdict_words(d)).find("no effect was accepted"), std::string::npos);
}
