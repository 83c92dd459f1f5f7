#include "loop_signing.hpp"
#include "node_util.hpp"

#include <cstdio>
#include <map>
#include <mutex>

namespace nomoto::lcm_node {
namespace {

struct State {
  std::shared_ptr<const SigningKey> key;
  std::unique_ptr<signing::Signer> signer;
  std::map<std::string, signing::Verifier> verifiers;  // one per channel read
  SignatureDrops drops;
  std::vector<unsigned char> out;
};

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::map<const lcm::LCM*, State>& registry() {
  static std::map<const lcm::LCM*, State> r;
  return r;
}
/// The state of `lcm` (null: none registered, unsigned). An instance is used
/// by one thread; the lock guards the map against other instances' threads.
State* state_of(lcm::LCM& lcm) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  auto it = registry().find(&lcm);
  return it == registry().end() || !it->second.key ? nullptr : &it->second;
}
}  // namespace

SignedLcm::SignedLcm(lcm::LCM& lcm, std::shared_ptr<const SigningKey> key, const char* who) : lcm_(&lcm) {
  if (key) {
    State s;
    s.key = key;
    s.signer = std::make_unique<signing::Signer>(key);
    std::fprintf(stderr, "%s: signed loop: every message signed and verified with the rig's key (boot id %lld)\n", who,
                 static_cast<long long>(s.signer->boot()));
    std::lock_guard<std::mutex> lock(registry_mutex());
    registry()[&lcm] = std::move(s);
  } else {
    std::fprintf(stderr,
                 "%s: UNSIGNED loop (no --key): any sender on this network can publish as this loop's processes; "
                 "nomoto keygen FILE and --key FILE sign it\n",
                 who);
  }
}

SignedLcm::~SignedLcm() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry().erase(lcm_);
}

void publish_bytes(lcm::LCM& lcm, const std::string& channel, const unsigned char* data, int size) {
  State* s = state_of(lcm);
  if (!s) {
    lcm.publish(channel, data, static_cast<unsigned>(size));
    return;
  }
  s->signer->sign(channel, data, size, wall_utime(), &s->out);
  lcm.publish(channel, s->out.data(), static_cast<unsigned>(s->out.size()));
}

bool admit(lcm::LCM& lcm, const std::string& channel, const void* data, int* size) {
  State* s = state_of(lcm);
  if (!s) return true;
  auto it = s->verifiers.find(channel);
  if (it == s->verifiers.end()) it = s->verifiers.emplace(channel, signing::Verifier(s->key, signing::kMaxAgeS)).first;
  int payload = 0;
  const signing::Check c = it->second.check(channel, data, *size, &payload);
  if (c == signing::Check::kOk) {
    *size = payload;
    return true;
  }
  long* n = c == signing::Check::kUnsigned ? &s->drops.unsigned_
            : c == signing::Check::kForged ? &s->drops.forged
            : c == signing::Check::kReplay ? &s->drops.replay
                                           : &s->drops.stale;
  ++*n;
  if (worth_a_line(*n))
    std::fprintf(stderr, "dropped a message on %s: %s; %ld so far\n", channel.c_str(), signing::to_string(c), *n);
  return false;
}

bool is_signed(lcm::LCM& lcm) { return state_of(lcm) != nullptr; }

SignatureDrops signature_drops(lcm::LCM& lcm) {
  State* s = state_of(lcm);
  return s ? s->drops : SignatureDrops{};
}

}  // namespace nomoto::lcm_node
