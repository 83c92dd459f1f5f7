// Integration tests of what a process trusts: rejected states and commands, rogue and foreign sources, poisoned messages, two ships on one URL. The real processes (nomoto-ship,
// nomoto-gear, nomoto-pilot, nomoto-record, the stock lcm-logger and
// lcm-logplayer) over real LCM udpm://, in a private network namespace
// (ctest runs this binary through scripts/netns-run); tests/lcm_harness.hpp.
#include "lcm_harness.hpp"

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
