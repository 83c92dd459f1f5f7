// Recordings that prove themselves (issue 38): a signed loop's log read with
// the rig's key keeps only the messages signed with it (a rogue's copies of
// the loop's ids are dropped and counted, the run is whole, exit 0); a flaw
// in the verified stream itself (a flipped bit, a replayed block) is a
// flawed recording naming the tick (the verbs' exit 6). Logs written here
// with LCM's own writer and the processes' signer (no network).
#include <gtest/gtest.h>

#include "log_util.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/lcm/signing.hpp"

using namespace nomoto;
using nomoto::test::command;
using nomoto::test::temp_log;

namespace {
/// A lockstep ship's state (a lockstep run's verified stream has every tick).
ship_state_t state(int64_t source, int64_t k, double t) {
  ship_state_t s = nomoto::test::state(source, k, t);
  s.status = ship_state_t::LOCKSTEP;
  return s;
}
}  // namespace

namespace {

std::shared_ptr<const SigningKey> test_key(const std::string& name) {
  const std::string p = temp_log(name + "_key");
  std::filesystem::remove(p);
  write_new_key(p);
  auto k = read_key(p);
  std::filesystem::remove(p);
  return k;
}

/// One log event of `m` on `channel`, signed by `signer` where given.
struct SignedLog {
  lcm::LogFile log;
  int64_t n = 0;
  int64_t later_us = 0;  ///< added to the log times from here on
  explicit SignedLog(const std::string& path) : log(path, "w") {}
  template <class M>
  void put(const std::string& channel, const M& m, signing::Signer* signer, int flip_byte = -1) {
    std::vector<unsigned char> enc(static_cast<size_t>(m.getEncodedSize())), out;
    m.encode(enc.data(), 0, static_cast<int>(enc.size()));
    if (signer) signer->sign(channel, enc.data(), static_cast<int>(enc.size()), 1000 + n, &out);
    else out = enc;
    if (flip_byte >= 0) out[static_cast<size_t>(flip_byte)] ^= 0x10;
    put_bytes(channel, out);
  }
  void put_bytes(const std::string& channel, std::vector<unsigned char> bytes) {
    lcm::LogEvent ev;
    ev.eventnum = n++;
    ev.timestamp = n * 1000 + later_us;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(bytes.size());
    ev.data = bytes.data();
    ASSERT_EQ(log.writeEvent(&ev), 0);
  }
};

/// A signed run of ticks 0..last (END on the last) of ship 11 and autopilot
/// 22; `extra(k, log)` after each tick's command.
template <class Extra>
void signed_run(const std::string& path, const std::shared_ptr<const SigningKey>& key, int64_t last, Extra extra) {
  SignedLog L(path);
  signing::Signer ship(key), pilot(key);
  for (int64_t k = 0; k <= last; ++k) {
    auto s = state(11, k, k * 0.1);
    if (k == last) s.status |= ship_state_t::END;
    L.put("SHIP_STATE", s, &ship);
    auto c = command(22, k, 10.0);
    c.answers_source = 11;
    L.put("RUDDER_CMD", c, &pilot);
    extra(k, L);
  }
}

}  // namespace

TEST(SignedLog, ARogueCopyingTheLoopsIdsIsDroppedAndTheRunIsWhole) {
  const auto key = test_key("rogue"), rogue_key = test_key("rogue2");
  const std::string path = temp_log("signed_rogue");
  signing::Signer rogue(rogue_key);
  signed_run(path, key, 300, [&](int64_t k, SignedLog& L) {
    auto fake = state(11, k + 1, (k + 1) * 0.1);  // the ship's id, the next tick, ahead of the real one
    fake.heading = 0.5;
    L.put("SHIP_STATE", fake, k % 2 ? &rogue : nullptr);  // unsigned, or signed with another key
    auto c = command(22, k, -35.0);
    c.answers_source = 11;
    L.put("RUDDER_CMD", c, nullptr);
  });
  LogReadReport rep;
  const TimeSeries ts = read_lcm_log(path, {}, &rep, key);
  EXPECT_FALSE(rep.incomplete()) << rep.summary();
  ASSERT_EQ(ts.size(), 301u) << rep.summary();
  for (size_t i = 0; i < ts.size(); ++i) {
    ASSERT_NEAR(ts.heading_deg[i], 0.001 * static_cast<double>(i) * 180 / M_PI, 1e-9) << i;
    ASSERT_NEAR(ts.rudder_cmd_deg[i], 10.0, 1e-9) << i;
  }
  EXPECT_EQ(rep.unverified, 301 * 2) << rep.summary();
  EXPECT_EQ(rep.verified, 301 * 2);
  EXPECT_NE(rep.summary().find("602 not signed with the key"), std::string::npos) << rep.summary();
  // without the key the same log is read unverified, and said so
  LogReadReport plain;
  read_lcm_runs(path, {}, &plain);
  EXPECT_GT(plain.signed_unchecked, 0);
  EXPECT_NE(plain.signatures().find("without --key"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(SignedLog, AFlippedBitInTheLoopsOwnStreamIsAHoleNamingTheTick) {
  const auto key = test_key("flip");
  const std::string path = temp_log("signed_flip");
  {
    SignedLog L(path);
    signing::Signer ship(key), pilot(key);
    for (int64_t k = 0; k <= 200; ++k) {
      auto s = state(11, k, k * 0.1);
      if (k == 200) s.status |= ship_state_t::END;
      L.put("SHIP_STATE", s, &ship, k == 137 ? 30 : -1);  // a bit of tick 137 flipped (its source id)
      auto c = command(22, k, 10.0);
      c.answers_source = 11;
      L.put("RUDDER_CMD", c, &pilot);
    }
  }
  LogReadReport rep;
  read_lcm_runs(path, {}, &rep, key);
  EXPECT_TRUE(rep.incomplete());
  EXPECT_EQ(rep.ticks_missing, 1);
  EXPECT_EQ(rep.first_missing_tick, 137);
  EXPECT_NE(rep.summary().find("the first tick 137"), std::string::npos) << rep.summary();
  try {
    read_series(path, key);
    FAIL() << "a flawed recording was read as whole";
  } catch (const FlawedLog& e) {
    EXPECT_NE(std::string(e.what()).find("tick 137"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

namespace {
/// A signed run of 201 ticks whose signed SHIP_STATE bytes pass through
/// `edit(k, bytes, L)`, which writes them (or not, or elsewhere).
template <class Edit>
void edited_run(const std::string& path, const std::shared_ptr<const SigningKey>& key, Edit edit) {
  SignedLog L(path);
  signing::Signer ship(key), pilot(key);
  for (int64_t k = 0; k <= 200; ++k) {
    auto s = state(11, k, k * 0.1);
    if (k == 200) s.status |= ship_state_t::END;
    std::vector<unsigned char> enc(static_cast<size_t>(s.getEncodedSize())), out;
    s.encode(enc.data(), 0, static_cast<int>(enc.size()));
    ship.sign("SHIP_STATE", enc.data(), static_cast<int>(enc.size()), 1000 + k, &out);
    edit(k, out, L);
    auto c = command(22, k, 10.0);
    c.answers_source = 11;
    L.put("RUDDER_CMD", c, &pilot);
  }
}
}  // namespace

TEST(SignedLog, ARepeatedBlockIsDroppedAndSaidAndAMovedOneLeavesAHole) {
  // Found by attack: a rogue replaying live signed traffic had every
  // process drop it, but the recorder wrote it and `run` then refused its
  // own recording (exit 6). A copy of what was already read is dropped and
  // counted; the stream is whole. A block moved away from its place leaves
  // a hole there: a flaw naming the tick.
  const auto key = test_key("replay");
  const std::string path = temp_log("signed_replay");
  std::vector<std::vector<unsigned char>> block;
  edited_run(path, key, [&](int64_t k, const std::vector<unsigned char>& b, SignedLog& L) {
    if (k >= 50 && k < 60) block.push_back(b);
    L.put_bytes("SHIP_STATE", b);
    if (k == 120)
      for (const auto& c : block) L.put_bytes("SHIP_STATE", c);  // ticks 50..59 again
  });
  LogReadReport rep;
  const auto runs = read_lcm_runs(path, {}, &rep, key);
  EXPECT_FALSE(rep.incomplete()) << rep.summary();
  EXPECT_EQ(rep.replays, 10);
  EXPECT_EQ(rep.first_replay_tick, 50);
  EXPECT_NE(rep.summary().find("10 copies of signed messages already read"), std::string::npos) << rep.summary();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].series.size(), 201u);
  const std::string moved = temp_log("signed_moved");
  block.clear();
  edited_run(moved, key, [&](int64_t k, const std::vector<unsigned char>& b, SignedLog& L) {
    if (k >= 50 && k < 60) block.push_back(b);  // not written here...
    else L.put_bytes("SHIP_STATE", b);
    if (k == 120)
      for (const auto& c : block) L.put_bytes("SHIP_STATE", c);  // ...but after tick 120
  });
  LogReadReport mrep;
  read_lcm_runs(moved, {}, &mrep, key);
  EXPECT_TRUE(mrep.incomplete());
  EXPECT_EQ(mrep.first_missing_tick, 50) << mrep.summary();
  EXPECT_THROW(read_series(moved, key), FlawedLog);
  std::filesystem::remove(path);
  std::filesystem::remove(moved);
}

TEST(SignedLog, ADamagedOrRemovedCommandIsAFlawNamingItsTick) {
  // Found by attack: a bit flipped in a logged RUDDER_CMD (or the command
  // cut out, the events renumbered) left an empty rudder_cmd_deg cell and
  // convert and fit exited 0.
  const auto key = test_key("cmd");
  for (const bool remove : {false, true}) {
    const std::string path = temp_log(remove ? "signed_cmd_cut" : "signed_cmd_flip");
    {
      SignedLog L(path);
      signing::Signer ship(key), pilot(key);
      for (int64_t k = 0; k <= 200; ++k) {
        auto s = state(11, k, k * 0.1);
        if (k == 200) s.status |= ship_state_t::END;
        L.put("SHIP_STATE", s, &ship);
        auto c = command(22, k, 10.0);
        c.answers_source = 11;
        if (k == 100 && remove) {
          std::vector<unsigned char> enc(static_cast<size_t>(c.getEncodedSize())), out;
          c.encode(enc.data(), 0, static_cast<int>(enc.size()));
          pilot.sign("RUDDER_CMD", enc.data(), static_cast<int>(enc.size()), 0, &out);  // signed, never written
          continue;
        }
        L.put("RUDDER_CMD", c, &pilot, k == 100 ? 40 : -1);
      }
    }
    LogReadReport rep;
    read_lcm_runs(path, {}, &rep, key);
    EXPECT_TRUE(rep.incomplete()) << rep.summary();
    EXPECT_EQ(rep.commands_lost, 1) << rep.summary();
    EXPECT_EQ(rep.commands_lost_after_tick, 99) << rep.summary();
    EXPECT_THROW(read_series(path, key), FlawedLog);
    std::filesystem::remove(path);
  }
}

TEST(SignedLog, ACutLogSplicedOntoAnotherSignedRunsTailIsAFlaw) {
  // Found by attack: run A cut at tick 150 followed by ticks >= 160 of run
  // B (the same key) read as two whole runs, exit 0.
  const auto key = test_key("splice");
  const std::string path = temp_log("signed_splice");
  {
    SignedLog L(path);
    signing::Signer ship_a(key), pilot_a(key), ship_b(key), pilot_b(key);
    for (int64_t k = 0; k < 150; ++k) {
      L.put("SHIP_STATE", state(11, k, k * 0.1), &ship_a);
      auto c = command(22, k, 10.0);
      c.answers_source = 11;
      L.put("RUDDER_CMD", c, &pilot_a);
    }
    L.later_us = 20000000;  // B's tail, logged 20 s on (a silence the take-over rule follows B after)
    for (int64_t k = 160; k <= 900; ++k) {
      auto s = state(33, k, k * 0.1);
      if (k == 900) s.status |= ship_state_t::END;
      L.put("SHIP_STATE", s, &ship_b);
      auto c = command(44, k, -5.0);
      c.answers_source = 33;
      L.put("RUDDER_CMD", c, &pilot_b);
    }
  }
  LogReadReport rep;
  read_lcm_runs(path, {}, &rep, key);
  EXPECT_TRUE(rep.incomplete()) << rep.summary();
  EXPECT_NE(rep.runs_broken.find("run 1 stops without END"), std::string::npos) << rep.runs << " runs: " << rep.summary();
  std::filesystem::remove(path);
}

TEST(LcmLog, AShipAnsweredWhileTheLoopsShipWasStalledIsForeignNotARestart) {
  // The take-over rule's return (issue 38 finding 5): ship 11 stalls, the
  // autopilot answers ship 99 meanwhile, then 11 again. One run (11), and
  // 99's states and the commands answering them are foreign, never a
  // "restart" of the ship.
  const std::string path = temp_log("stalled");
  {
    lcm::LogFile log(path, "w");
    int64_t n = 0;
    auto cmd = [](int64_t ship, int64_t k) {
      rudder_cmd_t c = command(22, k, ship == 11 ? 10.0 : -35.0);
      c.answers_source = ship;
      return c;
    };
    for (int64_t k = 0; k <= 300; ++k) {
      if (k < 100 || k > 130) {
        auto s = state(11, k, k * 0.1);
        if (k == 300) s.status |= ship_state_t::END;
        nomoto::test::write(log, "SHIP_STATE", s, &n);
        nomoto::test::write(log, "RUDDER_CMD", cmd(11, k), &n);
      } else {
        nomoto::test::write(log, "SHIP_STATE", state(99, k, k * 0.1), &n);
        nomoto::test::write(log, "RUDDER_CMD", cmd(99, k), &n);
      }
    }
  }
  LogReadReport rep;
  const auto runs = read_lcm_runs(path, {}, &rep);
  ASSERT_EQ(runs.size(), 1u) << rep.summary();
  EXPECT_EQ(runs[0].ship_source, 11);
  for (double c : runs[0].series.rudder_cmd_deg) ASSERT_NEAR(c, 10.0, 1e-9);
  EXPECT_EQ(rep.foreign, 2 * 31) << rep.summary();
  std::filesystem::remove(path);
}

TEST(SignedLog, ACommandLostInAFloodWhoseTickWasAnsweredAgainIsSaidNotAFlaw) {
  // Found by a flaky SignedLoop test: under a rogue's flood the recorder lost
  // one command datagram; the ship repeated its state and the autopilot
  // answered that tick again. The stream's sequence jumps, but no tick lacks
  // its command: counted and said, not exit 6.
  const auto key = test_key("lost_answered");
  const std::string path = temp_log("signed_lost_answered");
  {
    SignedLog L(path);
    signing::Signer ship(key), pilot(key);
    for (int64_t k = 0; k <= 200; ++k) {
      auto s = state(11, k, k * 0.1);
      if (k == 200) s.status |= ship_state_t::END;
      L.put("SHIP_STATE", s, &ship);
      auto c = command(22, k, 10.0);
      c.answers_source = 11;
      if (k == 100) {  // signed and lost; the same tick answered again
        std::vector<unsigned char> enc(static_cast<size_t>(c.getEncodedSize())), out;
        c.encode(enc.data(), 0, static_cast<int>(enc.size()));
        pilot.sign("RUDDER_CMD", enc.data(), static_cast<int>(enc.size()), 0, &out);
        s.status |= ship_state_t::REPEAT;
        L.put("SHIP_STATE", s, &ship);
      }
      c.seq = k < 100 ? k : k + 1;  // the autopilot's later commands count on past the lost one
      L.put("RUDDER_CMD", c, &pilot);
    }
  }
  LogReadReport rep;
  const auto runs = read_lcm_runs(path, {}, &rep, key);
  EXPECT_FALSE(rep.incomplete()) << rep.summary();
  EXPECT_EQ(rep.commands_lost, 0);
  EXPECT_EQ(rep.realtime_lost, 1) << rep.summary();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].series.size(), 201u);
  std::filesystem::remove(path);
}
