// Delivery by channel in the kernel (src/lcm/delivery_filter.hpp): the BPF
// program on a real UDP socket, fed LCM datagrams made by hand over unicast
// loopback (no multicast: this runs in the machine's own network namespace).
// What passes is what LCM itself would hand to a handler of the process, or
// leave for LCM to judge; what is dropped is what LCM would have dropped.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>
#include <set>
#include <string>
#include <vector>

#include "../src/lcm/delivery_filter.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/ship_state_t.hpp"

using namespace nomoto;
using namespace nomoto::lcm_node;

namespace {

/// A receiving socket on 127.0.0.1 (an ephemeral port) and a sender to it.
struct Loopback {
  int rx = -1, tx = -1;
  sockaddr_in to{};
  Loopback() {
    rx = socket(AF_INET, SOCK_DGRAM, 0);
    tx = socket(AF_INET, SOCK_DGRAM, 0);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof to;
    EXPECT_EQ(bind(rx, reinterpret_cast<sockaddr*>(&to), sizeof to), 0);
    EXPECT_EQ(getsockname(rx, reinterpret_cast<sockaddr*>(&to), &len), 0);
  }
  ~Loopback() {
    close(rx);
    close(tx);
  }
  void send(const std::string& bytes) const {
    ASSERT_EQ(sendto(tx, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(bytes.size()));
  }
  /// Every datagram received up to and including `sentinel` (loopback keeps the order).
  std::vector<std::string> until(const std::string& sentinel) const {
    std::vector<std::string> got;
    char buf[70000];
    for (;;) {
      pollfd p{rx, POLLIN, 0};
      if (poll(&p, 1, 5000) <= 0) {
        ADD_FAILURE() << "the sentinel never arrived";
        return got;
      }
      const ssize_t n = recv(rx, buf, sizeof buf, 0);
      got.emplace_back(buf, static_cast<size_t>(n));
      if (got.back() == sentinel) return got;
    }
  }
};

/// An LCM short message: "LC02", a sequence number, the channel, NUL, the payload.
std::string lc02(const std::string& channel, const std::string& payload, uint32_t seq = 7) {
  std::string d = "LC02";
  for (int s = 24; s >= 0; s -= 8) d.push_back(static_cast<char>((seq >> s) & 0xff));
  return d + channel + '\0' + payload;
}

template <class M>
std::string encoded(const M& m) {
  std::string b(static_cast<size_t>(m.getEncodedSize()), '\0');
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

ship_state_t state(int64_t source, int32_t status) {
  ship_state_t m{};
  m.seq = 3;
  m.source = source;
  m.status = status;
  return m;
}

std::set<std::string> passed(const Loopback& lo, const std::vector<std::string>& sent, const std::string& sentinel) {
  for (const auto& d : sent) lo.send(d);
  lo.send(sentinel);
  const auto got = lo.until(sentinel);
  return std::set<std::string>(got.begin(), got.end() - 1);
}

}  // namespace

TEST(DeliveryFilter, TheKernelDropsOnlyTheChannelsNotReadAndPassesWhatLcmJudges) {
  // Every process on a udpm URL was woken by every message of the group: per
  // lockstep step 17 context switches across the three processes, 12 of them
  // for messages the process then dropped. Only channels subscribed pass;
  // fragments, non-LCM datagrams and runts pass for LCM to judge.
  Loopback lo;
  ASSERT_TRUE(attach_program(lo.rx, delivery_program({{"SHIP_STATE"}, {"RUDDER_CMD"}})));
  const std::string ship = lc02("SHIP_STATE", encoded(state(5, 0))), cmd = lc02("RUDDER_CMD", encoded(rudder_cmd_t{}));
  const std::string fragment = std::string("LC03") + std::string(16, '\1') + "RUDDER_STATE" + '\0' + "xyz";
  // runts, too short for a name and a fingerprint (no publisher sends one):
  // LCM reads the channel up to a NUL or the datagram's end, hands a runt of
  // a channel read to its handler, which refuses it, counted; so they pass
  const std::string no_nul("LC02\0\0\0\1SHIP_STATE", 18), bare("LC02\0\0\0\1RUDDER_CMD\0", 19),
      one_byte("LC02\0\0\0\1SHIP_STATE\0x", 20);
  const std::vector<std::string> pass = {ship, cmd, fragment, "hello", std::string(40, 'x'), no_nul, bare, one_byte};
  const std::vector<std::string> drop = {
      lc02("RUDDER_STATE", encoded(rudder_cmd_t{})),  // a channel not read
      lc02("SHIP_STATEX", "a payload of a genuine size"),                 // a longer name sharing the prefix
      lc02("SHIP_STAT", "a payload of a genuine size"),                   // a shorter one
      lc02("ship_state", "a payload of a genuine size"),                  // case matters (as in LCM)
      lc02("", "a payload of a genuine size"),
      std::string("LC02\0\0\0\1", 8),              // a runt with no channel: LCM reads ""
      std::string("LC02\0\0\0\1SHIP_STAT", 17),      // a runt ending within a name: LCM reads "SHIP_STAT"
      std::string("LC02\0\0\0\1SHIP_STAT\0", 18),    // a runt of another channel
  };
  std::vector<std::string> all = drop;
  all.insert(all.end(), pass.begin(), pass.end());
  const auto got = passed(lo, all, lc02("RUDDER_CMD", "sentinel"));
  for (const auto& d : pass) EXPECT_EQ(got.count(d), 1u) << "dropped: " << d.substr(0, 24);
  for (const auto& d : drop) EXPECT_EQ(got.count(d), 0u) << "delivered: " << d.substr(0, 24);
}

TEST(DeliveryFilter, ALongNameAndManyChannelsAreComparedWhole) {
  Loopback lo;
  const std::string body(16, 'p');  // (a fingerprint and more: no runt)
  std::vector<Delivered> names;
  for (int i = 0; i < 20; ++i) names.push_back({"CHANNEL_" + std::to_string(i)});
  const std::string longest(63, 'L');
  names.push_back({longest});
  ASSERT_TRUE(attach_program(lo.rx, delivery_program(names)));
  std::string near = longest;
  near[62] = 'M';  // differs in its last byte only
  const auto got = passed(lo,
                          {lc02(longest, body + "a"), lc02(near, body + "b"), lc02("CHANNEL_19", body + "c"), lc02("CHANNEL_20", body + "d"),
                           lc02("CHANNEL_1", body + "e")},
                          lc02("CHANNEL_0", body));
  EXPECT_EQ(got, (std::set<std::string>{lc02(longest, body + "a"), lc02("CHANNEL_19", body + "c"), lc02("CHANNEL_1", body + "e")}));
}

TEST(DeliveryFilter, AProcesssOwnStatesAreKeptFromItOthersStatesAreNot) {
  // The ship reads SHIP_STATE for another ship on its URL; its own states
  // woke it at every tick. Both 32-bit halves of the source are compared.
  Loopback lo;
  const int64_t own = 0x0123456789abcdefLL;
  ASSERT_TRUE(attach_program(lo.rx, delivery_program(std::vector<Delivered>{{"SHIP_STATE", own}})));
  const std::string mine = lc02("SHIP_STATE", encoded(state(own, 0)));
  const std::string other = lc02("SHIP_STATE", encoded(state(own + 1, 0)));
  const std::string high = lc02("SHIP_STATE", encoded(state(own ^ (int64_t{1} << 40), 0)));
  const std::string runt = lc02("SHIP_STATE", encoded(state(own, 0)).substr(0, 20));  // cut before the source
  const auto got = passed(lo, {mine, other, high, runt}, lc02("SHIP_STATE", encoded(state(7, 0))));
  EXPECT_EQ(got, (std::set<std::string>{other, high, runt}));
}

TEST(DeliveryFilter, AChannelCanBeDeliveredOnlyWithAFlagSet) {
  // The gear, once it steers, needs SHIP_STATE's REPEATs only (its clock of
  // the autopilot's silence in lockstep).
  const int at = encoded_offset(&ship_state_t::status);
  ASSERT_GT(at, 0);
  ship_state_t probe{};
  probe.status = 0x11223344;
  const std::string b = encoded(probe);
  EXPECT_EQ(b.substr(static_cast<size_t>(at), 4), std::string("\x11\x22\x33\x44"));
  Loopback lo;
  ASSERT_TRUE(attach_program(
      lo.rx, delivery_program(std::vector<Delivered>{{"SHIP_STATE", 0, ship_state_t::REPEAT, static_cast<uint32_t>(at)}})));
  const std::string plain = lc02("SHIP_STATE", encoded(state(1, ship_state_t::LOCKSTEP)));
  const std::string repeat = lc02("SHIP_STATE", encoded(state(1, ship_state_t::LOCKSTEP | ship_state_t::REPEAT)));
  const std::string only_repeat = lc02("SHIP_STATE", encoded(state(2, ship_state_t::REPEAT)));
  const auto got = passed(lo, {plain, repeat, only_repeat},
                          lc02("SHIP_STATE", encoded(state(9, ship_state_t::REPEAT | ship_state_t::END))));
  EXPECT_EQ(got, (std::set<std::string>{repeat, only_repeat}));
}

TEST(DeliveryFilter, WhatCannotBeAnLcmChannelIsRefused) {
  EXPECT_THROW(delivery_program({}), std::invalid_argument);
  EXPECT_THROW(delivery_program({{std::string(64, 'A')}}), std::invalid_argument);
  EXPECT_THROW(delivery_program({{""}}), std::invalid_argument);
}

TEST(DeliveryFilter, NoFilterWhereItCouldNotBeExact) {
  // memq has no socket; a subscription that is a pattern matches more than
  // its name: every channel is delivered, as before.
  lcm::LCM memq("memq://");
  ASSERT_TRUE(memq.good());
  note_subscribed(memq, "SHIP_STATE");
  EXPECT_NE(deliver_only_subscribed(memq, "memq://").find("not a udpm URL"), std::string::npos);
  lcm::LCM other("memq://");
  note_subscribed(other, "SHIP_.*");
  EXPECT_NE(deliver_only_subscribed(other, "udpm://239.255.76.67:7667").find("is a pattern"), std::string::npos);
  EXPECT_THROW(note_own_source(other, "NOT_SUBSCRIBED", 1), std::logic_error);
}
