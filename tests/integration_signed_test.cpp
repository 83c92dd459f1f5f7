// Integration tests of the signed loop (issue 38; README, "Trust and
// exposure"): rogues that copy the loop's own source ids and sequence
// numbers, which an unsigned loop cannot tell from its processes, against a
// loop whose processes sign and verify every message with the rig's key.
// Each is stated as "the run's CSV equals the in-process reference at every
// row" (lockstep) or as what the autopilot answered (realtime). The real
// processes over real LCM udpm://, in a private network namespace (ctest
// runs this binary through scripts/netns-run); tests/lcm_harness.hpp.
#include <atomic>
#include <mutex>
#include <set>

#include "lcm_harness.hpp"
#include "nomoto/lcm/decode.hpp"

namespace {

/// A key made by `nomoto keygen` for this test process.
std::string rig_key() {
  static const std::string path = [] {
    const std::string p = tmp("rig.key");
    EXPECT_EQ(Proc(kBin + "/nomoto", {"keygen", p}).wait(), 0);
    return p;
  }();
  return path;
}

/// The PID scenario of the trust tests, signed: --key for every process.
struct SignedScenario : PidScenario {
  explicit SignedScenario(const std::string& name) : PidScenario(name) {
    args.insert(args.end(), {"--key", rig_key()});
  }
};

/// `nomoto convert LOG --key KEY --csv CSV`: its exit code, stdout in *out.
int convert_signed(const std::string& log, const std::string& csv, std::string* out) {
  const std::string txt = csv + ".txt";
  const std::string cmd = "'" + kBin + "/nomoto' convert '" + log + "' --key '" + rig_key() + "' --csv '" + csv +
                          "' > '" + txt + "' 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(txt);
  std::stringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// Pumps `lcm` while `run` goes (90 s at most); `each()` after every wake-up.
int pump_while_running(lcm::LCM& lcm, Proc& run, const std::function<void()>& each = {}) {
  int rc = -1;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (rc == -1 && std::chrono::steady_clock::now() < end) {
    lcm.handleTimeout(10);
    if (each) each();
    rc = run.poll();
  }
  return rc == -1 ? run.wait_for(30) : rc;
}

}  // namespace

TEST(SignedLoop, ARogueCopyingTheShipsIdAndTicksCannotSteerTheShipNorFalsifyTheRecording) {
  // Found by attack (finding 1): a rogue that listens to SHIP_STATE and,
  // after each real tick k, sends tick k+1 with the ship's own source id and
  // the heading ramped away at 1 deg/s steered the ship to -59 deg in
  // lockstep while the autopilot saw +1; its heading was in the CSV.
  SignedScenario s("copied_id");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  std::set<std::pair<int64_t, double>> sent;  // (seq, heading) of the rogue's own states
  long forged = 0;
  struct Copier {
    lcm::LCM* lcm;
    std::set<std::pair<int64_t, double>>* sent;
    long* forged;
    void handle(const lcm::ReceiveBuffer*, const std::string&, const ship_state_t* m) {
      if (sent->count({m->seq, m->heading})) return;  // its own
      ship_state_t f = *m;
      f.seq = m->seq + 1;
      f.t_sim = m->t_sim + 0.1;
      f.heading = m->heading + (f.t_sim * 1.0) * kRad;  // 1 deg/s away
      f.status = ship_state_t::LOCKSTEP;
      f.utime = wall_utime();
      sent->insert({f.seq, f.heading});
      lcm->publish("SHIP_STATE", &f);
      ++*forged;
    }
  } copier{&lcm, &sent, &forged};
  lcm.subscribe("SHIP_STATE", &Copier::handle, &copier)->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", s.args, tmp("copied_id.err"));
  EXPECT_EQ(pump_while_running(lcm, run), 0);
  EXPECT_GT(forged, 100) << "the rogue never ran";
  s.expect_equal();
  std::string out;
  EXPECT_EQ(convert_signed(s.log, tmp("copied_id2.csv"), &out), 0) << out;
  EXPECT_NE(out.find("not signed with the key"), std::string::npos) << out;
  // the key is in no recording: neither its bytes nor its hex digits
  std::ifstream kf(rig_key());
  std::string hex;
  std::getline(kf, hex);
  std::string bytes;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  std::ifstream lf(s.log, std::ios::binary);
  const std::string logged((std::istreambuf_iterator<char>(lf)), std::istreambuf_iterator<char>());
  EXPECT_GT(logged.size(), 10000u);
  EXPECT_EQ(logged.find(bytes.substr(0, 8)), std::string::npos);
  EXPECT_EQ(logged.find(hex.substr(0, 16)), std::string::npos);
}

TEST(SignedLoop, TwoSpoofedPacketsWithTheRealIdAndAJumpedSeqNeitherEndNorResetTheLoop) {
  // Found by attack (finding 3): two packets with the ship's source id and
  // its seq + 500,000 ended a lockstep run with exit 5 at tick 180 (the
  // autopilot and the gear reset: "ship time went back").
  SignedScenario s("jumped_seq");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  int spoofed = 0;
  struct Spoofer {
    lcm::LCM* lcm;
    int* spoofed;
    void handle(const lcm::ReceiveBuffer*, const std::string&, const ship_state_t* m) {
      if (*spoofed >= 2 || m->seq != 100 || m->seq > 500000) return;
      for (int i = 0; i < 2; ++i) {
        ship_state_t f = *m;
        f.seq = m->seq + 500000 + i;
        f.t_sim = f.seq * 0.1;
        f.status = ship_state_t::LOCKSTEP;
        lcm->publish("SHIP_STATE", &f);
        ++*spoofed;
      }
    }
  } spoofer{&lcm, &spoofed};
  lcm.subscribe("SHIP_STATE", &Spoofer::handle, &spoofer)->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", s.args, tmp("jumped_seq.err"));
  EXPECT_EQ(pump_while_running(lcm, run), 0);
  EXPECT_EQ(spoofed, 2);
  s.expect_equal();
}

TEST(SignedLoop, ARogueRudderStateAnsweringATickNeverStartsTheRunHardOver) {
  // Found by attack (finding 6): a RUDDER_STATE at 35 deg claiming
  // answers_seq 5, sent before the real gear answered, started a lockstep run
  // hard over; the real gear was then rejected and the ship gave up.
  SignedScenario s("rogue_rudder");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  long sent = 0;
  struct Rogue {
    lcm::LCM* lcm;
    long* sent;
    void handle(const lcm::ReceiveBuffer*, const std::string&, const ship_state_t* m) {
      rudder_state_t r{};
      r.utime = wall_utime();
      r.seq = m->seq;
      r.source = 4242;
      r.answers_seq = m->seq <= 5 ? 5 : m->seq;
      r.answers_source = m->source;
      r.t_sim = m->t_sim;
      r.angle = r.commanded = r.target = 35 * kRad;
      lcm->publish("RUDDER_STATE", &r);
      ++*sent;
    }
  } rogue{&lcm, &sent};
  lcm.subscribe("SHIP_STATE", &Rogue::handle, &rogue)->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", s.args, tmp("rogue_rudder.err"));
  EXPECT_EQ(pump_while_running(lcm, run), 0);
  EXPECT_GT(sent, 100);
  s.expect_equal();
}

TEST(SignedLoop, AcksForgedWithTheRecordersIdWhileItIsStoppedLeaveNoHole) {
  // Found by attack (finding 4): with the recorder stopped for 3 s, acks
  // forged with its source id let the lockstep ship run on: a 25 s hole in
  // the recording, and run, convert and fit all exited 0.
  SignedScenario s("forged_acks");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  int64_t recorder_source = 0;
  long forged = 0;
  bool stopped = false, resumed = false;
  std::chrono::steady_clock::time_point stopped_at;
  pid_t recorder = 0;
  struct Acks {
    int64_t* source;
    void handle(const lcm::ReceiveBuffer*, const std::string&, const recorder_ack_t* m) {
      if (m->source != 777) *source = m->source;
    }
  } acks{&recorder_source};
  int64_t last_tick = -1;
  struct States {
    lcm::LCM* lcm;
    int64_t* recorder_source;
    long* forged;
    bool* stopped;
    bool* resumed;
    int64_t* last_tick;
    void handle(const lcm::ReceiveBuffer*, const std::string&, const ship_state_t* m) {
      *last_tick = std::max(*last_tick, m->seq);
      if (!*stopped || *resumed || *recorder_source == 0) return;
      recorder_ack_t a{};  // the tick acknowledged, in the recorder's name
      a.utime = wall_utime();
      a.seq = 1000000 + m->seq;
      a.source = *recorder_source;
      a.acked_seq = m->seq;
      a.acked_source = m->source;
      lcm->publish("RECORDER_ACK", &a);
      ++*forged;
    }
  } states{&lcm, &recorder_source, &forged, &stopped, &resumed, &last_tick};
  lcm.subscribe("RECORDER_ACK", &Acks::handle, &acks)->setQueueCapacity(100000);
  lcm.subscribe("SHIP_STATE", &States::handle, &states)->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", s.args, tmp("forged_acks.err"));
  const int rc = pump_while_running(lcm, run, [&] {
    if (!stopped && recorder_source != 0 && last_tick >= 50) {  // mid-run
      recorder = pid_of("nomoto-record", run.pid);
      if (recorder > 0 && kill(recorder, SIGSTOP) == 0) {
        stopped = true;
        stopped_at = std::chrono::steady_clock::now();
      }
    }
    if (stopped && !resumed && std::chrono::steady_clock::now() - stopped_at > std::chrono::seconds(3)) {
      kill(recorder, SIGCONT);
      resumed = true;
    }
  });
  if (stopped && !resumed) kill(recorder, SIGCONT);
  EXPECT_EQ(rc, 0);
  ASSERT_TRUE(stopped) << "the recorder was never found";
  EXPECT_GT(forged, 0) << "no ack was forged: the ship did not run while the recorder was stopped";
  s.expect_equal();
  std::string out;
  EXPECT_EQ(convert_signed(s.log, tmp("forged_acks2.csv"), &out), 0) << out;
}

namespace {
/// A realtime PID run of 20 s, its ship stopped (SIGSTOP) for 3 s at tick
/// ~60, a foreign ship publishing SHIP_STATE at 10 Hz from tick ~20 on.
/// The commands the autopilot sent to the foreign ship, and the real ship's
/// ticks after tick 100 with how many of them were answered.
struct StallOutcome {
  long to_foreign = 0, after = 0, after_answered = 0;
};
StallOutcome stall_with_a_foreign_ship(bool with_key) {
  StallOutcome o;
  const std::string log = tmp(with_key ? "stall_signed.lcmlog" : "stall.lcmlog");
  std::vector<std::string> args = {"run", "--ship", ship_file("nomoto_freighter.toml"), "--law", "pid", "--setpoint",
                                   "20", "--duration", "20", "--processes", "--clock", "realtime", "--record", log};
  if (with_key) args.insert(args.end(), {"--key", rig_key()});
  Proc run(kBin + "/nomoto", args, log + ".err");
  lcm::LCM lcm;
  EXPECT_TRUE(lcm.good());
  Listener<ship_state_t> states;
  Listener<rudder_cmd_t> cmds;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(1000000);
  lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds)->setQueueCapacity(1000000);
  const int64_t foreign = 999;
  int64_t k = 0, real_ticks_heard = 0;
  auto last_foreign = std::chrono::steady_clock::now();
  pid_t ship = 0;
  bool stopped = false, resumed = false;
  std::chrono::steady_clock::time_point stopped_at;
  const int rc = pump_while_running(lcm, run, [&] {
    const auto now = std::chrono::steady_clock::now();
    real_ticks_heard = 0;
    for (const auto& st : states.got) real_ticks_heard += st.source != foreign;
    if (real_ticks_heard > 20 && now - last_foreign > std::chrono::milliseconds(100)) {  // the foreign ship, 10 Hz
      ship_state_t f = good_state(k++, foreign);
      lcm.publish("SHIP_STATE", &f);
      last_foreign = now;
    }
    if (!stopped && real_ticks_heard > 60) {
      ship = pid_of("nomoto-ship", run.pid);
      if (ship > 0 && kill(ship, SIGSTOP) == 0) stopped = true, stopped_at = now;
    }
    if (stopped && !resumed && now - stopped_at > std::chrono::seconds(3)) {
      kill(ship, SIGCONT);
      resumed = true;
    }
  });
  if (stopped && !resumed) kill(ship, SIGCONT);
  EXPECT_EQ(rc, 0);
  EXPECT_TRUE(resumed);
  int64_t real = 0;
  for (const auto& st : states.got)
    if (st.source != foreign) real = st.source;
  std::set<int64_t> real_ticks, answered;
  for (const auto& st : states.got)
    if (st.source == real) real_ticks.insert(st.seq);
  for (const auto& c : cmds.got) {
    if (c.answers_source == foreign) ++o.to_foreign;
    if (c.answers_source == real && c.answers_seq >= 0) answered.insert(c.answers_seq);
  }
  for (int64_t t : real_ticks)
    if (t > 100) ++o.after, o.after_answered += answered.count(t);
  return o;
}
}  // namespace

TEST(SignedLoop, ARealtimeShipStallNeverHandsTheAutopilotToAnUnsignedShip) {
  // Found by attack (finding 5): a realtime ship stopped for 3 s handed the
  // autopilot to a foreign ship for the rest of the run (72 of 601 ticks
  // answered). Signed, the foreign ship is never heard; every tick after
  // the stall is answered (a realtime tick may go unanswered where the
  // autopilot's answer crossed the next state: at most a few).
  const StallOutcome o = stall_with_a_foreign_ship(true);
  EXPECT_EQ(o.to_foreign, 0);
  EXPECT_GT(o.after, 50);
  EXPECT_GE(o.after_answered, o.after - 5) << o.after_answered << " of " << o.after << " ticks after the stall answered";
}

TEST(UnsignedLoop, AfterARealtimeShipStallTheAutopilotReturnsToTheShip) {
  // The same unsigned: the foreign ship takes the autopilot while the real
  // one is silent (the take-over rule cannot tell a stall from a restart
  // then), but the real ship heard again is followed again at once.
  const StallOutcome o = stall_with_a_foreign_ship(false);
  EXPECT_LE(o.to_foreign, 35) << "the foreign ship kept the autopilot after the stall";
  EXPECT_GT(o.after, 50);
  EXPECT_GE(o.after_answered, o.after - 5) << o.after_answered << " of " << o.after << " ticks after the stall answered";
}

namespace {
/// Every message heard on every channel, as raw bytes (trailers and all).
struct RawCapture {
  bool on = true;
  std::vector<std::pair<std::string, std::vector<unsigned char>>> got;
  std::vector<std::chrono::steady_clock::time_point> at;
  void handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (!on) return;
    const auto* p = static_cast<const unsigned char*>(rbuf->data);
    got.emplace_back(channel, std::vector<unsigned char>(p, p + rbuf->data_size));
    at.push_back(std::chrono::steady_clock::now());
  }
};
}  // namespace

TEST(SignedLoop, AnEarlierShipsSignedStreamReplayedIntoANewLoopIsStale) {
  // Found by attack: a ship's signed states captured by a rogue and replayed
  // at their own pace into a loop started right after took the autopilot
  // (it answered the ghost and ignored the real ship); the gear followed,
  // the ship failed in the solver, and convert --key wrote the ghost as the
  // run. A live receiver now takes a message only within 2 s of its
  // publish time: a stream replayed later is stale.
  const std::string key = rig_key(), log = tmp("ghost.lcmlog");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  RawCapture cap;
  lcm.subscribe("SHIP_STATE", &RawCapture::handle, &cap)->setQueueCapacity(100000);
  {
    Proc ghost(kBin + "/nomoto-ship", {"--ship", ship_file("nomoto_freighter.toml"), "--clock", "realtime", "--heading0",
                                       "40", "--duration", "4", "--key", key},
               tmp("ghost_ship.err"));
    pump_until(lcm, 20, [&] { return ghost.poll() != -1; });
  }
  cap.on = false;
  ASSERT_GT(cap.got.size(), 30u);
  Proc run(kBin + "/nomoto", {"run", "--ship", ship_file("nomoto_freighter.toml"), "--law", "pid", "--setpoint", "20",
                              "--duration", "10", "--processes", "--clock", "realtime", "--key", key, "--record", log},
           tmp("ghost_run.err"));
  Listener<ship_state_t> states;
  Listener<rudder_cmd_t> cmds;
  lcm.subscribe("SHIP_STATE", &Listener<ship_state_t>::handle, &states)->setQueueCapacity(1000000);
  lcm.subscribe("RUDDER_CMD", &Listener<rudder_cmd_t>::handle, &cmds)->setQueueCapacity(1000000);
  size_t next = 0;
  const auto replay_start = std::chrono::steady_clock::now();
  const int rc = pump_while_running(lcm, run, [&] {  // the capture again, at its own pace
    while (next < cap.got.size() && std::chrono::steady_clock::now() - replay_start >= cap.at[next] - cap.at[0]) {
      lcm.publish(cap.got[next].first, cap.got[next].second.data(), unsigned(cap.got[next].second.size()));
      ++next;
    }
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(next, cap.got.size()) << "the replay did not finish within the run";
  ship_state_t first{};
  ASSERT_TRUE(decode_message(&first, cap.got[0].second.data(), int(cap.got[0].second.size())));
  long to_ghost = 0, to_real = 0;
  for (const auto& c : cmds.got) (c.answers_source == first.source ? to_ghost : to_real) += c.answers_seq >= 0;
  EXPECT_EQ(to_ghost, 0);
  EXPECT_GT(to_real, 80);
  std::string out;
  EXPECT_EQ(convert_signed(log, tmp("ghost.csv"), &out), 0) << out;
  EXPECT_EQ(out.find(std::to_string(first.source)), std::string::npos) << out;
}

TEST(SignedLoop, ALiveReplayOfTheLoopsOwnTrafficIsDroppedLiveAndInTheRecording) {
  // Found by attack: the loop dropped a rogue's verbatim replays of its own
  // signed traffic, but the recorder wrote them and `run` refused its own
  // recording (exit 6): a rogue could get any signed recording refused.
  SignedScenario s("live_replay");
  lcm::LCM lcm;
  ASSERT_TRUE(lcm.good());
  RawCapture cap;
  lcm.subscribe("(SHIP_STATE|RUDDER_CMD|RUDDER_STATE|AUTOPILOT_STATUS|RECORDER_ACK)", &RawCapture::handle, &cap)
      ->setQueueCapacity(100000);
  Proc run(kBin + "/nomoto", s.args, tmp("live_replay.err"));
  int replays = 0;
  const int rc = pump_while_running(lcm, run, [&] {
    if (cap.on && cap.got.size() > 600) cap.on = false;  // some 120 ticks captured
    if (!cap.on && replays < 3) {
      for (const auto& [ch, bytes] : cap.got) lcm.publish(ch, bytes.data(), unsigned(bytes.size()));
      ++replays;
    }
  });
  if (rc != 0) {  // why, from the run's own words
    std::ifstream err(tmp("live_replay.err"));
    std::string line, last;
    while (std::getline(err, line))
      if (line.find("dropped a message") == std::string::npos) last = line;
    ADD_FAILURE() << "run exited " << rc << ": " << last;
  }
  EXPECT_EQ(replays, 3);
  s.expect_equal();
  std::string out;
  EXPECT_EQ(convert_signed(s.log, tmp("live_replay2.csv"), &out), 0) << out;
  EXPECT_NE(out.find("copies of signed messages already read"), std::string::npos) << out;
}
