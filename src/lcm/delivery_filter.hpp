#pragma once
// Delivery by channel in the kernel (docs/architecture.md, "Lockstep's
// wake-ups"). On udpm every datagram of the group reaches every process on
// it: LCM's receive thread wakes for each, reads it and drops the channels
// nobody in the process subscribed to. A classic BPF program on LCM's
// receive socket makes the kernel drop those instead, so that a process
// wakes only for the channels it reads. What a process handles is the same
// with and without it (LCM would have dropped the rest itself); the stock
// lcm-logger and every other process on the URL see all the traffic as before.
// Private to src/lcm/.

#include <linux/filter.h>

#include <lcm/lcm-cpp.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace nomoto::lcm_node {

/// A channel delivered, and the source whose messages on it are not (0:
/// every source): a process's own publications on a channel it also reads
/// (the ship hears SHIP_STATE for another ship on its URL, never for itself).
struct Delivered {
  std::string channel;
  int64_t except_source = 0;
  /// Only the messages with one of these bits set in the 32-bit word at
  /// payload byte `flags_at` (0: every message): a consumer that needs a
  /// channel in some states only (the gear needs SHIP_STATE's REPEATs, once
  /// it steers).
  uint32_t flags_mask = 0;
  uint32_t flags_at = 0;
};

/// The program: a UDP datagram (the filter sees it from its UDP header on)
/// passes unless it is an LCM short message (magic "LC02") whose channel is
/// none of `channels`, or one a channel's except_source or flags rule keeps
/// out. LCM's fragments ("LC03"), runts and anything that is not LCM pass,
/// for LCM to judge as it always did. Throws std::invalid_argument
/// for an empty list or a name that cannot be an LCM channel (> 63 characters).
std::vector<sock_filter> delivery_program(const std::vector<Delivered>& channels);

/// Attaches `program` to the socket `fd` (SO_ATTACH_FILTER); false on failure.
bool attach_program(int fd, const std::vector<sock_filter>& program);

/// Records that `lcm` subscribed to `channel` (every subscription of a node
/// goes through here: an Inbox, or a direct subscribe), and re-attaches the
/// filter when one is installed, so that no later subscription goes deaf.
void note_subscribed(lcm::LCM& lcm, const std::string& channel);

/// Records that `lcm` unsubscribed from `channel`: the kernel drops it too.
void note_unsubscribed(lcm::LCM& lcm, const std::string& channel);

/// Marks `source`'s messages on the subscribed `channel` as not delivered.
void note_own_source(lcm::LCM& lcm, const std::string& channel, int64_t source);

/// Delivers the subscribed `channel` only when its 32-bit word at payload
/// byte `at` (the fingerprint's first byte is 0) has a bit of `mask` set.
void note_only_flagged(lcm::LCM& lcm, const std::string& channel, uint32_t mask, uint32_t at);

/// The payload byte at which message type M's int32 `field` is encoded (its
/// fingerprint's first byte is 0): found by encoding a message with a marker
/// there (so it holds for whatever the type's layout), or -1 where the
/// marker is not found once (a variable-length field before it).
template <class M>
int encoded_offset(int32_t M::*field) {
  constexpr uint32_t kMarker = 0x5a17c3e9u;
  M m{};
  m.*field = static_cast<int32_t>(kMarker);
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  if (m.encode(buf.data(), 0, static_cast<int>(buf.size())) < 0) return -1;
  int at = -1;
  for (size_t i = 0; i + 4 <= buf.size(); ++i) {
    const uint32_t w = (uint32_t{buf[i]} << 24) | (uint32_t{buf[i + 1]} << 16) | (uint32_t{buf[i + 2]} << 8) | buf[i + 3];
    if (w != kMarker) continue;
    if (at >= 0) return -1;
    at = static_cast<int>(i);
  }
  return at;
}

/// Installs the filter for the channels `lcm` subscribed to (note_subscribed)
/// on its receive socket, when the URL is udpm and the socket is found
/// unambiguously; otherwise nothing changes. Returns what it did, for the
/// node's start line ("kernel delivers 3 channels" or why not). Off with
/// NOMOTO_LCM_FILTER=0 in the environment (to measure it, or to rule it out).
std::string deliver_only_subscribed(lcm::LCM& lcm, const std::string& url);

}  // namespace nomoto::lcm_node
