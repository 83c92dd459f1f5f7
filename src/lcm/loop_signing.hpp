#pragma once
// A process's signing on its LCM instance (README, "Trust and exposure"):
// every message it publishes carries a trailer signed with the rig's key,
// and every message it reads is verified first; one that fails is dropped
// and counted, never decoded. Without a key the process runs unsigned, and
// says so when it starts. Private to src/lcm/.

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>
#include <vector>

#include "nomoto/lcm/decode.hpp"
#include "nomoto/lcm/signing.hpp"

namespace nomoto::lcm_node {

/// What a process's verification dropped, by reason.
struct SignatureDrops {
  long unsigned_ = 0, forged = 0, replay = 0, stale = 0;
  long total() const { return unsigned_ + forged + replay + stale; }
};

/// The key of one LCM instance for as long as this lives: publish() signs
/// with it and admit() verifies with it. `who` names the process in the
/// line it prints at start ("signed" or "UNSIGNED: ...").
class SignedLcm {
 public:
  SignedLcm(lcm::LCM& lcm, std::shared_ptr<const SigningKey> key, const char* who);
  ~SignedLcm();
  SignedLcm(const SignedLcm&) = delete;
  SignedLcm& operator=(const SignedLcm&) = delete;

 private:
  lcm::LCM* lcm_;
};

/// Publishes `m` on `channel` of `lcm`, signed where the instance has a key.
void publish_bytes(lcm::LCM& lcm, const std::string& channel, const unsigned char* data, int size);
template <class M>
void publish(lcm::LCM& lcm, const std::string& channel, const M& m) {
  thread_local std::vector<unsigned char> buf;
  const int n = m.getEncodedSize();
  buf.resize(static_cast<size_t>(n));
  if (m.encode(buf.data(), 0, n) < 0) return;
  publish_bytes(lcm, channel, buf.data(), n);
}

/// Whether a message received on `channel` of `lcm` may be read. With a key:
/// only a verified one, whose payload (the LCM encoding) is then the first
/// *size bytes; the rest are dropped, counted and said (the first 10 of a
/// kind, then one in 1,000). Without a key: every message (*size unchanged).
bool admit(lcm::LCM& lcm, const std::string& channel, const void* data, int* size);

/// admit() and then decode_message(): whether *m holds a message that may be read.
template <class M>
bool admit_decoded(lcm::LCM& lcm, const std::string& channel, const lcm::ReceiveBuffer* rbuf, M* m) {
  int size = static_cast<int>(rbuf->data_size);
  return admit(lcm, channel, rbuf->data, &size) && decode_message(m, rbuf->data, size);
}

/// Whether `lcm` has a key.
bool is_signed(lcm::LCM& lcm);
/// What admit() dropped on `lcm` so far.
SignatureDrops signature_drops(lcm::LCM& lcm);

}  // namespace nomoto::lcm_node
