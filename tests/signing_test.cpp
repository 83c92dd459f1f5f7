// The signed loop's parts (issue 38; README, "Trust and exposure"): the key
// file, the MAC trailer, the verifier's replay and freshness rules, an inbox
// of a signed process over memq://, and the take-over rule's return of a
// stalled source. The attacks over real LCM are tests/integration_signed_test.cpp.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>

#include "../src/lcm/node_util.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/lcm/signing.hpp"

using namespace nomoto;
using namespace nomoto::lcm_node;
namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("nomoto_signing_" + std::to_string(getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string operator()(const std::string& name) const { return (dir / name).string(); }
};

std::shared_ptr<const SigningKey> new_key(const Scratch& s, const std::string& name) {
  write_new_key(s(name));
  return read_key(s(name));
}

std::vector<unsigned char> signed_bytes(signing::Signer& signer, const std::string& channel, const std::string& text,
                                        int64_t utime) {
  std::vector<unsigned char> out;
  signer.sign(channel, reinterpret_cast<const unsigned char*>(text.data()), static_cast<int>(text.size()), utime, &out);
  return out;
}

long long now_us() { return wall_utime(); }

}  // namespace

TEST(Signing, AKeyFileIsWrittenPrivateNeverOverwrittenAndRefusedWhenOthersCanReadIt) {
  Scratch s;
  write_new_key(s("a.key"));
  struct stat st {};
  ASSERT_EQ(stat(s("a.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::ifstream in(s("a.key"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.size(), 64u);
  EXPECT_THROW(write_new_key(s("a.key")), std::runtime_error);  // never overwritten
  const auto a = read_key(s("a.key"));
  write_new_key(s("b.key"));
  EXPECT_NE(a->bytes, read_key(s("b.key"))->bytes);  // random
  chmod(s("a.key").c_str(), 0644);
  try {
    read_key(s("a.key"));
    FAIL() << "a key readable by others was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
  std::ofstream(s("bad.key")) << "not a key\n";
  chmod(s("bad.key").c_str(), 0600);
  try {
    read_key(s("bad.key"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.key: line 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_key(s("absent.key")), std::runtime_error);
}

TEST(Signing, AMessageVerifiesOnlyWithItsKeyChannelAndBytes) {
  Scratch s;
  const auto key = new_key(s, "k"), other = new_key(s, "o");
  signing::Signer signer(key);
  const auto m = signed_bytes(signer, "SHIP_STATE", "payload bytes", now_us());
  ASSERT_EQ(m.size(), 13u + signing::kTrailerBytes);
  int payload = 0;
  EXPECT_EQ(signing::Verifier(key, 0).check("SHIP_STATE", m.data(), int(m.size()), &payload), signing::Check::kOk);
  EXPECT_EQ(payload, 13);
  EXPECT_EQ(signing::Verifier(other, 0).check("SHIP_STATE", m.data(), int(m.size())), signing::Check::kForged);
  EXPECT_EQ(signing::Verifier(key, 0).check("RUDDER_CMD", m.data(), int(m.size())), signing::Check::kForged);
  // every single bit flipped anywhere (payload, boot id, counter, time, MAC) fails
  for (size_t i = 0; i < m.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      auto f = m;
      f[i] ^= static_cast<unsigned char>(1u << b);
      const auto c = signing::Verifier(key, 0).check("SHIP_STATE", f.data(), int(f.size()));
      ASSERT_TRUE(c == signing::Check::kForged || c == signing::Check::kUnsigned) << "byte " << i << " bit " << b;
    }
  const std::string plain = "an unsigned message";
  EXPECT_EQ(signing::Verifier(key, 0).check("SHIP_STATE", plain.data(), int(plain.size())), signing::Check::kUnsigned);
}

TEST(Signing, AReplayRepeatsACounterAndAnOldMessageIsStaleLive) {
  Scratch s;
  const auto key = new_key(s, "k");
  signing::Signer a(key), b(key);  // two boots of one process
  EXPECT_NE(a.boot(), b.boot());
  signing::Verifier v(key, signing::kMaxAgeS);
  const auto a1 = signed_bytes(a, "C", "one", now_us()), a2 = signed_bytes(a, "C", "two", now_us());
  const auto b1 = signed_bytes(b, "C", "one", now_us());
  EXPECT_EQ(v.check("C", a1.data(), int(a1.size())), signing::Check::kOk);
  EXPECT_EQ(v.check("C", a2.data(), int(a2.size())), signing::Check::kOk);
  EXPECT_EQ(v.check("C", a1.data(), int(a1.size())), signing::Check::kReplay);  // an old counter again
  EXPECT_EQ(v.check("C", a2.data(), int(a2.size())), signing::Check::kReplay);  // the last one again
  EXPECT_EQ(v.check("C", b1.data(), int(b1.size())), signing::Check::kOk);      // a new boot counts on its own
  const auto old = signed_bytes(a, "C", "three", now_us() - 120 * 1000000LL);   // signed two minutes ago
  EXPECT_EQ(v.check("C", old.data(), int(old.size())), signing::Check::kStale);
  EXPECT_EQ(signing::Verifier(key, 0).check("C", old.data(), int(old.size())), signing::Check::kOk);  // a log: no clock
}

TEST(Signing, ASignedProcessTakesOnlyItsKeysMessagesAndCountsTheRest) {
  Scratch s;
  const auto key = new_key(s, "k"), rogue_key = new_key(s, "r");
  lcm::LCM lcm("memq://"), rogue_lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const SignedLcm signed_lcm(lcm, key, "test");
  Rejects rejects;
  Inbox<heading_setpoint_t> in(lcm, "HEADING_SETPOINT", [](const heading_setpoint_t&) { return Verdict::kOk; },
                               rejects);
  heading_setpoint_t m{};
  m.source = 7;
  auto drain_all = [&] {
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  // signed with the key (through the process's own publish): taken
  for (int i = 0; i < 3; ++i) {
    m.seq = i;
    m.setpoint = 0.1 * i;
    publish(lcm, "HEADING_SETPOINT", m);
  }
  drain_all();
  // unsigned, on the same instance's URL but bypassing the signing: dropped
  m.seq = 3;
  lcm.publish("HEADING_SETPOINT", &m);
  drain_all();
  heading_setpoint_t got;
  int taken = 0;
  while (in.pop(&got)) ++taken;
  EXPECT_EQ(taken, 3);
  EXPECT_EQ(rejects.signature, 1);
  EXPECT_EQ(signature_drops(lcm).unsigned_, 1);
  EXPECT_TRUE(is_signed(lcm));
  // signed with another key: forged
  {
    signing::Signer rogue(rogue_key);
    std::vector<unsigned char> enc(static_cast<size_t>(m.getEncodedSize())), out;
    m.seq = 4;
    m.encode(enc.data(), 0, int(enc.size()));
    rogue.sign("HEADING_SETPOINT", enc.data(), int(enc.size()), wall_utime(), &out);
    lcm.publish("HEADING_SETPOINT", out.data(), unsigned(out.size()));
    drain_all();
  }
  EXPECT_FALSE(in.pop(&got));
  EXPECT_EQ(signature_drops(lcm).forged, 1);
  EXPECT_EQ(rejects.total(), 2);
}

TEST(TakeoverRule, AFollowedSourceHeardAgainAfterATakeOverIsFollowedAgain) {
  // Found by attack (issue 38 finding 5): a realtime ship stopped for 3 s
  // lost its autopilot to a foreign ship for the rest of the run. A source
  // heard again after another took over had stalled (a restart is a new
  // source): it is followed again at once, and the newcomer is foreign.
  TakeoverRule rule(1.0);
  const int64_t ship = 1, foreign = 2, restarted = 3;
  EXPECT_EQ(rule.hear(ship, 0.0), TakeoverRule::Says::kFirst);
  EXPECT_EQ(rule.hear(foreign, 0.5), TakeoverRule::Says::kForeign);
  EXPECT_EQ(rule.hear(foreign, 1.5), TakeoverRule::Says::kForeign);  // silent 1.5 s: a candidate
  EXPECT_EQ(rule.hear(foreign, 2.1), TakeoverRule::Says::kTakesOver);
  EXPECT_EQ(rule.hear(foreign, 2.5), TakeoverRule::Says::kFollowed);
  EXPECT_EQ(rule.hear(ship, 3.0), TakeoverRule::Says::kReturns);  // the stalled ship resumes
  EXPECT_EQ(rule.source(), ship);
  EXPECT_EQ(rule.hear(foreign, 3.1), TakeoverRule::Says::kForeign);
  // a restart (a new source after the followed one fell silent) still takes over
  EXPECT_EQ(rule.hear(restarted, 5.0), TakeoverRule::Says::kForeign);
  EXPECT_EQ(rule.hear(restarted, 5.6), TakeoverRule::Says::kTakesOver);
  EXPECT_EQ(rule.source(), restarted);
}
