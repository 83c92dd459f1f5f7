#pragma once
/// Decoding an LCM message that anyone on the network may have sent.

#include <cstdint>
#include <exception>

#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/autopilot_status_v1_t.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_cmd_v1_t.hpp"

namespace nomoto {

/// Byte offset of a type's first string length field (int32, big-endian) in
/// its encoding, where every field before it has a fixed size; -1: none.
template <class M>
constexpr int first_string_offset = -1;
/// fingerprint 8 + utime, seq, source, answers_seq, answers_source 5 x 8 + t_sim, angle 2 x 8
template <>
inline constexpr int first_string_offset<rudder_cmd_t> = 64;
/// fingerprint 8 + utime, seq, source, answers_seq, answers_source 5 x 8
template <>
inline constexpr int first_string_offset<autopilot_status_t> = 48;
/// the types of older recordings (lcmtypes/legacy): no answers_source
template <>
inline constexpr int first_string_offset<rudder_cmd_v1_t> = 56;
template <>
inline constexpr int first_string_offset<autopilot_status_v1_t> = 40;

/// Decodes `size` bytes as an M; false where they are not a valid M. LCM
/// 1.3.1's generated C++ decoders take a string's length field on trust:
/// with 0 they assign length - 1 bytes and throw std::length_error, with
/// INT32_MIN they overflow (undefined behaviour) computing it. So the length
/// of a type's first string is checked here before LCM sees the bytes (it
/// must be at least 1, for the terminating NUL, and fit in the buffer), and
/// anything LCM still throws is caught: one poisoned message can never take a
/// process (or a conversion) down. Every decode of received or recorded
/// bytes goes through this.
template <class M>
bool decode_message(M* m, const void* data, int size) {
  if constexpr (first_string_offset<M> >= 0) {
    const int at = first_string_offset<M>;
    if (size < at + 4) return false;
    const auto* b = static_cast<const unsigned char*>(data) + at;
    const int64_t len = static_cast<int32_t>((uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) |
                                             (uint32_t{b[2]} << 8) | uint32_t{b[3]});
    if (len < 1 || len > static_cast<int64_t>(size) - at - 4) return false;
  }
  try {
    return m->decode(data, 0, size) >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace nomoto
