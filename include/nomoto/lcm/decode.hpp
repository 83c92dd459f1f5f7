#pragma once
/// Decoding an LCM message that anyone on the network may have sent.

#include <exception>

namespace nomoto {

/// Decodes `size` bytes as an M; false where they are not a valid M. LCM
/// 1.3.1's generated C++ decoders throw std::length_error on a string whose
/// length field is 0 or negative (they assign length - 1 bytes): caught here,
/// so that one poisoned message can never take a process (or a conversion)
/// down; every decode of received or recorded bytes goes through this.
template <class M>
bool decode_message(M* m, const void* data, int size) {
  try {
    return m->decode(data, 0, size) >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace nomoto
