// Integration tests of the loop: lockstep and realtime runs, recordings, replay, course orders, a paused ship. The real processes (nomoto-ship,
// nomoto-gear, nomoto-pilot, nomoto-record, the stock lcm-logger and
// lcm-logplayer) over real LCM udpm://, in a private network namespace
// (ctest runs this binary through scripts/netns-run); tests/lcm_harness.hpp.
#include "lcm_harness.hpp"

#include <iterator>
#include <sstream>

TEST(Integration, LockstepRecordingMatchesInProcessRun) {
  // A lockstep run and the in-process run of the same scenario: same ticks,
  // heading within 0.01 deg (here: identical to the CSV's 6 decimals). The
  // handshake recording has no sequence gap on any channel.
  const std::string log = tmp("zz.lcmlog"), csv = tmp("zz.csv");
  Proc run(kBin + "/nomoto", {"run", "--processes", "--ship", ship_file("nomoto_freighter.toml"), "--law",
                              "hysteresis", "--delta", "10", "--psi", "10", "--duration", "600", "--record", log});
  ASSERT_EQ(run.wait_for(120), 0);
  ASSERT_EQ(convert_log(log, csv), 0);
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
  ASSERT_EQ(convert_log(log, csv), 0);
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
  Proc run(kBin + "/nomoto", {"run", "--processes", "--ship", ship_file("nomoto_freighter.toml"), "--law",
                              "hysteresis", "--duration", "5", "--record", log});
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

namespace {
/// Datagrams the kernel dropped at the UDP sockets bound to `port` on every
/// address (/proc/net/udp's last column; a socket filter's drops count there).
long udp_drops_on(int port) {
  std::ifstream f("/proc/net/udp");
  std::string line;
  std::getline(f, line);  // (the header)
  char want[16];
  std::snprintf(want, sizeof want, "00000000:%04X", port);
  long drops = 0;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::vector<std::string> col{std::istream_iterator<std::string>(in), {}};
    if (col.size() > 2 && col[1] == want) drops += std::stol(col.back());
  }
  return drops;
}
bool file_has(const std::string& path, const std::string& text) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str().find(text) != std::string::npos;
}
}  // namespace

TEST(Integration, AProcessIsWokenOnlyByTheChannelsItReads) {
  // On one udpm group every datagram reached every process: LCM's receive
  // thread woke for each and dropped the channels the process did not read
  // (a lockstep step: 17 context switches, 12 of them for such messages).
  // The kernel now drops them at the socket (delivery_filter.hpp): with the
  // gear and the autopilot running, 400 messages on channels neither reads
  // are dropped at both sockets, counted in /proc/net/udp, and the loop still
  // gets every message it reads.
  const std::string gear_err = tmp("wake_gear.err"), pilot_err = tmp("wake_pilot.err");
  Proc gear(kBin + "/nomoto-gear", {"--clock", "lockstep"}, gear_err);
  Proc pilot(kBin + "/nomoto-pilot", {"--clock", "lockstep", "--law", "pid", "--setpoint", "10"}, pilot_err);
  const std::string said = "LCM: the kernel delivers only its 2 channels";
  for (int i = 0; i < 1000 && !(file_has(gear_err, said) && file_has(pilot_err, said)); ++i) sleep_s(0.01);
  ASSERT_TRUE(file_has(gear_err, said)) << "the gear did not filter its deliveries";
  ASSERT_TRUE(file_has(pilot_err, said)) << "the autopilot did not filter its deliveries";
  const long before = udp_drops_on(7667);
  lcm::LCM lcm;  // (it only publishes: it opens no receiving socket of its own)
  ASSERT_TRUE(lcm.good());
  nomoto::rudder_state_t unread{};
  for (int i = 0; i < 200; ++i) {
    unread.seq = i;
    lcm.publish("RUDDER_STATE", &unread);  // the ship's, and no ship runs
    lcm.publish("NOBODY_READS_THIS", &unread);
  }
  long dropped = 0;
  for (int i = 0; i < 1000 && (dropped = udp_drops_on(7667) - before) < 800; ++i) sleep_s(0.01);
  // (at least: the gear's and autopilot's own publications count too)
  EXPECT_GE(dropped, 800) << "400 messages nobody here reads, dropped at 2 sockets";
  // what they read still reaches them: the autopilot answers a ship state
  Listener<rudder_cmd_t> cmds;
  lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds);
  const auto s = good_state(0, 4242);
  ASSERT_TRUE(pump_until(lcm, 10, [&] {
    lcm.publish("SHIP_STATE", &s);
    for (const auto& c : cmds.got)
      if (c.answers_source == 4242) return true;
    return false;
  })) << "the autopilot no longer hears SHIP_STATE";
}
