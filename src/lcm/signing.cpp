#include "nomoto/lcm/signing.hpp"
#include "nomoto/lcm/nodes.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace nomoto {
namespace {

void init_sodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
}

constexpr unsigned char kMagic[4] = {'N', 'M', 'S', '1'};
constexpr char kDomain[] = "nomoto loop message v1";

void put64(unsigned char* p, int64_t v) {
  const auto u = static_cast<uint64_t>(v);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(u >> (56 - 8 * i));
}
int64_t get64(const unsigned char* p) {
  uint64_t u = 0;
  for (int i = 0; i < 8; ++i) u = (u << 8) | p[i];
  return static_cast<int64_t>(u);
}

constexpr size_t kMacBytes = 32;

}  // namespace

/// BLAKE2b keyed with the rig's key and fed the domain: copied for each
/// message, which then adds the channel (its length first), the payload
/// (its length first) and the trailer's fields (all but the MAC itself).
namespace signing {
struct KeyedMac {
  crypto_generichash_state base;
  explicit KeyedMac(const SigningKey& key) {
    crypto_generichash_init(&base, key.bytes.data(), key.bytes.size(), kMacBytes);
    crypto_generichash_update(&base, reinterpret_cast<const unsigned char*>(kDomain), sizeof kDomain);
  }
  ~KeyedMac() { sodium_memzero(&base, sizeof base); }
  void operator()(const std::string& channel, const unsigned char* payload, int size, const unsigned char* fields,
                  unsigned char out[kMacBytes]) const {
    crypto_generichash_state st = base;
    unsigned char len[8];
    put64(len, static_cast<int64_t>(channel.size()));
    crypto_generichash_update(&st, len, 8);
    crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), channel.size());
    put64(len, size);
    crypto_generichash_update(&st, len, 8);
    crypto_generichash_update(&st, payload, static_cast<unsigned long long>(size));
    crypto_generichash_update(&st, fields, signing::kTrailerBytes - kMacBytes);
    crypto_generichash_final(&st, out, kMacBytes);
    sodium_memzero(&st, sizeof st);
  }
};
}  // namespace signing

namespace {

}  // namespace

void write_new_key(const std::string& path) {
  init_sodium();
  SigningKey k;
  randombytes_buf(k.bytes.data(), k.bytes.size());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0)
    throw std::runtime_error("cannot create key file " + path + ": " + std::strerror(errno) +
                             (errno == EEXIST ? " (a key is never overwritten: remove it first)" : ""));
  char hex[2 * 32 + 2];
  sodium_bin2hex(hex, sizeof hex, k.bytes.data(), k.bytes.size());
  std::string line = std::string(hex) + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  sodium_memzero(hex, sizeof hex);
  sodium_memzero(line.data(), line.size());
  if (::close(fd) != 0 || !ok) throw std::runtime_error("cannot write key file " + path + ": " + std::strerror(errno));
}

std::shared_ptr<const SigningKey> read_key(const std::string& path) {
  init_sodium();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error("cannot read key file " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw std::runtime_error("key file " + path + " is not a regular file");
  if (st.st_mode & 077) {
    std::ostringstream m;
    m << "key file " << path << " is readable by others (mode " << std::oct << (st.st_mode & 0777)
      << "): chmod 600 " << path << " (nomoto keygen writes it so)";
    throw std::runtime_error(m.str());
  }
  std::ifstream in(path);
  std::string text;
  if (!in || !std::getline(in, text)) throw std::runtime_error("cannot read key file " + path);
  while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t')) text.pop_back();
  auto key = std::make_shared<SigningKey>();
  size_t got = 0;
  const char* end = nullptr;
  if (text.size() != 64 ||
      sodium_hex2bin(key->bytes.data(), key->bytes.size(), text.c_str(), text.size(), nullptr, &got, &end) != 0 ||
      got != key->bytes.size())
    throw std::runtime_error("key file " + path + ": line 1 is not a key (64 hex digits, as nomoto keygen writes)");
  if (sodium_is_zero(key->bytes.data(), key->bytes.size()))
    throw std::runtime_error("key file " + path + ": line 1 is all zeros: no secret (nomoto keygen writes a random key)");
  sodium_memzero(text.data(), text.size());
  return key;
}

namespace signing {

bool has_trailer(const void* data, int size, Trailer* t) {
  if (size < kTrailerBytes) return false;
  const auto* p = static_cast<const unsigned char*>(data) + size - kTrailerBytes;
  if (std::memcmp(p, kMagic, 4) != 0) return false;
  if (t) *t = Trailer{get64(p + 4), get64(p + 12), get64(p + 20)};
  return true;
}

Signer::Signer(std::shared_ptr<const SigningKey> key) {
  init_sodium();
  if (!key) throw std::invalid_argument("Signer: no key");
  mac_ = std::make_shared<const KeyedMac>(*key);
  randombytes_buf(&boot_, sizeof boot_);
  boot_ &= INT64_MAX;
}

void Signer::sign(const std::string& channel, const unsigned char* payload, int size, int64_t utime,
                  std::vector<unsigned char>* out) {
  out->resize(static_cast<size_t>(size) + kTrailerBytes);
  std::memcpy(out->data(), payload, static_cast<size_t>(size));
  unsigned char* p = out->data() + size;
  std::memcpy(p, kMagic, 4);
  put64(p + 4, boot_);
  put64(p + 12, ++counter_);
  put64(p + 20, utime);
  (*mac_)(channel, payload, size, p, p + kTrailerBytes - kMacBytes);
}

const char* to_string(Check c) {
  switch (c) {
    case Check::kOk: return "signed";
    case Check::kUnsigned: return "unsigned";
    case Check::kForged: return "not signed with the rig's key (a rogue, or a damaged message)";
    case Check::kReplay: return "a replay (its boot id's counter did not rise)";
    case Check::kStale: return "stale (its publish time is too far from this clock: a replay, or clocks apart)";
  }
  return "?";
}

Verifier::Verifier(std::shared_ptr<const SigningKey> key, double max_age_s) : max_age_s_(max_age_s) {
  init_sodium();
  if (!key) throw std::invalid_argument("Verifier: no key");
  mac_ = std::make_shared<const KeyedMac>(*key);
}

Check Verifier::check(const std::string& channel, const void* data, int size, int* payload, Trailer* out) {
  Trailer t;
  if (!has_trailer(data, size, &t)) return Check::kUnsigned;
  const int n = size - kTrailerBytes;
  const auto* bytes = static_cast<const unsigned char*>(data);
  const unsigned char* p = bytes + n;
  unsigned char mac[kMacBytes];
  (*mac_)(channel, bytes, n, p, mac);
  if (sodium_memcmp(mac, p + kTrailerBytes - kMacBytes, sizeof mac) != 0) return Check::kForged;
  auto it = boots_.find(t.boot);
  if (it != boots_.end() && t.counter <= it->second.counter) return Check::kReplay;
  if (max_age_s_ > 0 && std::abs(static_cast<double>(wall_utime() - t.utime)) * 1e-6 > max_age_s_) return Check::kStale;
  if (it == boots_.end()) {
    if (boots_.size() >= 64) {
      auto oldest = boots_.begin();
      for (auto i = boots_.begin(); i != boots_.end(); ++i)
        if (i->second.heard < oldest->second.heard) oldest = i;
      boots_.erase(oldest);
    }
    it = boots_.emplace(t.boot, Seen{}).first;
  }
  it->second.counter = t.counter;
  it->second.heard = ++heard_;
  if (payload) *payload = n;
  if (out) *out = t;
  return Check::kOk;
}

}  // namespace signing
}  // namespace nomoto
