#pragma once
// What the integration tests share (tests/integration_*_test.cpp): a scratch
// folder, LCM pumping and listeners, a watch of the loop's states and
// statuses, ship states made by hand, a rogue autopilot, an autopilot under
// test fed by the test, and the PID scenario of the trust tests. Each test
// binary runs inside a private network namespace (scripts/netns-run).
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
#include <stdexcept>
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
/// test passed or failed (ctest runs each test in a process of its own);
/// fresh (mkdtemp), so that a run never reads what an earlier one with the
/// same pid left (a test stopped by its timeout leaves its folder).
struct ScratchDir {
  std::filesystem::path dir = [] {
    std::string t = (std::filesystem::temp_directory_path() / "nomoto_it_XXXXXX").string();
    if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp " + t);
    return std::filesystem::path(t);
  }();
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

namespace {
/// `nomoto convert LOG --csv CSV` (30 s at most): its exit code.
[[maybe_unused]] int convert_log(const std::string& log, const std::string& csv) {
  Proc conv(kBin + "/nomoto", {"convert", log, "--csv", csv});
  return conv.wait_for(30);
}
}  // namespace
