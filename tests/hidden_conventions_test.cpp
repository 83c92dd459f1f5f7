// Conventions decided from evidence (label `hidden`): valid data of the kind
// is never refused, and data in another convention is refused naming the
// cause the evidence shows, never a neighbouring one. Every recording here is
// made in the test (seeded), across ships, manoeuvres and offsets, so no case
// passes because its numbers were seen.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/ident/recording_check.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kRad;

namespace {

struct ShipCase {
  std::string name;
  Ship ship;
};

std::vector<ShipCase> ships() {
  return {{"stable first order", ship_from_args("nomoto1", {"K=0.06", "T=35"})},
          {"quick small ship", ship_from_args("nomoto1", {"K=0.2", "T=8"})},
          {"second order", ship_from_args("nomoto2", {"K=0.09", "T1=45", "T2=6", "T3=10"})},
          {"course-unstable with a cubic",
           ship_from_args("nomoto1+cubic_yaw", {"K=-0.05", "T=-40", "cubic_yaw.p=-82000", "allow_unstable=true"})},
          {"Fujino's unstable ship", load_ship(test::ship_path("fujino_unstable_nonlinear.toml"))}};
}

/// A zigzag delta/psi of `ship`, noisy (seeded); the recorded rudder (and
/// command) shifted by `centre_deg`: a helm about a neutral rudder off zero,
/// as an autopilot holding against a residual helm of -centre_deg steers.
TimeSeries zigzag(const Ship& ship, double delta, double psi, double centre_deg, unsigned seed,
                  double duration = 500) {
  Hysteresis law(delta * kRad, psi * kRad);
  LoopOptions o;
  o.duration_s = duration;
  o.heading0_deg = 30.0;
  TimeSeries ts = run_law(ship, law, o).series;
  std::mt19937 gen(seed);
  add_instrument_noise(ts, {0.05, 0.02, false}, gen);
  for (auto& d : ts.rudder_deg) d += centre_deg;
  for (auto& d : ts.rudder_cmd_deg) d += centre_deg;
  ts.source = "zz" + std::to_string(static_cast<int>(delta)) + "_" + std::to_string(psi) + ".csv";
  return ts;
}

std::string refusal(const TimeSeries& ts) {
  try {
    check_recording_units(ts);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST(HiddenConventions, ValidZigzagsOfEveryKindAreReadAndNeverRefused) {
  // modified zigzags down to psi*/delta* = 1/35 and Kempf's, stable and
  // unstable ships, the helm's centre off zero up to 1.5 deg either way,
  // with and without a yaw-rate column
  int n = 0;
  unsigned seed = 100;
  for (const auto& s : ships())
    for (const auto& [d, p] : {std::pair{5.0, 1.0}, {10.0, 1.0}, {20.0, 1.0}, {35.0, 1.0}, {10.0, 10.0}, {20.0, 5.0}})
      for (double c : {-1.5, -1.1, 0.0, 0.7}) {
        TimeSeries ts = zigzag(s.ship, d, p, c, ++seed);
        for (int yaw = 0; yaw < 2; ++yaw) {
          if (yaw == 1) ts.yaw_rate_degps.clear();
          const std::string what = s.name + ", " + ts.source + ", centre " + std::to_string(c) +
                                   (yaw ? " without yaw rate" : "");
          EXPECT_EQ(refusal(ts), "") << what;
          ++n;
        }
        // the zigzag is read about its centre: delta0 and psi* as steered
        // (where the gear reaches its plateau before the relay reverses it:
        // at 2.32 deg/s a 35 deg reversal takes 30 s, longer than a quick
        // ship's swing through 1 deg)
        if (p == 1.0 && d >= 20.0) continue;
        try {
          const ZigzagResult z = analyse_zigzag(ts);
          EXPECT_NEAR(z.delta0_deg, d, 0.05 * d) << s.name << " " << ts.source << " centre " << c << "\n" << z.report();
          EXPECT_NEAR(z.rudder_center_deg, c, 0.1) << s.name << " " << ts.source << "\n" << z.report();
          EXPECT_NEAR(z.psi_star_deg, p, 0.25 * p + 0.15) << s.name << " " << ts.source << " centre " << c << "\n"
                                                          << z.report();
        } catch (const std::exception& e) {
          ADD_FAILURE() << s.name << " " << ts.source << " centre " << c << ": " << e.what();
        }
      }
  EXPECT_EQ(n, 5 * 6 * 4 * 2);
}

TEST(HiddenConventions, AHeadingInRadiansIsStillRefusedAsRadians) {
  unsigned seed = 200;
  for (const auto& s : ships())
    for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}, {15.0, 15.0}, {15.0, 5.0}}) {
      TimeSeries ts = zigzag(s.ship, d, p, 0.0, ++seed);
      for (auto& h : ts.heading_deg) h *= kRad;
      EXPECT_TRUE(has(refusal(ts), "heading_deg looks like radians")) << s.name << " " << ts.source << ": "
                                                                      << refusal(ts);
      for (auto& r : ts.yaw_rate_degps) r *= kRad;  // both in radians: the relay's psi* tells
      EXPECT_TRUE(has(refusal(ts), "looks like radians")) << s.name << " " << ts.source << ": " << refusal(ts);
    }
}

TEST(HiddenConventions, TimeInMillisecondsIsSaidToBeMillisecondsNotRadians) {
  unsigned seed = 300;
  for (const auto& s : ships())
    for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}, {5.0, 1.0}}) {
      TimeSeries ts = zigzag(s.ship, d, p, 0.0, ++seed);
      for (auto& t : ts.t_s) t *= 1000.0;
      const std::string why = refusal(ts);
      EXPECT_TRUE(has(why, "t_s looks like milliseconds")) << s.name << " " << ts.source << ": " << why;
      EXPECT_FALSE(has(why, "radians")) << why;
    }
}

TEST(HiddenConventions, AReversedRudderSignIsRefusedNamingTheColumnForStableAndUnstableShips) {
  unsigned seed = 400;
  for (const auto& s : ships())
    for (const auto& [d, p] : {std::pair{10.0, 10.0}, {20.0, 20.0}, {5.0, 1.0}})
      for (int measured = 0; measured < 2; ++measured) {
        TimeSeries ts = zigzag(s.ship, d, p, 0.0, ++seed);
        if (!measured) ts.rudder_deg.clear();
        for (auto& x : ts.rudder_deg) x = -x;
        for (auto& x : ts.rudder_cmd_deg) x = -x;
        const std::string why = refusal(ts);
        EXPECT_TRUE(has(why, measured ? "column rudder_deg turns the ship the wrong way"
                                      : "column rudder_cmd_deg turns the ship the wrong way"))
            << s.name << " " << ts.source << ": " << why;
      }
}

TEST(HiddenConventions, InACampaignTheReversedFileIsNamed) {
  const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=35"});
  std::vector<TimeSeries> files = {zigzag(s, 10, 10, 0, 1), zigzag(s, 20, 20, 0, 2), zigzag(s, 15, 5, 0, 3)};
  files[1].source = "the_reversed_one.csv";
  for (auto& x : files[1].rudder_deg) x = -x;
  for (auto& x : files[1].rudder_cmd_deg) x = -x;
  try {
    check_campaign(files);
    ADD_FAILURE() << "a campaign with a reversed file passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has(e.what(), "the_reversed_one.csv")) << e.what();
    EXPECT_TRUE(has(e.what(), "wrong way")) << e.what();
  }
}

TEST(HiddenConventions, SemicolonAndTabSeparatedFilesAreReadAsTheCommaOnesAndSaySo) {
  const TimeSeries ts = zigzag(ship_from_args("nomoto1", {"K=0.06", "T=35"}), 10, 10, 0, 5, 120);
  const std::string csv = to_csv(ts);
  const TimeSeries ref = parse_csv(csv, "comma.csv");
  for (const auto& [sep, decimal_comma] : {std::pair{';', true}, {';', false}, {'\t', false}}) {
    std::string text = csv;
    for (char& ch : text) {
      if (ch == ',') ch = sep;
      else if (ch == '.' && decimal_comma) ch = ',';
    }
    const TimeSeries got = parse_csv(text, "other.csv");
    ASSERT_EQ(got.size(), ref.size());
    EXPECT_EQ(got.heading_deg, ref.heading_deg);
    EXPECT_EQ(got.rudder_deg, ref.rudder_deg);
    EXPECT_EQ(got.t_s, ref.t_s);
    ASSERT_FALSE(got.notes.empty());
    EXPECT_TRUE(has(got.notes[0], "separator")) << got.notes[0];
  }
}

TEST(HiddenConventions, ANearMissColumnAndASubstitutedRudderAreSaid) {
  const TimeSeries ts = zigzag(ship_from_args("nomoto1", {"K=0.06", "T=35"}), 10, 10, 0, 6, 120);
  std::string csv = to_csv(ts);
  for (const auto& [right, wrong] :
       {std::pair{"yaw_rate_degps", "yaw_rate_dgps"}, {"yaw_rate_degps", "Yaw_Rate_degps"}, {"speed_mps", "speed_ms"}}) {
    std::string text = csv;
    const size_t at = text.find(right);
    if (at == std::string::npos) continue;
    text.replace(at, std::string(right).size(), wrong);
    const TimeSeries got = parse_csv(text, "near.csv");
    bool said = false;
    for (const auto& n : got.notes) said = said || (has(n, wrong) && has(n, std::string("did you mean ") + right));
    EXPECT_TRUE(said) << wrong;
  }
  // no rudder_deg: the command stands in, and that is said
  TimeSeries cmd_only = ts;
  cmd_only.rudder_deg.clear();
  const TimeSeries got = parse_csv(to_csv(cmd_only), "cmd.csv");
  bool said = false;
  for (const auto& n : got.notes) said = said || has(n, "rudder_cmd_deg drives the models");
  EXPECT_TRUE(said);
}

TEST(HiddenConventions, TheSameManoeuvreInOtherBytesIsStillTheSameManoeuvre) {
  const Ship s = ship_from_args("nomoto1", {"K=0.06", "T=35"});
  TimeSeries a = zigzag(s, 10, 10, 0, 7), b = a, c = zigzag(s, 20, 20, 0, 8);
  a.source = "a.csv", b.source = "b.csv", c.source = "c.csv";
  for (auto& h : b.heading_deg) h += 90.0;  // another initial course
  for (auto& t : b.t_s) t += 1000.0;        // another clock
  try {
    check_campaign({a, c, b});
    ADD_FAILURE() << "the same manoeuvre twice passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has(e.what(), "a.csv and b.csv")) << e.what();
  }
  EXPECT_NO_THROW(check_campaign({a, c}));
}
