// Steering-gear play outside the catalog (label `hidden`): with the rudder
// recorded as the order, two degrees of backlash make the blade lag the
// order by half the play against its last motion. A per-file residual helm
// can stand in for it, taking the rudder's side in every turn and pull-out;
// the diagnosis must then say that this is no helm but the gear, never leave
// "nothing unexplained" behind per-file helms. Two ships, two plays.
#include <gtest/gtest.h>

#include <random>
#include <tuple>
#include <string>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/pilot/programme.hpp"
#include "nomoto/report/diagnosis_report.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

/// Zigzags, turns and pull-outs to both sides, the rudder column the order.
std::vector<TimeSeries> campaign(const Ship& ship, unsigned seed) {
  std::mt19937 gen(seed);
  std::vector<TimeSeries> out;
  auto keep = [&](TimeSeries ts, const std::string& name) {
    add_instrument_noise(ts, {0.05, 0.02, false}, gen);
    ts.rudder_deg = ts.rudder_cmd_deg;  // the indicator shows the order, not the blade
    ts.source = name;
    out.push_back(ts);
  };
  for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}}) {
    Hysteresis law(d * kRad, p * kRad);
    LoopOptions o;
    o.duration_s = 400;
    keep(run_law(ship, law, o).series, "zz" + std::to_string(static_cast<int>(d)) + ".csv");
  }
  for (double side : {1.0, -1.0}) {
    LoopOptions o;
    o.duration_s = 300;
    keep(run_programme(ship, StepProgramme(side * 25 * kRad, 25 / ship.gear.rate_degps), o).series,
         side > 0 ? "turn_stbd.csv" : "turn_port.csv");
    o.duration_s = 400;
    keep(run_programme(ship, TrapezoidProgramme(side * 20 * kRad, 20 / ship.gear.rate_degps, 150.0), o).series,
         side > 0 ? "pullout_stbd.csv" : "pullout_port.csv");
  }
  return out;
}

}  // namespace

TEST(HiddenBacklash, APerFileHelmThatFollowsTheRuddersSideIsSaidToBeTheGear) {
  int n = 0;
  for (const auto& [K, T, play] : {std::tuple{0.06, 35.0, 2.0}, {0.1, 20.0, 3.0}}) {
    Ship s = ship_from_args("nomoto1", {"K=" + std::to_string(K), "T=" + std::to_string(T)});
    s.gear.deadzone_deg = play;
    const Diagnosis d = diagnose(campaign(s, 60 + n));
    const std::string text = summary_text(d);
    bool per_file_helm = false;
    for (const auto& p : d.final.fit.per_file) per_file_helm = per_file_helm || p.rfind("rudder_bias.", 0) == 0;
    bool said = false;
    for (const auto& u : d.unexplained) said = said || u.kind == FindingKind::kSideFollowingHelm;
    if (per_file_helm) EXPECT_TRUE(said) << text;
    EXPECT_FALSE(d.unexplained.empty() && d.finalists.size() == 1) << "nothing unexplained behind the gear's play\n"
                                                                    << text;
    ++n;
  }
}
