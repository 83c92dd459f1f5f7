// Integration tests: the real processes (nomoto-ship, nomoto-gear,
// nomoto-pilot, nomoto-record, the stock lcm-logger and lcm-logplayer) over
// real LCM udpm://, each test inside a private network namespace of its own
// (ctest runs this binary through scripts/netns-run).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <set>
#include <thread>

#include "nomoto/io/csv.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/recorder_ack_t.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "proc_util.hpp"
#include "test_util.hpp"

extern char** environ;
using namespace nomoto;
using nomoto::test::kDeg;
using nomoto::test::kRad;
using nomoto::test::Proc;

namespace {

const std::string kBin = NOMOTO_BIN_DIR;

/// This process's scratch folder, removed when the process ends, whether its
/// test passed or failed (ctest runs each test in a process of its own).
struct ScratchDir {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("nomoto_it_" + std::to_string(getpid()));
  ScratchDir() { std::filesystem::create_directories(dir); }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};
std::string tmp(const std::string& name) {
  static ScratchDir scratch;
  return (scratch.dir / name).string();
}
std::string ship_file(const std::string& f) { return test::ship_path(f); }
void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// Pumps LCM for `seconds` or until `done()`.
bool pump_until(lcm::LCM& lcm, double seconds, const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    lcm.handleTimeout(20);
  }
  return done();
}

template <class M>
struct Listener {
  std::vector<M> got;
  void handle(const lcm::ReceiveBuffer*, const std::string&, const M* m) { got.push_back(*m); }
};

/// The test's own LCM, hearing every ship state and autopilot status of a
/// run (queues for all of them).
struct LoopWatch {
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  Listener<autopilot_status_t> status;
  LoopWatch() {
    lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(1000000);
    lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status)->setQueueCapacity(100000);
  }
};

nomoto::ship_state_t good_state(int64_t seq, int64_t source) {
  nomoto::ship_state_t s{};
  s.utime = wall_utime();
  s.seq = seq;
  s.source = source;
  s.t_sim = seq * 0.1;
  s.heading = 0.01 * seq * kRad;
  s.yaw_rate = 0.001;
  s.speed = 8.0;
  s.rudder = 0.0;
  return s;
}

/// A rogue autopilot: RUDDER_CMD at -35 deg from source 666, 50 Hz, until
/// `run` ends (at most 90 s, then 60 s more for it to end); `meanwhile(t)`
/// with the seconds since the rogue began, before each command. The run's
/// exit code.
int rogue_autopilot_until_done(lcm::LCM& lcm, Proc& run, const std::function<void(double)>& meanwhile = {}) {
  rudder_cmd_t rogue{};
  rogue.source = 666;
  rogue.angle = -35 * kRad;
  int rc = -1;
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; rc == -1 && i < 50 * 90; ++i) {
    if (meanwhile) meanwhile(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    rogue.seq = i;
    rogue.answers_seq = i / 5;
    rogue.t_sim = 0.02 * i;
    rogue.utime = wall_utime();
    lcm.publish("RUDDER_CMD", &rogue);
    lcm.handleTimeout(20);
    rc = run.wait_for(0.001);
  }
  return rc == -1 ? run.wait_for(60) : rc;
}

/// A realtime nomoto-pilot fed by the test: its commands and statuses are
/// collected (queues large enough for every message), each state published is
/// followed by a wait for the status that answers it.
struct PilotUnderTest {
  Proc pilot{kBin + "/nomoto-pilot", {"--clock", "realtime", "--law", "hysteresis", "--timeout", "5"}};
  lcm::LCM lcm;
  Listener<autopilot_status_t> status;
  Listener<rudder_cmd_t> cmds;
  PilotUnderTest() {
    lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status)->setQueueCapacity(10000);
    lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds)->setQueueCapacity(10000);
  }
  /// LCM is open and the autopilot has announced itself.
  bool started() { return lcm.good() && pump_until(lcm, 5, [&] { return !status.got.empty(); }); }
  void publish_and_wait(const ship_state_t& s) {
    const size_t n = status.got.size();
    lcm.publish("SHIP_STATE", &s);
    pump_until(lcm, 1.0, [&] { return status.got.size() > n; });
  }
};

}  // namespace

TEST(Integration, LockstepRecordingMatchesInProcessRun) {
  // A lockstep run and the in-process run of the same scenario: same ticks,
  // heading within 0.01 deg (here: identical to the CSV's 6 decimals). The
  // handshake recording has no sequence gap on any channel.
  const std::string log = tmp("zz.lcmlog"), csv = tmp("zz.csv");
  Proc run(kBin + "/nomoto", {"run", "--processes", "--ship", ship_file("nomoto_freighter.toml"), "--law",
                              "hysteresis", "--delta", "10", "--psi", "10", "--duration", "600", "--record", log});
  ASSERT_EQ(run.wait_for(120), 0);
  Proc conv(kBin + "/nomoto", {"convert", log, "--csv", csv});
  ASSERT_EQ(conv.wait_for(30), 0);
  const TimeSeries rec = read_csv(csv);
  Ship ship = load_ship(ship_file("nomoto_freighter.toml"));
  Hysteresis law(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = 600;
  const TimeSeries ref = run_law(ship, law, o).series;
  ASSERT_EQ(rec.size(), ref.size());
  double worst = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    ASSERT_NEAR(rec.t_s[i], ref.t_s[i], 1e-9);
    EXPECT_DOUBLE_EQ(rec.rudder_cmd_deg[i], ref.rudder_cmd_deg[i]) << "tick " << i;
    worst = std::max(worst, std::abs(rec.heading_deg[i] - ref.heading_deg[i]));
  }
  EXPECT_LT(worst, 0.01);
  for (const auto& g : log_gaps(log)) {
    EXPECT_EQ(g.missing, 0) << g.channel;
    EXPECT_EQ(g.undecodable, 0) << g.channel;
  }
  std::filesystem::remove(log);
  std::filesystem::remove(csv);
}

TEST(Integration, APluginEffectRunsInTheShipProcessAsInProcess) {
  // run --processes --plugin: the ship process loads the effect's plugin
  // (here the example wave yaw moment, a time-dependent forcing) and the
  // lockstep recording equals the in-process run. Before: "plugins are loaded
  // in process only".
  const std::string log = tmp("wave.lcmlog"), csv = tmp("wave.csv"), ref_csv = tmp("wave_ref.csv");
  const std::vector<std::string> scenario = {
      "--model", "nomoto1+wave_yaw", "--param", "K=0.06", "--param", "T=25", "--param", "wave_yaw.amplitude_deg=3",
      "--param", "wave_yaw.period_s=40", "--param", "wave_yaw.phase_deg=30", "--speed", "8", "--plugin",
      NOMOTO_WAVE_PLUGIN, "--law", "pid", "--kp", "1", "--kd", "10", "--setpoint", "5", "--duration", "300"};
  auto with = [&](std::vector<std::string> a, const std::vector<std::string>& more) {
    a.insert(a.begin(), "run");
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  Proc run(kBin + "/nomoto", with(scenario, {"--processes", "--record", log}));
  ASSERT_EQ(run.wait_for(120), 0);
  Proc conv(kBin + "/nomoto", {"convert", log, "--csv", csv});
  ASSERT_EQ(conv.wait_for(30), 0);
  Proc in(kBin + "/nomoto", with(scenario, {"--csv", ref_csv}));
  ASSERT_EQ(in.wait_for(60), 0);
  const TimeSeries rec = read_csv(csv), ref = read_csv(ref_csv);
  ASSERT_EQ(rec.size(), ref.size());
  double worst = 0, swing = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    worst = std::max(worst, std::abs(rec.heading_deg[i] - ref.heading_deg[i]));
    swing = std::max(swing, std::abs(ref.rudder_cmd_deg[i]));
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(swing, 1.0);  // the pilot works against the wave moment
  for (const auto& f : {log, csv, ref_csv}) std::filesystem::remove(f);
}

TEST(Integration, ARecordingIsNeverOverwritten) {
  // nomoto-record creates its file exclusively and refuses an existing one
  // (exit 2, the file untouched); nomoto run --processes --record refuses
  // before starting anything. Before: both truncated the old recording.
  const std::string log = tmp("kept.lcmlog");
  { std::ofstream(log) << "an earlier recording"; }
  Proc rec(kBin + "/nomoto-record", {log});
  EXPECT_EQ(rec.wait_for(30), 2);
  Proc run(kBin + "/nomoto", {"run", "--processes", "--ship", ship_file("nomoto_freighter.toml"), "--duration", "5",
                              "--record", log});
  EXPECT_EQ(run.wait_for(30), 2);
  std::ifstream in(log);
  std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept, "an earlier recording");
  std::filesystem::remove(log);
}

TEST(Integration, RealtimePidCourseChangeSettles) {
  // Realtime, 10 Hz, the Table I whaler (K = 0.2 1/s, T = 5 s): a 20 deg course
  // change by PID settles within +-1 deg in 40 s of wall time, the rudder within
  // the gear's 35 deg throughout. Recorded with the stock lcm-logger.
  const std::string log = tmp("rt.lcmlog");
  Proc run(kBin + "/nomoto", {"run", "--processes", "--clock", "realtime", "--ship",
                              ship_file("nomoto_table1_whaler_42m_arrival.toml"), "--law", "pid", "--setpoint", "20",
                              "--kp", "2", "--ki", "0.01", "--kd", "4", "--duration", "40", "--record", log});
  ASSERT_EQ(run.wait_for(90), 0);
  const TimeSeries ts = read_lcm_log(log);
  ASSERT_GT(ts.size(), 380u);
  for (size_t i = 0; i < ts.size(); ++i) ASSERT_LE(std::abs(ts.rudder_deg[i]), 35.0 + 1e-6) << ts.t_s[i];
  for (size_t i = 0; i < ts.size(); ++i)
    if (ts.t_s[i] > 30.0) EXPECT_NEAR(ts.heading_deg[i], 20.0, 1.0) << ts.t_s[i];
  std::filesystem::remove(log);
}

TEST(Integration, AutopilotRejectsBadShipStatesAndCountsThem) {
  PilotUnderTest t;
  ASSERT_TRUE(t.started()) << "autopilot did not start";
  auto& lcm = t.lcm;
  auto& status = t.status;
  auto& cmds = t.cmds;
  auto& pilot = t.pilot;
  const int64_t src = 42;
  auto publish_and_wait = [&](const ship_state_t& s) { t.publish_and_wait(s); };
  publish_and_wait(good_state(0, src));
  ship_state_t nan_state = good_state(1, src);
  nan_state.heading = NAN;
  publish_and_wait(nan_state);
  ship_state_t slow = good_state(2, src);
  slow.speed = 0.0;  // speed <= 0: out of range
  publish_and_wait(slow);
  rudder_state_t wrong{};  // a wrong type on SHIP_STATE (fingerprint mismatch)
  wrong.seq = 3;
  lcm.publish("SHIP_STATE", &wrong);
  publish_and_wait(good_state(3, src));
  publish_and_wait(good_state(3, src));  // duplicate
  publish_and_wait(good_state(2, src));  // out of order
  publish_and_wait(good_state(4, src));
  pump_until(lcm, 0.6, [] { return false; });
  ASSERT_TRUE(pilot.alive());
  const auto& last = status.got.back();
  EXPECT_EQ(last.rejected_nonfinite, 1);
  EXPECT_EQ(last.rejected_range, 1);
  EXPECT_EQ(last.rejected_type, 1);
  EXPECT_EQ(last.rejected_order, 2);
  bool flagged = false;
  for (const auto& s : status.got) flagged = flagged || (s.alarms & autopilot_status_t::ALARM_REJECTED);
  EXPECT_TRUE(flagged);
  // commands answer only the good states 0, 3, 4 and are finite
  std::vector<int64_t> answered;
  for (const auto& c : cmds.got) {
    EXPECT_TRUE(std::isfinite(c.angle));
    if (c.answers_seq >= 0) answered.push_back(c.answers_seq);
  }
  EXPECT_EQ(answered, (std::vector<int64_t>{0, 3, 4}));
}

TEST(Integration, SequenceNumbersAreTrackedPerSourceAndCannotBePoisoned) {
  // Found by attack: (3) a duplicate or old seq from the real source passed as
  // soon as another source's message came in between; (4) one message with the
  // real source id and seq 2^62 made every later genuine message "old";
  // (2) a HEADING_SETPOINT of 1e300 was accepted.
  PilotUnderTest t;
  ASSERT_TRUE(t.started()) << "autopilot did not start";
  auto& lcm = t.lcm;
  auto& status = t.status;
  auto& cmds = t.cmds;
  auto& pilot = t.pilot;
  auto publish_and_wait = [&](const ship_state_t& s) { t.publish_and_wait(s); };
  const int64_t A = 1001, B = 2002;
  for (int64_t k = 0; k < 3; ++k) publish_and_wait(good_state(k, A));
  publish_and_wait(good_state(0, B));               // another source in between: foreign, ignored
  publish_and_wait(good_state(1, A));               // old for A: rejected
  publish_and_wait(good_state(int64_t(1) << 62, A));  // a poisoned jump: rejected
  publish_and_wait(good_state(3, A));               // genuine: answered
  heading_setpoint_t sp{};
  sp.seq = 0;
  sp.source = 77;
  sp.setpoint = 1e300;
  const size_t n = status.got.size();
  lcm.publish("HEADING_SETPOINT", &sp);
  publish_and_wait(good_state(4, A));
  pump_until(lcm, 1.0, [&] { return status.got.size() > n + 1; });
  ASSERT_TRUE(pilot.alive());
  std::vector<int64_t> answered;
  for (const auto& c : cmds.got)
    if (c.answers_seq >= 0) answered.push_back(c.answers_seq);
  EXPECT_EQ(answered, (std::vector<int64_t>{0, 1, 2, 3, 4}));
  const auto& last = status.got.back();
  EXPECT_EQ(last.rejected_order, 2);
  bool alarmed = false;
  for (const auto& st : status.got) alarmed = alarmed || (st.alarms & autopilot_status_t::ALARM_FOREIGN_SOURCE);
  EXPECT_TRUE(alarmed) << "the foreign ship state was not alarmed";
  EXPECT_EQ(last.rejected_range, 1);  // the setpoint
  EXPECT_LT(std::abs(last.setpoint), 10.0);
}

TEST(Integration, ARogueAutopilotCannotTakeTheRudder) {
  // Found by attack: a rogue 50 Hz RUDDER_CMD at -35 deg drove the rudder and,
  // in lockstep, made nomoto-ship exit 3 with a CVODE error. Each consumer now
  // follows one authoritative source, the first it hears: with rogue traffic
  // from the moment the loop runs to its end, the paced lockstep run ends
  // normally and equals the in-process run to the CSV's last digit, and the
  // gear flags the foreign commands.
  const std::string log = tmp("rogue.lcmlog"), csv = tmp("rogue.csv"), ref = tmp("rogue_ref.csv");
  const std::vector<std::string> scenario = {"run", "--ship", ship_file("nomoto_freighter.toml"), "--law", "pid",
                                             "--setpoint", "20", "--kp", "1.5", "--kd", "30", "--duration", "30"};
  std::vector<std::string> a = scenario;
  a.insert(a.end(), {"--csv", ref});
  ASSERT_EQ(Proc(kBin + "/nomoto", a).wait(), 0);
  std::vector<std::string> b = scenario;
  b.insert(b.end(), {"--processes", "--clock", "lockstep", "--max-rate", "100", "--record", log, "--csv", csv});
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Listener<rudder_state_t> states;
  lcm.subscribe("RUDDER_STATE", &Listener<rudder_state_t>::handle, &states)->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", b);
  ASSERT_TRUE(pump_until(lcm, 30, [&] {
    for (const auto& st : states.got)
      if (st.answers_seq >= 1) return true;
    return false;
  })) << "the loop did not start";
  const int rc = rogue_autopilot_until_done(lcm, run);
  ASSERT_EQ(rc, 0) << "the run over LCM did not end normally with rogue traffic";
  const TimeSeries r = read_csv(ref), g = read_csv(csv);
  ASSERT_EQ(g.size(), r.size());
  for (size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(g.rudder_deg[i], r.rudder_deg[i]) << "t = " << r.t_s[i];
    ASSERT_EQ(g.heading_deg[i], r.heading_deg[i]) << "t = " << r.t_s[i];
  }
  bool flagged = false;
  for (const auto& st : states.got) flagged = flagged || (st.status & rudder_state_t::FOREIGN_SOURCE);
  EXPECT_TRUE(flagged) << "the gear never flagged the foreign commands";
}

TEST(Integration, APoisonedStringLengthCannotKillTheGearOrTheRecorder) {
  // A RUDDER_CMD with the right fingerprint whose `law` string has length 0:
  // LCM 1.3.1's generated decoder throws std::length_error there, which took
  // nomoto-gear and nomoto-record down (found by the fuzz test). Now it is
  // rejected and counted, and the next good command is answered.
  const std::string log = tmp("poison.lcmlog");
  Proc gear(kBin + "/nomoto-gear", {"--clock", "realtime"});
  Proc rec(kBin + "/nomoto-record", {log});
  lcm::LCM lcm;
  Listener<rudder_state_t> states;
  lcm.subscribe("RUDDER_STATE", &Listener<rudder_state_t>::handle, &states);
  ASSERT_TRUE(pump_until(lcm, 10, [&] { return !states.got.empty(); }));
  rudder_cmd_t c{};
  c.source = 9;
  c.answers_seq = -1;
  c.law = "";
  std::string bytes(static_cast<size_t>(c.getEncodedSize()), '\0');
  c.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  // fingerprint (8) + four int64 + two doubles: the law's length field
  std::fill(bytes.begin() + 56, bytes.begin() + 60, '\0');
  for (int i = 0; i < 5; ++i) lcm.publish("RUDDER_CMD", bytes.data(), static_cast<unsigned>(bytes.size()));
  c.seq = 1;
  c.angle = 5 * kRad;
  c.law = "pid";
  lcm.publish("RUDDER_CMD", &c);
  ASSERT_TRUE(pump_until(lcm, 5, [&] { return !states.got.empty() && states.got.back().commanded > 4 * kRad; }));
  EXPECT_TRUE(gear.alive());
  EXPECT_TRUE(rec.alive());
  bool flagged = false;
  for (const auto& m : states.got) flagged = flagged || (m.status & rudder_state_t::REJECTED_INPUT);
  EXPECT_TRUE(flagged);
  gear.stop();
  rec.stop();
  std::filesystem::remove(log);
}

TEST(Integration, ShipRejectsRudderBeyondTheGearLimitAndNaN) {
  Proc ship(kBin + "/nomoto-ship", {"--clock", "realtime", "--ship", ship_file("nomoto_freighter.toml"), "--duration",
                                    "5", "--timeout", "10"});
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states);
  ASSERT_TRUE(pump_until(lcm, 5, [&] { return !states.got.empty(); }));
  rudder_state_t r{};
  r.source = 7;
  r.seq = 0;
  r.answers_seq = -1;
  r.angle = r.commanded = r.target = 50 * kRad;  // beyond the 35 deg gear
  lcm.publish("RUDDER_STATE", &r);
  r.seq = 1;
  r.angle = NAN;
  lcm.publish("RUDDER_STATE", &r);
  r.seq = 2;
  r.angle = r.commanded = r.target = 5 * kRad;  // a good one
  lcm.publish("RUDDER_STATE", &r);
  const size_t n = states.got.size();
  pump_until(lcm, 2, [&] { return states.got.size() > n + 5; });
  ASSERT_TRUE(ship.alive());
  const auto& last = states.got.back();
  EXPECT_EQ(last.rejected, 2);
  bool flagged = false;
  for (const auto& s : states.got) {
    flagged = flagged || (s.status & ship_state_t::REJECTED_INPUT);
    EXPECT_LE(std::abs(s.rudder), 35 * kRad + 1e-12) << "a rejected rudder was used";
    EXPECT_TRUE(std::isfinite(s.heading));
  }
  EXPECT_TRUE(flagged);
  EXPECT_NEAR(last.rudder, 5 * kRad, 1e-12);
  EXPECT_EQ(ship.wait_for(10), 0);
}

TEST(Integration, StaleInputSafeStatesAndRecovery) {
  // Realtime: the autopilot without SHIP_STATE raises ALARM_STALE_STATE and
  // commands midships; the gear without commands flags STALE_INPUT and holds;
  // both recover by themselves when input returns. (Each expectation waits up
  // to a few seconds for its condition, so that a loaded machine cannot fail it.)
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "realtime", "--law", "hysteresis", "--timeout", "0.5"});
  Proc gear(kBin + "/nomoto-gear", {"--clock", "realtime", "--timeout", "0.5"});
  lcm::LCM lcm;
  Listener<autopilot_status_t> status;
  Listener<rudder_cmd_t> cmds;
  Listener<rudder_state_t> rudder;
  lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status);
  lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds);
  lcm.subscribe("RUDDER_STATE", &Listener<rudder_state_t>::handle, &rudder);
  ASSERT_TRUE(pump_until(lcm, 5, [&] { return !status.got.empty() && !rudder.got.empty(); }));
  int64_t k = 0;
  auto steer_until = [&](double seconds, const std::function<bool()>& done) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const ship_state_t s = good_state(k++, 9);
      lcm.publish("SHIP_STATE", &s);
      pump_until(lcm, 0.1, [] { return false; });
      if (done()) return true;
    }
    return false;
  };
  auto steering = [&] {
    return !cmds.got.empty() && cmds.got.back().answers_seq >= 0 &&
           std::abs(cmds.got.back().angle - 10 * kRad) < 1e-12 && !status.got.empty() &&
           (status.got.back().alarms & autopilot_status_t::ALARM_STALE_STATE) == 0;
  };
  EXPECT_TRUE(steer_until(5, steering));
  // silence: alarm and midships
  EXPECT_TRUE(pump_until(lcm, 5, [&] {
    return !status.got.empty() && (status.got.back().alarms & autopilot_status_t::ALARM_STALE_STATE) &&
           cmds.got.back().angle == 0.0 && (cmds.got.back().status & rudder_cmd_t::STALE_INPUT);
  }));
  // input returns: steering again, no alarm
  EXPECT_TRUE(steer_until(5, steering));
  // now silence the autopilot too: the gear hears no command, holds and flags it
  pilot.stop();
  ASSERT_TRUE(pump_until(lcm, 5, [&] {
    return (rudder.got.back().status & rudder_state_t::STALE_INPUT) && rudder.got.back().rate == 0.0;
  }));
  const auto held = rudder.got.back();
  pump_until(lcm, 0.5, [] { return false; });
  EXPECT_EQ(rudder.got.back().angle, held.angle);
  // a new autopilot commanding at 10 Hz takes over (a single message does
  // not: the old one must stay unheard while the new one is heard)
  rudder_cmd_t c{};
  c.source = 5;
  c.answers_seq = -1;
  c.angle = -5 * kRad;
  bool recovered = false;
  for (int i = 0; i < 50 && !recovered; ++i) {
    c.seq = i;
    lcm.publish("RUDDER_CMD", &c);
    recovered = pump_until(lcm, 0.1, [&] {
      return (rudder.got.back().status & rudder_state_t::STALE_INPUT) == 0 && rudder.got.back().angle < held.angle;
    });
  }
  EXPECT_TRUE(recovered);
  EXPECT_TRUE(gear.alive());
}

TEST(Integration, ShipWithoutRudderKeepsTheLastAndFlagsIt) {
  Proc ship(kBin + "/nomoto-ship", {"--clock", "realtime", "--ship", ship_file("nomoto_freighter.toml"), "--duration",
                                    "3", "--timeout", "0.5"});
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states);
  ASSERT_EQ(ship.wait_for(10), 0);
  lcm.handleTimeout(0);
  pump_until(lcm, 0.3, [] { return false; });
  ASSERT_GT(states.got.size(), 20u);
  EXPECT_NE(states.got.back().status & ship_state_t::STALE_INPUT, 0);
}

TEST(Integration, ARestartedGearTakesTheShipsRudderInsteadOfZero) {
  // Realtime zigzag: the gear is killed while the rudder is over (|delta| > 5
  // deg) and restarted 0.5 s later. The new gear takes the rudder the ship
  // last reported until its first command, so the ship's rudder moves no
  // faster than the gear can (2.32 deg/s) allowing for a late tick. Before: it
  // jumped to 0 (97.7 deg/s over one tick).
  const std::string ship_f = ship_file("nomoto_freighter.toml");
  const std::vector<std::string> gear_args = {"--clock", "realtime", "--rate-degps", "2.32", "--max-deg", "35"};
  auto gear = std::make_unique<Proc>(kBin + "/nomoto-gear", gear_args);
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "realtime", "--law", "hysteresis", "--delta", "10", "--psi", "10",
                                      "--setpoint", "0"});
  Proc ship(kBin + "/nomoto-ship", {"--clock", "realtime", "--ship", ship_f, "--duration", "60"});
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states);
  ASSERT_TRUE(pump_until(lcm, 40, [&] {
    return !states.got.empty() && states.got.back().t_sim > 15 && std::abs(states.got.back().rudder) > 5 * kRad;
  }));
  gear->stop(SIGKILL);
  const double killed_at = states.got.back().t_sim;
  pump_until(lcm, 0.5, [] { return false; });
  gear = std::make_unique<Proc>(kBin + "/nomoto-gear", gear_args);
  ASSERT_TRUE(pump_until(lcm, 20, [&] { return !states.got.empty() && states.got.back().t_sim > killed_at + 5; }));
  ship.stop();
  // the rudder's change from tick to tick: the gear's 0.23 deg per 0.1 s, a
  // few times that where the loaded machine makes the realtime ship late;
  // the old jump to 0 was the whole 10 deg
  double worst = 0;
  for (size_t i = 1; i < states.got.size(); ++i) {
    const auto &a = states.got[i - 1], &b = states.got[i];
    if (b.seq != a.seq + 1 || b.source != a.source) continue;
    worst = std::max(worst, std::abs(b.rudder - a.rudder) * kDeg);
  }
  EXPECT_LT(worst, 3.0);  // deg per tick
}

TEST(Integration, ARestartedLockstepShipIsANewRunAtFullSpeed) {
  // Lockstep with the handshake recorder, a zigzag: the ship is killed while
  // the helm is at -10 deg and the rudder over, and started again at once.
  // Before: the recorder never acknowledged the new ship's ticks (they were
  // "older" than the last one it had acked), so it crawled at one tick per
  // timeout; the gear held the rudder until the new ship time passed the old
  // one; the autopilot went on from the old run's helm; the ship began with
  // the rudder at 0; and convert dropped one of the runs. Now the new run
  // says RESTART, starts with the gear's rudder, the helmsman starts the
  // zigzag again (+10 deg first), the rudder follows at the gear's rate, the
  // run completes at the paced speed and the recording holds both runs.
  const std::string log = tmp("ship_restart.lcmlog");
  const std::string ship_f = ship_file("nomoto_freighter.toml");
  const std::vector<std::string> ship_args = {"--clock", "lockstep", "--ship", ship_f, "--duration", "30",
                                              "--max-rate", "200", "--wait-recorder", "--timeout", "0.5"};
  Proc rec(kBin + "/nomoto-record", {log});
  Proc gear(kBin + "/nomoto-gear", {"--clock", "lockstep", "--timeout", "0.5"});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "lockstep", "--law", "hysteresis", "--delta", "10", "--psi", "1",
                                      "--setpoint", "0", "--timeout", "0.5"});
  auto ship = std::make_unique<Proc>(kBin + "/nomoto-ship", ship_args);
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  Listener<rudder_cmd_t> cmds;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(100000);
  lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds)->setQueueCapacity(100000);
  ASSERT_TRUE(pump_until(lcm, 60, [&] {
    return !states.got.empty() && !cmds.got.empty() && states.got.back().seq > 100 &&
           cmds.got.back().angle < -9 * kRad && std::abs(states.got.back().rudder) > 5 * kRad;
  }));
  ship->stop(SIGKILL);
  ship = std::make_unique<Proc>(kBin + "/nomoto-ship", ship_args);
  // 301 ticks at 200 steps/s: 1.5 s; the crawl took 0.5 s a tick
  ASSERT_EQ(ship->wait_for(40), 0);
  sleep_s(0.3);
  rec.stop();
  LogReadReport rep;
  const std::vector<LogRun> runs = read_lcm_runs(log, Channels{}, &rep);
  ASSERT_EQ(runs.size(), 2u) << rep.summary();
  EXPECT_THROW(read_lcm_log(log), std::runtime_error);  // never one run silently
  const TimeSeries &a = runs[0].series, &b = runs[1].series;
  EXPECT_FALSE(runs[0].restart);
  EXPECT_TRUE(runs[1].restart);
  EXPECT_GT(a.size(), 100u);
  ASSERT_EQ(b.size(), 301u);
  // the new run starts with the rudder where the gear had it (the gear does
  // not move while lockstep time stands still), not at 0
  EXPECT_NEAR(b.rudder_deg[0], a.rudder_deg.back(), 0.3);
  EXPECT_GT(std::abs(b.rudder_deg[0]), 4.0);
  EXPECT_NEAR(b.rudder_cmd_deg[0], 10.0, 1e-9);  // the zigzag begins again: helm to +delta*
  // the rudder follows the command at the gear's rate (2.32 deg/s = 0.232 deg a tick)
  int followed = 0;
  for (size_t i = 1; i < b.size(); ++i) {
    if (std::abs(b.rudder_cmd_deg[i - 1] - b.rudder_deg[i - 1]) < 0.5) continue;
    EXPECT_GT(std::abs(b.rudder_deg[i] - b.rudder_deg[i - 1]), 0.2) << "t " << b.t_s[i];
    ++followed;
  }
  EXPECT_GT(followed, 20);
  std::filesystem::remove(log);
}

TEST(Integration, ARestartedRealtimeShipIsKeptAsASecondRunByConvert) {
  // Realtime, recorded with the stock lcm-logger: the ship is killed 3 s into
  // the run and started again. Before: convert wrote one run's ticks and
  // silently dropped the other's ("0 sequence gaps"). Now it writes each run
  // to its own CSV (OUT.csv, OUT.run2.csv), every tick of both.
  const std::string log = tmp("rt_restart.lcmlog"), csv = tmp("rt_restart.csv");
  const std::string ship_f = ship_file("nomoto_freighter.toml");
  const std::vector<std::string> ship_args = {"--clock", "realtime", "--ship", ship_f, "--duration", "3"};
  Proc logger("/usr/bin/lcm-logger", {"-q", log});
  Proc gear(kBin + "/nomoto-gear", {"--clock", "realtime"});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "realtime", "--law", "pid", "--setpoint", "20", "--kp", "1.5",
                                      "--ki", "0.002", "--kd", "30"});
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(100000);
  // the logger and the processes are listening once the pilot's status is heard
  Listener<autopilot_status_t> status;
  lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status);
  ASSERT_TRUE(pump_until(lcm, 20, [&] { return !status.got.empty(); }));
  sleep_s(0.3);
  auto ship = std::make_unique<Proc>(kBin + "/nomoto-ship", ship_args);
  ASSERT_TRUE(pump_until(lcm, 20, [&] { return !states.got.empty() && states.got.back().seq >= 20; }));
  ship->stop(SIGKILL);
  const int64_t first_source = states.got.back().source;
  const int64_t last_seq = states.got.back().seq;
  ship = std::make_unique<Proc>(kBin + "/nomoto-ship", ship_args);
  ASSERT_EQ(ship->wait_for(30), 0);
  pump_until(lcm, 0.5, [] { return false; });
  logger.stop(SIGINT);
  ASSERT_EQ(logger.wait_for(10), 0);
  Proc convert(kBin + "/nomoto", {"convert", log, "--csv", csv});
  ASSERT_EQ(convert.wait_for(30), 0);
  const TimeSeries a = read_csv(csv), b = read_csv(tmp("rt_restart.run2.csv"));
  // every tick in the log is in a CSV: the distinct (source, tick) of SHIP_STATE
  std::set<std::pair<int64_t, int64_t>> logged;
  {
    lcm::LogFile f(log, "r");
    while (const lcm::LogEvent* ev = f.readNextEvent()) {
      ship_state_t m;
      if (ev->channel == "SHIP_STATE" && m.decode(ev->data, 0, ev->datalen) >= 0) logged.insert({m.source, m.seq});
    }
  }
  EXPECT_EQ(a.size() + b.size(), logged.size());
  EXPECT_GE(static_cast<int64_t>(a.size()), last_seq - 2);  // the first run, up to the kill
  EXPECT_LE(std::abs(a.t_s.front()), 1e-9);
  EXPECT_GE(b.size(), 25u);  // the second run, from its start to its end
  EXPECT_LE(std::abs(b.t_s.front()), 0.1 + 1e-9);
  EXPECT_NEAR(b.t_s.back(), 3.0, 1e-9);
  const std::vector<LogRun> runs = read_lcm_runs(log);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].ship_source, first_source);
  EXPECT_TRUE(runs[1].restart);
  std::filesystem::remove(log);
}

TEST(Integration, KillAndRestartTheAutopilotMidRun) {
  // Lockstep with the handshake recorder: the autopilot is killed mid-run and
  // restarted 1.5 s later. The ship publishes the waiting tick again, the new
  // autopilot answers it, the run completes; the recording shows the repeats and
  // loses nothing else (every tick, no gap in any publisher's sequence).
  const std::string log = tmp("kill.lcmlog");
  const std::string ship_f = ship_file("nomoto_freighter.toml");
  Proc rec(kBin + "/nomoto-record", {log});
  Proc gear(kBin + "/nomoto-gear", {"--clock", "lockstep"});
  auto pilot = std::make_unique<Proc>(kBin + "/nomoto-pilot",
                                      std::vector<std::string>{"--clock", "lockstep", "--law", "hysteresis", "--setpoint", "0"});
  Proc ship(kBin + "/nomoto-ship", {"--clock", "lockstep", "--ship", ship_f, "--duration", "300", "--max-rate", "1000",
                                    "--wait-recorder", "--timeout", "0.5"});
  // kill it once the run is well under way (tick 500 of 3000), however slow the machine
  lcm::LCM lcm;
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states);
  ASSERT_TRUE(pump_until(lcm, 30, [&] { return !states.got.empty() && states.got.back().seq >= 500; }));
  ASSERT_TRUE(ship.alive());
  pilot->stop(SIGKILL);
  sleep_s(1.5);
  pilot = std::make_unique<Proc>(kBin + "/nomoto-pilot",
                                 std::vector<std::string>{"--clock", "lockstep", "--law", "hysteresis", "--setpoint", "0"});
  ASSERT_EQ(ship.wait_for(30), 0);
  sleep_s(0.3);
  rec.stop();
  const TimeSeries ts = read_lcm_log(log);
  EXPECT_EQ(ts.size(), 3001u);
  long repeats = 0, sources = 0;
  for (const auto& g : log_gaps(log)) {
    EXPECT_EQ(g.missing, 0) << g.channel << " source " << g.source;
    if (g.channel == "SHIP_STATE") repeats += g.repeats;
    if (g.channel == "RUDDER_CMD") ++sources;
  }
  EXPECT_GE(repeats, 1);   // the gap: tick k published again while waiting
  EXPECT_EQ(sources, 2);   // the killed autopilot and its successor
  std::filesystem::remove(log);
}

TEST(Integration, DivergingShipEndsCleanlyWithAnError) {
  // A course-unstable ship that the relay cannot hold diverges: the ship says so
  // in its status and on stderr, exits with code 3, and the run does not hang.
  Proc run(kBin + "/nomoto", {"run", "--processes", "--model", "nomoto1", "--param", "K=-0.05", "--param", "T=-10",
                              "--param", "allow_unstable=true", "--speed", "8", "--law", "hysteresis", "--delta",
                              "1", "--psi", "30", "--duration", "2000"});
  EXPECT_EQ(run.wait_for(60), 3);
}

TEST(Integration, ReplayIntoAFreshAutopilot) {
  // A lockstep recording replayed with the stock lcm-logplayer (SHIP_STATE only)
  // drives a fresh autopilot: it commands exactly what the original autopilot
  // commanded. The commands are counted here, by a subscriber whose queue holds
  // them all (the stock lcm-logger drops bursts), and the player starts only
  // once the autopilot has announced itself, i.e. has subscribed.
  const std::string log = tmp("orig.lcmlog");
  Proc run(kBin + "/nomoto", {"run", "--processes", "--ship", ship_file("nomoto_freighter.toml"), "--law",
                              "hysteresis", "--delta", "10", "--duration", "200", "--record", log, "--max-rate", "200"});
  ASSERT_EQ(run.wait_for(60), 0);
  std::map<int64_t, double> orig, again;
  {
    lcm::LogFile f(log, "r");
    while (const lcm::LogEvent* ev = f.readNextEvent()) {
      if (ev->channel != "RUDDER_CMD") continue;
      rudder_cmd_t c;
      if (c.decode(ev->data, 0, ev->datalen) >= 0 && c.answers_seq >= 0) orig[c.answers_seq] = c.angle;
    }
  }
  ASSERT_EQ(orig.size(), 2001u);
  {
    // UDP: a receiver starved of CPU (both cores loaded) loses what overflows
    // its socket buffer. The autopilot and this listener take the largest
    // buffer allowed, and the player replays at half the recorded pace.
    const std::string url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
    lcm::LCM lcm(url);
    Listener<autopilot_status_t> status;
    Listener<rudder_cmd_t> cmds;
    lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status)->setQueueCapacity(100000);
    lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds)->setQueueCapacity(100000);
    Proc pilot(kBin + "/nomoto-pilot", {"--clock", "lockstep", "--law", "hysteresis", "--delta", "10", "--setpoint", "0",
                                        "--lcm-url", url});
    ASSERT_TRUE(pump_until(lcm, 30, [&] { return !status.got.empty(); })) << "the autopilot did not start";
    Proc player("lcm-logplayer", {"--regexp=SHIP_STATE", "--speed=0.5", log});
    auto answered = [&] {
      for (const auto& c : cmds.got)
        if (c.answers_seq >= 0) again[c.answers_seq] = c.angle;
      return again.size() >= orig.size();
    };
    // the replay takes about 20 s at half the recorded pace; wait for every answer
    EXPECT_TRUE(pump_until(lcm, 150, answered)) << again.size() << " of " << orig.size() << " commands";
    EXPECT_EQ(player.wait_for(30), 0);
  }
  ASSERT_EQ(again.size(), orig.size());
  EXPECT_EQ(again, orig);
}

TEST(Integration, OperatorSetpointSteersTheRealtimeLoop) {
  // A person at a keyboard: `nomoto setpoint` publishes HEADING_SETPOINT; the
  // realtime autopilot takes the new course and the ship turns to it.
  Proc gear(kBin + "/nomoto-gear", {"--clock", "realtime"});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "realtime", "--law", "pid", "--kp", "2", "--ki", "0", "--kd", "4",
                                      "--setpoint", "0"});
  Proc ship(kBin + "/nomoto-ship", {"--clock", "realtime", "--ship", ship_file("nomoto_table1_whaler_42m_arrival.toml"),
                                    "--duration", "40"});
  lcm::LCM lcm;
  Listener<autopilot_status_t> status;
  Listener<ship_state_t> states;
  lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status);
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states);
  ASSERT_TRUE(pump_until(lcm, 10, [&] { return states.got.size() > 20; }));
  Proc order(kBin + "/nomoto", {"setpoint", "15", "--confirm", "10"});  // exit 0: the autopilot took it
  ASSERT_EQ(order.wait_for(10), 0);
  EXPECT_TRUE(pump_until(lcm, 5, [&] {
    return !status.got.empty() && std::abs(status.got.back().setpoint - 15 * kRad) < 1e-12;
  }));
  EXPECT_TRUE(pump_until(lcm, 30, [&] { return std::abs(states.got.back().heading - 15 * kRad) < 1 * kRad; }))
      << "heading " << states.got.back().heading / kRad;
}

TEST(Integration, ASetpointNobodyTakesSaysSo) {
  // No loop on the network: the order goes out, no autopilot's status shows
  // it taken, and `nomoto setpoint` says so with exit code 4 (it used to print
  // "sent" and exit 0).
  Proc order(kBin + "/nomoto", {"setpoint", "15", "--confirm", "1"});
  EXPECT_EQ(order.wait_for(20), 4);
}

namespace {
/// The pid of the one process whose command line holds `needle` (0: none),
/// a child of `parent` where given.
pid_t pid_of(const std::string& needle, pid_t parent = 0) {
  const std::string cmd =
      "pgrep " + (parent > 0 ? "-P " + std::to_string(parent) + " " : std::string()) + "-f -- '" + needle + "'";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return 0;
  long pid = 0;
  if (std::fscanf(p, "%ld", &pid) != 1) pid = 0;
  pclose(p);
  return static_cast<pid_t>(pid);
}

/// The PID course change of the rogue test, in process and over LCM (paced
/// lockstep, the handshake recorder): the reference CSV and the run's args.
struct PidScenario {
  std::string log, csv, ref;
  std::vector<std::string> args;
  explicit PidScenario(const std::string& name)
      : log(tmp(name + ".lcmlog")), csv(tmp(name + ".csv")), ref(tmp(name + "_ref.csv")) {
    const std::vector<std::string> scenario = {"run", "--ship", ship_file("nomoto_freighter.toml"), "--law", "pid",
                                               "--setpoint", "20", "--kp", "1.5", "--kd", "30", "--duration", "30"};
    std::vector<std::string> a = scenario;
    a.insert(a.end(), {"--csv", ref});
    EXPECT_EQ(Proc(kBin + "/nomoto", a).wait(), 0);
    args = scenario;
    args.insert(args.end(), {"--processes", "--clock", "lockstep", "--max-rate", "100", "--record", log, "--csv", csv});
  }
  /// The run's CSV equals the in-process one at every row.
  void expect_equal() const {
    const TimeSeries r = read_csv(ref), g = read_csv(csv);
    ASSERT_EQ(g.size(), r.size());
    for (size_t i = 0; i < r.size(); ++i) {
      ASSERT_EQ(g.rudder_cmd_deg[i], r.rudder_cmd_deg[i]) << "t = " << r.t_s[i];
      ASSERT_EQ(g.rudder_deg[i], r.rudder_deg[i]) << "t = " << r.t_s[i];
      ASSERT_EQ(g.heading_deg[i], r.heading_deg[i]) << "t = " << r.t_s[i];
    }
  }
};
}  // namespace

TEST(Integration, AForeignShipCannotTakeTheAutopilotWhileTheRecorderStalls) {
  // Found by attack: in lockstep a 1 kHz SHIP_STATE stream from a new source
  // (heading +60 deg, the real ship's seq) plus seq-0 states from a third
  // source: the seq-0 states reset the recorder, the ship waited ~1 s for
  // its ack without a word, the autopilot found it silent for its 1 s
  // timeout, took the fake ship and steered the real one to -61.7 deg; and
  // convert chose the fake ship by its message count. Pausing the recorder
  // for 1.5 s did the same. Now the waiting ship repeats its state three
  // times per timeout, the recorder follows only its ship, and convert
  // applies the loop's rule: the real ship's CSV equals the in-process run.
  PidScenario sc("foreign_ship");
  LoopWatch watch;
  ASSERT_TRUE(watch.lcm.good());
  lcm::LCM& lcm = watch.lcm;
  auto& states = watch.states;
  auto& status = watch.status;
  Proc run(kBin + "/nomoto", sc.args);
  int64_t real = 0;
  ASSERT_TRUE(pump_until(lcm, 30, [&] {
    for (const auto& s : states.got)
      if (s.seq >= 20) real = s.source;
    return real != 0;
  })) << "the loop did not start";
  const pid_t rec = pid_of("nomoto-record " + sc.log);
  ASSERT_GT(rec, 0) << "no recorder";
  int rc = -1;
  bool paused = false, resumed = false;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  ship_state_t last{};
  for (int64_t i = 0; rc == -1 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(90); ++i) {
    // 1 kHz until the run ends (at most 90 s)
    for (const auto& s : states.got)
      if (s.source == real) last = s;
    ship_state_t fake = last;
    fake.source = 99999;
    fake.heading = last.heading + 60 * kRad;
    fake.utime = wall_utime();
    fake.status = ship_state_t::LOCKSTEP;
    lcm.publish("SHIP_STATE", &fake);
    if (i % 100 == 0) {  // and a third source's tick 0
      ship_state_t zero = good_state(0, 77777);
      zero.status = ship_state_t::LOCKSTEP;
      lcm.publish("SHIP_STATE", &zero);
    }
    const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!paused && since > 0.3) {
      kill(rec, SIGSTOP);  // the recorder stalls for 1.5 s
      paused = true;
    }
    if (paused && !resumed && since > 1.8) {
      kill(rec, SIGCONT);
      resumed = true;
    }
    states.got.clear();
    next += std::chrono::milliseconds(1);
    while (lcm.handleTimeout(0) > 0) {
    }
    std::this_thread::sleep_until(next);
    if (i % 50 == 0) rc = run.wait_for(0.001);
  }
  if (!resumed) kill(rec, SIGCONT);
  if (rc == -1) rc = run.wait_for(60);
  ASSERT_EQ(rc, 0) << "the run over LCM did not end normally";
  EXPECT_TRUE(resumed) << "the run ended before the recorder's stall was over";
  sc.expect_equal();
  bool foreign = false, takeover = false;
  for (const auto& s : status.got) {
    foreign = foreign || (s.alarms & autopilot_status_t::ALARM_FOREIGN_SOURCE);
    takeover = takeover || (s.alarms & autopilot_status_t::ALARM_TAKEOVER);
  }
  EXPECT_TRUE(foreign) << "the autopilot never flagged the foreign ships";
  EXPECT_FALSE(takeover) << "a foreign ship took over the autopilot";
}

TEST(Integration, AFakeRecorderAckCannotDisableTheHandshake) {
  // Found by attack: one RECORDER_ACK with acked_seq 1e9 from a foreign
  // source, then the recorder paused and killed: the ship ran on and exited
  // 0 with 997 of 3,001 ticks recorded. An ack now counts only from the
  // recorder the ship follows and only for a tick it has published: with the
  // recorder gone the ship waits (repeating its tick) and never advances.
  const std::string log = tmp("fake_ack.lcmlog");
  Proc recp(kBin + "/nomoto-record", {log});
  Proc gear(kBin + "/nomoto-gear", {"--clock", "lockstep"});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "lockstep", "--law", "hysteresis", "--delta", "10", "--psi", "10"});
  Proc ship(kBin + "/nomoto-ship", {"--clock", "lockstep", "--ship", ship_file("nomoto_freighter.toml"), "--duration",
                                    "300", "--max-rate", "200", "--wait-recorder", "--max-wait", "60"});
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(1000000);
  auto top = [&] {
    int64_t k = -1;
    for (const auto& s : states.got) k = std::max(k, s.seq);
    return k;
  };
  ASSERT_TRUE(pump_until(lcm, 30, [&] { return top() >= 50; })) << "the loop did not start";
  recorder_ack_t fake{};
  fake.source = 4242;
  fake.acked_seq = 1000000000;
  fake.acked_source = states.got.back().source;  // naming the real ship (copied from its states)
  for (int i = 0; i < 5; ++i) {
    fake.seq = i;
    fake.utime = wall_utime();
    lcm.publish("RECORDER_ACK", &fake);
    lcm.handleTimeout(5);
  }
  recp.stop(SIGKILL);
  pump_until(lcm, 0.5, [] { return false; });  // what was in flight arrives
  const int64_t at_kill = top();
  // the recorder is gone: while the ship waits it repeats its tick, never the next
  const int64_t repeats_before = static_cast<int64_t>(states.got.size());
  ASSERT_TRUE(pump_until(lcm, 10, [&] { return static_cast<int64_t>(states.got.size()) >= repeats_before + 6; }))
      << "the waiting ship fell silent";
  EXPECT_LE(top(), at_kill + 1) << "the ship ran on without its recorder";
  EXPECT_LT(at_kill, 3000) << "the run was over before the recorder was killed";
  EXPECT_TRUE(ship.alive());
  ship.stop(SIGTERM);
}

TEST(Integration, ARealtimeShipPausedTwoSecondsMissesTwentyTicksAndFlagsThem) {
  // Found by attack: a realtime ship paused 2 s reported "missed ticks 190"
  // (each late catch-up tick counted again for every tick it was late) and
  // flagged nothing in its states. A tick is missed once, when it starts more
  // than a tick late, and its state says LATE.
  Proc gear(kBin + "/nomoto-gear", {"--clock", "realtime"});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "realtime", "--law", "hysteresis", "--delta", "10", "--psi", "10"});
  const std::string err = tmp("paused_ship.err");
  Proc ship(kBin + "/nomoto-ship",
            {"--clock", "realtime", "--ship", ship_file("nomoto_freighter.toml"), "--duration", "8"}, err);
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Listener<ship_state_t> states;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(100000);
  ASSERT_TRUE(pump_until(lcm, 30, [&] { return !states.got.empty() && states.got.back().seq >= 20; }));
  kill(ship.pid, SIGSTOP);
  sleep_s(2.0);  // (the attack itself: a stall of 2 s)
  kill(ship.pid, SIGCONT);
  ASSERT_EQ(ship.wait_for(30), 0);
  pump_until(lcm, 0.5, [] { return false; });
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("missed ticks ");
  ASSERT_NE(at, std::string::npos) << text;
  const long missed = std::stol(text.substr(at + 13));
  EXPECT_GE(missed, 18) << text;  // 2 s of 0.1 s ticks, each once
  EXPECT_LE(missed, 23) << text;
  long flagged = 0;
  for (const auto& s : states.got) flagged += (s.status & ship_state_t::LATE) != 0;
  EXPECT_EQ(flagged, missed);
}

TEST(Integration, AHeldCourseOrderSurvivesARestartedAutopilotAndARogueOrderIsFlagged) {
  // Found by attack: a restarted autopilot forgot the operator's course (back
  // to 0 deg, rudder hard over, no alarm), and a rogue HEADING_SETPOINT at
  // 2 Hz beat the operator's, unflagged. `nomoto setpoint COURSE --hold`
  // keeps the order: it orders the course again whenever a status steers
  // another, and says so; the autopilot flags an order from a new source.
  Proc gear(kBin + "/nomoto-gear", {"--clock", "realtime"});
  const std::vector<std::string> pilot_args = {"--clock", "realtime", "--law", "pid", "--kp", "1.5", "--kd", "30"};
  auto pilot = std::make_unique<Proc>(kBin + "/nomoto-pilot", pilot_args);
  Proc ship(kBin + "/nomoto-ship",
            {"--clock", "realtime", "--ship", ship_file("nomoto_freighter.toml"), "--duration", "120"});
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Listener<autopilot_status_t> status;
  lcm.subscribe("AUTOPILOT_STATUS", &Listener<autopilot_status_t>::handle, &status)->setQueueCapacity(100000);
  auto steers = [&](double deg, int64_t not_source) {
    return [&, deg, not_source] {
      for (const auto& s : status.got)
        if (s.source != not_source && std::abs(s.setpoint - deg * kRad) < 1e-9 && s.answers_seq >= 0) return true;
      return false;
    };
  };
  ASSERT_TRUE(pump_until(lcm, 20, steers(0.0, 0))) << "the loop did not start";
  const std::string err = tmp("hold.err");
  Proc sender(kBin + "/nomoto", {"setpoint", "20", "--hold"}, err);
  ASSERT_TRUE(pump_until(lcm, 20, steers(20.0, 0))) << "the order was not taken";
  const int64_t first = status.got.back().source;
  pilot->stop(SIGKILL);
  status.got.clear();
  pilot = std::make_unique<Proc>(kBin + "/nomoto-pilot", pilot_args);
  // the new autopilot starts on 0 deg; the held order brings it back to 20
  EXPECT_TRUE(pump_until(lcm, 20, steers(20.0, first))) << "the restarted autopilot forgot the course";
  // a rogue order at 2 Hz: flagged by the autopilot, and the held order comes back
  heading_setpoint_t rogue{};
  rogue.source = 31337;
  rogue.setpoint = 50 * kRad;
  bool flagged = false;
  for (int i = 0; i < 4; ++i) {
    rogue.seq = i;
    rogue.utime = wall_utime();
    lcm.publish("HEADING_SETPOINT", &rogue);
    pump_until(lcm, 0.5, [&] {
      for (const auto& s : status.got) flagged = flagged || (s.alarms & autopilot_status_t::ALARM_SETPOINT_SOURCE);
      return false;
    });
  }
  EXPECT_TRUE(flagged) << "the autopilot never flagged the rogue order";
  status.got.clear();
  EXPECT_TRUE(pump_until(lcm, 10, steers(20.0, 0))) << "the held order did not come back";
  kill(sender.pid, SIGTERM);  // the operator stops holding
  EXPECT_EQ(sender.wait_for(10), 0);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("ordering it again"), std::string::npos) << text;
}

TEST(Integration, ARogueAutopilotCannotTakeTheGearWhileTheShipIsStalled) {
  // Found under load: a rogue 50 Hz RUDDER_CMD took the gear in a lockstep run
  // whose ship was starved of CPU for over a second (its autopilot, with no
  // state to answer, fell silent; the run then waited 30 s and failed). In
  // lockstep the gear and the ship count silence in the ship's own states:
  // a ship stopped for 2 s makes nobody silent, and the run equals the
  // in-process one.
  PidScenario sc("stalled_ship");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  Listener<rudder_state_t> states;
  lcm.subscribe("RUDDER_STATE", &Listener<rudder_state_t>::handle, &states)->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", sc.args);
  ASSERT_TRUE(pump_until(lcm, 30, [&] {
    for (const auto& st : states.got)
      if (st.answers_seq >= 20) return true;
    return false;
  })) << "the loop did not start";
  const pid_t ship = pid_of("nomoto-ship", run.pid);
  ASSERT_GT(ship, 0);
  bool stopped = false, resumed = false;
  const int rc = rogue_autopilot_until_done(lcm, run, [&](double since) {
    if (!stopped && since > 0.2) kill(ship, SIGSTOP), stopped = true;
    if (stopped && !resumed && since > 2.2) kill(ship, SIGCONT), resumed = true;
  });
  if (!resumed) kill(ship, SIGCONT);
  ASSERT_EQ(rc, 0) << "the run over LCM did not end normally";
  EXPECT_TRUE(resumed);
  sc.expect_equal();
}

TEST(Integration, TwoShipsOnOneUrlNeverAdvanceOnEachOthersAnswers) {
  // Found by attack: two ships started together on one URL both exited 0;
  // ship A "finished" with only half its states answered (it advanced on
  // answers meant for B: answers_seq did not say which ship was answered),
  // and convert kept B only. Now every answer names its ship
  // (answers_source): A runs as if alone (its CSV equals the in-process
  // run), B waits at tick 0, both flag OTHER_SHIP, B runs once A is done,
  // and convert writes each ship's run as its own CSV.
  const std::string log = tmp("two_ships.lcmlog"), csv = tmp("two_ships.csv");
  const std::string ship_f = ship_file("nomoto_freighter.toml");
  const Ship ship = load_ship(ship_f);
  const GearParams g = effective_gear(ship);
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  // the handshake recorder (the stock logger drops messages on a loaded
  // machine): its acks name the ship too, so both the answers on
  // RUDDER_STATE and the acks must name it for B to wait (either alone let
  // B advance on A's ticks)
  Proc rec(kBin + "/nomoto-record", {log});
  Proc gear(kBin + "/nomoto-gear", {"--clock", "lockstep", "--max-deg", num(g.max_deg), "--rate-degps",
                                    num(g.rate_degps), "--lag-s", num(g.lag_s), "--deadzone-deg", num(g.deadzone_deg)});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "lockstep", "--law", "hysteresis", "--delta", "10", "--psi", "10",
                                      "--setpoint", "0", "--max-rudder-deg", num(g.max_deg)});
  LoopWatch watch;
  ASSERT_TRUE(watch.lcm.good());
  lcm::LCM& lcm = watch.lcm;
  auto& states = watch.states;
  auto& status = watch.status;
  ASSERT_TRUE(pump_until(lcm, 20, [&] { return !status.got.empty(); })) << "no autopilot";
  const std::vector<std::string> a_args = {"--clock", "lockstep", "--ship", ship_f, "--duration", "30",
                                           "--max-rate", "100", "--wait-recorder"};
  std::vector<std::string> b_args = a_args;
  b_args[5] = "20";  // --duration
  Proc a(kBin + "/nomoto-ship", a_args), b(kBin + "/nomoto-ship", b_args);
  ASSERT_EQ(a.wait_for(60), 0) << "ship A";
  ASSERT_EQ(b.wait_for(60), 0) << "ship B";
  pump_until(lcm, 0.5, [] { return false; });
  rec.stop();
  // the ship the loop followed first (the autopilot heard it first) runs
  // first; the other waits at its tick 0 until the first is done
  int64_t first = 0;
  size_t first_end = 0;
  std::map<int64_t, int64_t> top;
  for (size_t i = 0; i < states.got.size(); ++i) {
    const auto& s = states.got[i];
    top[s.source] = std::max(top[s.source], s.seq);
    if (!first && (s.status & ship_state_t::END)) first = s.source, first_end = i;
  }
  ASSERT_EQ(top.size(), 2u);
  ASSERT_NE(first, 0);
  const int64_t second = first == top.begin()->first ? top.rbegin()->first : top.begin()->first;
  const bool a_first = top[first] == 300;  // A: 30 s, B: 20 s
  EXPECT_EQ(top[second], a_first ? 200 : 300);
  bool first_flag = false, second_flag = false;
  for (size_t i = 0; i < states.got.size(); ++i) {
    const auto& s = states.got[i];
    if (s.source == first) first_flag = first_flag || (s.status & ship_state_t::OTHER_SHIP);
    if (s.source == second) second_flag = second_flag || (s.status & ship_state_t::OTHER_SHIP);
    if (i < first_end && s.source == second) ASSERT_EQ(s.seq, 0) << "the second ship advanced while the first ran";
  }
  EXPECT_TRUE(first_flag) << "the first ship never flagged OTHER_SHIP";
  EXPECT_TRUE(second_flag) << "the second ship never flagged OTHER_SHIP";
  // convert: each ship's run as its own CSV, the first equal to the in-process run
  Proc convert(kBin + "/nomoto", {"convert", log, "--csv", csv});
  ASSERT_EQ(convert.wait_for(30), 0);
  const TimeSeries r1 = read_csv(csv), r2 = read_csv(tmp("two_ships.run2.csv"));
  Hysteresis law(10 * kRad, 10 * kRad);
  LoopOptions o;
  o.duration_s = a_first ? 30 : 20;
  const TimeSeries ref = run_law(ship, law, o).series;
  ASSERT_EQ(r1.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(r1.rudder_cmd_deg[i], ref.rudder_cmd_deg[i]) << "t = " << ref.t_s[i];
    ASSERT_NEAR(r1.heading_deg[i], ref.heading_deg[i], 0.01) << "t = " << ref.t_s[i];
  }
  ASSERT_EQ(r2.size(), a_first ? 201u : 301u);
  EXPECT_EQ(r2.rudder_cmd_missing(), 0u);
  const auto runs = read_lcm_runs(log);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].ship_source, first);
  EXPECT_EQ(runs[1].ship_source, second);
  std::filesystem::remove(log);
}

TEST(Integration, AForeignRudderHeardFirstAtStartUpCannotStartTheRunHardOver) {
  // Found by attack: a foreign RUDDER_STATE heard first at start-up started
  // the run with the rudder at 35 deg, and a rudder that moved 35 deg in one
  // 0.1 s tick (the gear's rate is 2.32 deg/s) was accepted and recorded: no
  // continuity check against the gear's own limits. Now a source first heard
  // before the run must have its rudder at rest (unless it answered ticks of
  // a running loop), and no source's rudder may move faster than the gear:
  // the injector, publishing from before the loop starts to its end, is
  // rejected, and the run equals the in-process one.
  PidScenario sc("rudder_first");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  rudder_state_t fake{};
  fake.source = 31337;
  fake.answers_seq = -1;
  fake.angle = fake.commanded = fake.target = 35 * kRad;
  fake.at_limit = true;
  fake.limit_flags = 1;
  auto inject = [&](int64_t i) {
    fake.seq = i;
    fake.utime = wall_utime();
    lcm.publish("RUDDER_STATE", &fake);
  };
  for (int64_t i = 0; i < 20; ++i) {  // 1 s of it before the loop starts
    inject(i);
    sleep_s(0.05);
  }
  Proc run(kBin + "/nomoto", sc.args, tmp("rudder_first.stderr"));
  int rc = -1;
  for (int64_t i = 20; rc == -1 && i < 20 * 120; ++i) {  // 20 Hz until the run ends (at most 2 min)
    inject(i);
    lcm.handleTimeout(50);
    rc = run.wait_for(0.001);
  }
  if (rc == -1) run.stop(SIGTERM);
  std::ifstream err(tmp("rudder_first.stderr"));
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  ASSERT_EQ(rc, 0) << "the run over LCM did not end normally: " << text.substr(text.size() > 4000 ? text.size() - 4000 : 0);
  sc.expect_equal();
  EXPECT_NE(text.find("from source 31337: the rudder at 35.00 deg, 35.00 deg from rest"),
            std::string::npos)
      << text.substr(0, 2000);
}

TEST(Integration, ACopiedShipSourceWithAJumpedHeadingOrTimeIsRejected) {
  // Physics bounds a message: a spoofer that copies the real ship's source
  // and publishes its next tick ahead of it, with the heading 60 deg off
  // (or its time far ahead of the run), used to be taken by the autopilot
  // (the real tick then arrived as a duplicate). Now the autopilot refuses
  // a heading that jumps more than the yaw rates allow and a time that is
  // not the source's tick times its tick length, and convert, which finds
  // the copies in the recording ahead of the real ticks, does the same: the
  // run equals the in-process one.
  PidScenario sc("copied_ship");
  LoopWatch watch;
  ASSERT_TRUE(watch.lcm.good());
  lcm::LCM& lcm = watch.lcm;
  auto& states = watch.states;
  auto& status = watch.status;
  Proc run(kBin + "/nomoto", sc.args);
  int rc = -1;
  int64_t spoofed_up_to = -1, spoofs = 0;
  constexpr int32_t kMark = -777;
  const auto t0 = std::chrono::steady_clock::now();
  while (rc == -1 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(90)) {
    lcm.handleTimeout(2);
    for (const auto& s : states.got) {
      if ((s.status & ship_state_t::REPEAT) || s.seq <= spoofed_up_to || s.rejected == kMark) continue;
      ship_state_t fake = s;  // the real source, its next tick, ahead of it
      fake.rejected = kMark;  // (this test hears its own copies: never copies them)
      fake.seq = s.seq + 1;
      fake.t_sim = s.t_sim + 0.1;
      if (fake.seq % 2) fake.heading = s.heading + 60 * kRad;
      else fake.t_sim = 1e6;
      fake.utime = wall_utime();
      lcm.publish("SHIP_STATE", &fake);
      spoofed_up_to = s.seq;
      ++spoofs;
    }
    states.got.clear();
    rc = run.poll();
  }
  if (rc == -1) rc = run.wait_for(60);
  ASSERT_EQ(rc, 0) << "the run over LCM did not end normally";
  EXPECT_GT(spoofs, 250);
  sc.expect_equal();
  int32_t range = 0;
  for (const auto& s : status.got) range = std::max(range, s.rejected_range);
  EXPECT_GT(range, 100) << "the autopilot did not refuse the copies";
}

TEST(Integration, ASeqZeroFloodThroughARunNeitherStallsNorEndsIt) {
  // Found by attack (finding 4): seq-0 SHIP_STATE from a foreign source at
  // 1 kHz stalled a lockstep loop for as long as it lasted (21 s for 20 s)
  // and, for 40 s, ended it ("tick 172 unanswered for 30 s", exit 5). Here
  // the flood, from three foreign sources, begins once the loop runs and
  // lasts to its end (301 ticks paced at 10 Hz: 30 s): the run ends
  // normally and its CSV equals the in-process run. (A flood already there
  // when the loop starts is heard first: README, "Trust and exposure".)
  PidScenario sc("seq0_flood");
  for (size_t i = 0; i + 1 < sc.args.size(); ++i)
    if (sc.args[i] == "--max-rate") sc.args[i + 1] = "10";
  LoopWatch watch;
  ASSERT_TRUE(watch.lcm.good());
  lcm::LCM& lcm = watch.lcm;
  Proc run(kBin + "/nomoto", sc.args);
  ASSERT_TRUE(pump_until(lcm, 30, [&] {
    for (const auto& s : watch.states.got)
      if (s.seq >= 20) return true;
    return false;
  })) << "the loop did not start";
  int rc = -1;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  long sent = 0;
  for (int64_t i = 0; rc == -1 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120); ++i) {
    ship_state_t zero = good_state(0, 55555 + i % 3);  // 1 kHz of tick 0 from three sources
    zero.status = ship_state_t::LOCKSTEP;
    lcm.publish("SHIP_STATE", &zero);
    ++sent;
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    if (i % 50 == 0) rc = run.poll();
  }
  if (rc == -1) rc = run.wait_for(60);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("flood: %ld seq-0 states over %.1f s of the run\n", sent, wall);
  ASSERT_EQ(rc, 0) << "the run over LCM did not end normally";
  EXPECT_GT(sent, 20000);  // the flood ran through the run (30 s at 1 kHz, less what a loaded machine loses)
  sc.expect_equal();
}

TEST(Integration, AShipWhoseAutopilotFollowsAnotherShipSaysSoWhenItGivesUp) {
  // The limit of the first-heard rule: a foreign SHIP_STATE stream already
  // there when the loop starts is the ship the autopilot hears first, and
  // the real ship is never answered. It gives up after --max-wait, and says
  // why: another ship on its URL, and what to do.
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  const std::string err = tmp("heard_first.stderr");
  Proc gear(kBin + "/nomoto-gear", {"--clock", "lockstep"});
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "lockstep", "--law", "hysteresis", "--delta", "10", "--psi", "10"});
  auto flood = [&](double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (int64_t i = 0; std::chrono::steady_clock::now() < end; ++i) {
      ship_state_t fake = good_state(0, 44444);
      fake.status = ship_state_t::LOCKSTEP;
      lcm.publish("SHIP_STATE", &fake);
      sleep_s(0.01);
    }
  };
  flood(1.0);  // heard first
  Proc ship(kBin + "/nomoto-ship", {"--clock", "lockstep", "--ship", ship_file("nomoto_freighter.toml"), "--duration",
                                    "10", "--max-wait", "3"},
            err);
  int rc = -1;
  for (int i = 0; rc == -1 && i < 300; ++i) {
    flood(0.1);
    rc = ship.poll();
  }
  ASSERT_EQ(rc, 5) << "the ship did not give up";
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("ship: another ship (source 44444) published SHIP_STATE on this URL meanwhile"),
            std::string::npos)
      << text.substr(0, 3000);
}
