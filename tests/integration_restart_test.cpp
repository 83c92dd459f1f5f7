// Integration tests of processes that stop, stall and restart: safe states, recovery, runs kept apart. The real processes (nomoto-ship,
// nomoto-gear, nomoto-pilot, nomoto-record, the stock lcm-logger and
// lcm-logplayer) over real LCM udpm://, in a private network namespace
// (ctest runs this binary through scripts/netns-run); tests/lcm_harness.hpp.
#include "lcm_harness.hpp"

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
