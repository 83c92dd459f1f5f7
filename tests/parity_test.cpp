// Parity: a lockstep run over LCM (nomoto-ship, nomoto-gear, nomoto-pilot,
// nomoto-record as real processes) gives exactly the in-process run's CSV,
// heading, yaw rate, rudder and command to their printed precision (6
// decimals), for every ship file in ships/ (the derivative files excluded),
// every law and every option the ship process reproduces: gear lag, dead zone,
// sensor delay, rudder bias, cubic yaw, phase lead, a setpoint, a PID course
// change beyond the gear's travel. Each case runs in its own private network
// namespace (ctest launches this binary through scripts/netns-run).
#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <stdlib.h>

#include "nomoto/io/csv.hpp"
#include "proc_util.hpp"
#include "test_util.hpp"

namespace {

using nomoto::test::Proc;
const std::string kBin = NOMOTO_BIN_DIR;

struct Case {
  const char* name;
  const char* ship;
  std::vector<std::string> args;  ///< model, options and law
};

std::ostream& operator<<(std::ostream& o, const Case& c) { return o << c.name; }

/// A scratch folder removed when the test ends, passed or failed.
struct Scratch {
  std::filesystem::path dir;
  explicit Scratch(const std::string& name) {
    // fresh (mkdtemp): never what an earlier run with the same pid left
    std::string t = (std::filesystem::temp_directory_path() / ("nomoto_parity_" + name + "_XXXXXX")).string();
    if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp " + t);
    dir = t;
  }
  ~Scratch() { std::filesystem::remove_all(dir); }
  std::string operator()(const std::string& f) const { return (dir / f).string(); }
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"fujino_stable_modified_zigzag_phase_lead", "fujino_table2_stable.toml",
       {"--law", "hysteresis", "--delta", "10", "--psi", "5", "--gamma", "0.5", "--td", "20"}},
      {"fujino_unstable_modified_zigzag_phase_lead", "fujino_table2_unstable.toml",
       {"--law", "hysteresis", "--delta", "5", "--psi", "1", "--gamma", "0.3", "--td", "30"}},
      {"fujino_unstable_cubic_modified_zigzag", "fujino_unstable_nonlinear.toml",
       {"--law", "hysteresis", "--delta", "5", "--psi", "2"}},
      {"freighter_sensor_delay_zigzag", "nomoto_freighter.toml",  // before the shared Sensors: 16 deg apart
       {"--model", "nomoto2+sensor_delay", "--param", "sensor_delay.delay_s=3", "--law", "hysteresis", "--delta",
        "10", "--psi", "10"}},
      {"ship_a_gear_lag_zigzag", "nomoto_ship_a.toml",
       {"--param", "gear.lag_s=2", "--law", "hysteresis", "--delta", "10", "--psi", "10"}},
      {"bulk_pid_course_change_120", "nomoto_table1_bulk_152m_ballast.toml",
       {"--law", "pid", "--setpoint", "120", "--kp", "1.5", "--ki", "0.002", "--kd", "30"}},
      {"coaster_deadband_lowpass_setpoint", "nomoto_table1_coaster_44m_ballast.toml",
       {"--law", "deadband", "--band", "1", "--gain", "1", "--lowpass", "5", "--setpoint", "15"}},
      {"fishcarrier_dead_zone_pid", "nomoto_table1_fishcarrier_67m_ballast.toml",
       {"--param", "gear.deadzone_deg=0.5", "--law", "pid", "--setpoint", "10", "--kp", "2", "--ki", "0.01", "--kd",
        "10"}},
      {"freighter114_rudder_bias_zigzag", "nomoto_table1_freighter_114m_ballast.toml",
       {"--model", "nomoto1+rudder_bias", "--param", "rudder_bias.bias_deg=1", "--law", "hysteresis", "--delta", "20",
        "--psi", "20"}},
      {"freighter132_cubic_zigzag", "nomoto_table1_freighter_132m_ballast.toml",
       {"--model", "nomoto1+cubic_yaw", "--param", "cubic_yaw.p=500", "--law", "hysteresis", "--delta", "20", "--psi",
        "20"}},
      {"tanker201f_nonlinear_rudder_zigzag_35", "nomoto_table1_tanker_201m_full.toml",
       {"--model", "nomoto1+nonlinear_rudder", "--param", "nonlinear_rudder.c=1.5", "--law", "hysteresis", "--delta",
        "35", "--psi", "20"}},
      {"freighter145_deadband_setpoint", "nomoto_table1_freighter_145m_full.toml",
       {"--law", "deadband", "--band", "0.5", "--gain", "2", "--setpoint", "-20"}},
      {"tanker167_lag_dead_zone_pid", "nomoto_table1_tanker_167m_full.toml",
       {"--param", "gear.lag_s=1.5", "--param", "gear.deadzone_deg=0.3", "--law", "pid", "--setpoint", "30", "--kp",
        "1.5", "--ki", "0.002", "--kd", "30"}},
      {"tanker181_zigzag_10", "nomoto_table1_tanker_181m_full.toml",
       {"--law", "hysteresis", "--delta", "10", "--psi", "10"}},
      {"tanker201b_modified_zigzag", "nomoto_table1_tanker_201m_ballast.toml",
       {"--law", "hysteresis", "--delta", "10", "--psi", "5"}},
      {"tanker201f_zigzag_20", "nomoto_table1_tanker_201m_full.toml",
       {"--law", "hysteresis", "--delta", "20", "--psi", "20"}},
      {"whaler42_sensor_delay_pid", "nomoto_table1_whaler_42m_arrival.toml",
       {"--model", "nomoto1+sensor_delay", "--param", "sensor_delay.delay_s=0.7", "--law", "pid", "--setpoint", "20",
        "--kp", "2", "--ki", "0.01", "--kd", "4"}},
      {"whaler46_bias_cubic_lag_deadband", "nomoto_table1_whaler_46m_arrival.toml",
       {"--model", "nomoto1+rudder_bias+cubic_yaw", "--param", "rudder_bias.bias_deg=-0.5", "--param",
        "cubic_yaw.p=5", "--param", "gear.lag_s=0.5", "--law", "deadband", "--band", "1", "--gain", "1.5",
        "--lowpass", "2", "--setpoint", "25"}},
      // a seaway: waves, wind with gusts and sensor noise, drawn by the ship process as in process
      {"freighter_pid_in_a_seaway", "nomoto_freighter.toml",
       {"--law", "pid", "--setpoint", "10", "--kp", "1.5", "--ki", "0.002", "--kd", "30", "--sea",
        "rms_deg=2,omega=0.6,zeta=0.1,seed=7", "--wind", "steady_deg=1,gust_rms_deg=0.5,gust_tau_s=20",
        "--sensor-noise", "heading_deg=0.1,yaw_rate_degps=0.01"}},
      {"ship_a_deadband_lowpass_in_waves", "nomoto_ship_a.toml",
       {"--law", "deadband", "--band", "1", "--gain", "1", "--lowpass", "10", "--setpoint", "5", "--sea",
        "rms_deg=3,omega=0.5,zeta=0.15,seed=3"}},
  };
  return c;
}

class Parity : public ::testing::TestWithParam<Case> {};

TEST_P(Parity, LockstepOverLcmEqualsTheInProcessCsv) {
  const Case& c = GetParam();
  Scratch tmp(c.name);
  std::vector<std::string> common = {"run", "--ship", nomoto::test::ship_path(c.ship), "--duration", "300"};
  common.insert(common.end(), c.args.begin(), c.args.end());

  std::vector<std::string> in_process = common;
  in_process.insert(in_process.end(), {"--csv", tmp("in_process.csv")});
  Proc a(kBin + "/nomoto", in_process);
  ASSERT_EQ(a.wait_for(60), 0) << "in-process run failed";

  std::vector<std::string> over_lcm = common;
  over_lcm.insert(over_lcm.end(), {"--processes", "--clock", "lockstep", "--record", tmp("run.lcmlog"), "--csv",
                                   tmp("lockstep.csv")});
  Proc b(kBin + "/nomoto", over_lcm);
  ASSERT_EQ(b.wait_for(90), 0) << "lockstep run over LCM failed";

  const nomoto::TimeSeries ref = nomoto::read_csv(tmp("in_process.csv"));
  const nomoto::TimeSeries got = nomoto::read_csv(tmp("lockstep.csv"));
  ASSERT_EQ(got.size(), ref.size());
  ASSERT_EQ(ref.size(), 3001u);
  struct Col {
    const char* name;
    const std::vector<double>* r;
    const std::vector<double>* g;
  };
  const Col cols[] = {{"heading_deg", &ref.heading_deg, &got.heading_deg},
                      {"yaw_rate_degps", &ref.yaw_rate_degps, &got.yaw_rate_degps},
                      {"rudder_deg", &ref.rudder_deg, &got.rudder_deg},
                      {"rudder_cmd_deg", &ref.rudder_cmd_deg, &got.rudder_cmd_deg},
                      {"disturbance_deg", &ref.disturbance_deg, &got.disturbance_deg},
                      {"disturbance_wave_deg", &ref.disturbance_wave_deg, &got.disturbance_wave_deg},
                      {"disturbance_wind_deg", &ref.disturbance_wind_deg, &got.disturbance_wind_deg}};
  for (const auto& col : cols) {
    ASSERT_EQ(col.g->size(), col.r->size()) << col.name;
    long differ = 0;
    double worst = 0.0;
    size_t first = 0;
    for (size_t i = 0; i < col.r->size(); ++i) {
      const double d = std::abs((*col.g)[i] - (*col.r)[i]);
      if (d > 0) {
        if (differ == 0) first = i;
        ++differ;
        worst = std::max(worst, d);
      }
    }
    EXPECT_EQ(differ, 0) << col.name << ": " << differ << " of " << col.r->size()
                         << " rows differ from the in-process CSV, worst by " << worst << ", first at t = "
                         << ref.t_s[first] << " s";
  }
  // A seaway's case compares its disturbance columns too (not two empty ones).
  if (std::find(c.args.begin(), c.args.end(), "--sea") != c.args.end())
    EXPECT_EQ(ref.disturbance_deg.size(), ref.size());
  // The run did something: the ship turned, the rudder moved.
  double span = 0.0, rudder = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) {
    span = std::max(span, std::abs(ref.heading_deg[i] - ref.heading_deg[0]));
    rudder = std::max(rudder, std::abs(ref.rudder_deg[i]));
  }
  EXPECT_GT(span, 1.0);
  EXPECT_GT(rudder, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Ships, Parity, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(ParityCoverage, EveryShipFileHasACase) {
  // Each ship file in ships/ (the derivative files excluded) is exercised above.
  for (const auto& e : std::filesystem::directory_iterator(nomoto::test::ships_dir())) {
    const std::string f = e.path().filename().string();
    if (e.path().extension() != ".toml" || f.find("_derivatives") != std::string::npos) continue;
    bool found = false;
    for (const auto& c : cases()) found = found || f == c.ship;
    EXPECT_TRUE(found) << f << " has no parity case";
  }
}

}  // namespace
