// The processes' validated inbox (src/lcm/node_util.hpp) over memq://: what
// a flood of random sources costs it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <lcm/lcm-cpp.hpp>

#include "../src/lcm/node_util.hpp"
#include "nomoto/heading_setpoint_t.hpp"

using namespace nomoto;
using namespace nomoto::lcm_node;

TEST(Inbox, AFloodFromRandomSourcesIsForgottenNotKept) {
  // HIL finding 8: random-source floods grew the autopilot 6.8 -> 16.4 MB and
  // the ship 7.4 -> 23 MB in 20 s, every source's sequence state kept for
  // ever. An inbox tracks at most kMaxSources sources, forgetting the one
  // heard longest ago; the newest source's messages are still taken.
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Rejects rejects;
  Inbox<heading_setpoint_t> in(lcm, "HEADING_SETPOINT", [](const heading_setpoint_t&) { return Verdict::kOk; },
                               rejects);
  heading_setpoint_t m{};
  size_t taken = 0;
  for (int64_t i = 0; i < 20000; ++i) {
    m.source = 1000 + i;
    m.seq = 0;
    m.setpoint = 0.001 * static_cast<double>(i % 100);
    lcm.publish("HEADING_SETPOINT", &m);
    while (lcm.handleTimeout(0) > 0) {
    }
    heading_setpoint_t got;
    while (in.pop(&got)) ++taken;
    ASSERT_LE(in.sources_tracked(), Inbox<heading_setpoint_t>::kMaxSources);
  }
  EXPECT_EQ(taken, 20000u);
  EXPECT_EQ(in.sources_tracked(), Inbox<heading_setpoint_t>::kMaxSources);
}

TEST(Inbox, AFloodOfBadMessagesIsLoggedAtARateNotLineByLine) {
  // HIL finding 8: the catalog flood printed ~30,000 stderr lines per process.
  // The first 10 rejections of a kind get a line each, then one in 1,000,
  // with the count; every one is still counted.
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Rejects rejects;
  Inbox<heading_setpoint_t> in(lcm, "HEADING_SETPOINT", [](const heading_setpoint_t&) { return Verdict::kRange; },
                               rejects);
  char path[] = "/tmp/nomoto_inbox_stderr_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  std::fflush(stderr);
  const int saved = dup(2);
  dup2(fd, 2);
  heading_setpoint_t m{};
  for (int64_t i = 0; i < 30000; ++i) {
    m.seq = i;
    m.source = 7;
    lcm.publish("HEADING_SETPOINT", &m);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  close(fd);
  std::FILE* f = std::fopen(path, "r");
  ASSERT_NE(f, nullptr);
  int lines = 0;
  for (int c; (c = std::fgetc(f)) != EOF;) lines += c == '\n';
  std::fclose(f);
  std::remove(path);
  EXPECT_EQ(rejects.range, 30000);
  EXPECT_EQ(lines, 10 + 30);  // 1..10, then 1,000, 2,000, ..., 30,000
}

namespace {
/// stderr's lines while `run` runs.
template <class Run>
int stderr_lines(Run run) {
  char path[] = "/tmp/nomoto_inbox_stderr_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return -1;
  std::fflush(stderr);
  const int saved = dup(2);
  dup2(fd, 2);
  run();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  close(fd);
  int lines = 0;
  if (std::FILE* f = std::fopen(path, "r")) {
    for (int c; (c = std::fgetc(f)) != EOF;) lines += c == '\n';
    std::fclose(f);
  }
  std::remove(path);
  return lines;
}
}  // namespace

TEST(Inbox, ATakeOverFloodAndASequenceRestartFloodAreLoggedAtARate) {
  // Issue 38, finding 9: one alarm line per setpoint source, 25,000 lines in
  // a flood. 25,000 sources each taking over from a silent one (the clock
  // 2 s on per message, past stale_s), then one source restarting its count
  // 25,000 times: every one still counted, the lines rate-limited as the
  // rejections are (the first 10, then one in 1,000).
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Rejects rejects;
  double now = 0;
  Inbox<heading_setpoint_t> in(lcm, "HEADING_SETPOINT", [](const heading_setpoint_t&) { return Verdict::kOk; },
                               rejects, false, Authority(true, 0, 1.0, [&] { return now; }));
  heading_setpoint_t m{};
  long taken = 0;
  const int takeovers = stderr_lines([&] {
    for (int64_t i = 0; i < 25000; ++i) {
      m.source = 1000 + i;
      for (int64_t k = 0; k < 2; ++k) {  // a candidate, then confirmed 1 s on: it takes over
        now += k == 0 ? 2.0 : 1.0;
        m.seq = k;
        lcm.publish("HEADING_SETPOINT", &m);
        while (lcm.handleTimeout(0) > 0) {
        }
        heading_setpoint_t got;
        while (in.pop(&got)) ++taken;
      }
    }
  });
  EXPECT_EQ(taken, 1 + 25000);  // the first source's first, then each one's confirmation
  EXPECT_EQ(rejects.foreign, 24999);
  // take-overs and foreign messages: each 1..10, then 1,000, 2,000, ... (25,000 + 250 lines before)
  EXPECT_LE(takeovers, 2 * (10 + 25)) << takeovers;
  Rejects r2;
  Inbox<heading_setpoint_t> one(lcm, "SP2", [](const heading_setpoint_t&) { return Verdict::kOk; }, r2);
  const int restarts = stderr_lines([&] {
    m.source = 7;
    for (int64_t i = 0; i < 25000 * kResyncAfter; ++i) {
      m.seq = 1000000 - i;  // going back: each kResyncAfter in a row is a restart of the count
      lcm.publish("SP2", &m);
      while (lcm.handleTimeout(0) > 0) {
      }
      heading_setpoint_t got;
      while (one.pop(&got)) {
      }
    }
  });
  EXPECT_GE(one.resyncs(), 20000);
  EXPECT_LE(restarts, 40 + 250);  // (the rejections before each restart, 10 and then one in 1,000, and the restarts')
}
