#pragma once
/// Signed loop messages (README, "Trust and exposure"), as MAVLink 2 signs
/// its packets: a rig's secret key, and on every message a trailer after the
/// LCM encoding that carries the publisher's boot id (random per process
/// start), its signing counter (one per process, rising with every message),
/// the publish time and a MAC (libsodium's crypto_generichash keyed with
/// the rig's key: BLAKE2b-256, a MAC by design) over the channel, the
/// encoded message and those three fields. The key is
/// never on the wire nor in a log. LCM's decoders read the message before
/// the trailer and ignore the rest, so a reader without a key (lcm-spy, an
/// older nomoto, the legacy types) still reads a signed message, unverified.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace nomoto {

/// A rig's secret key: 32 random bytes (a file of 64 hex digits, mode 0600).
struct SigningKey {
  std::array<unsigned char, 32> bytes{};
};

/// Writes a new random key to `path` (64 hex digits and a newline), created
/// with mode 0600; refuses an existing file. Throws std::runtime_error
/// naming the file.
void write_new_key(const std::string& path);
/// Reads a key file. Throws std::runtime_error naming the file where it
/// cannot be read, is not 64 hex digits, or is readable by group or others.
std::shared_ptr<const SigningKey> read_key(const std::string& path);

namespace signing {

/// magic "NMS1", boot id, counter, publish time [us since the epoch], MAC
inline constexpr int kTrailerBytes = 4 + 8 + 8 + 8 + 32;

struct Trailer {
  int64_t boot = 0, counter = 0, utime = 0;
};

/// The MAC's state keyed once (signing.cpp): each message then costs only
/// its own bytes.
struct KeyedMac;

/// True when the last kTrailerBytes of `data` are a trailer (its magic);
/// its fields in *t (the MAC unchecked).
bool has_trailer(const void* data, int size, Trailer* t = nullptr);

/// One process's signing: its boot id and counter.
class Signer {
 public:
  explicit Signer(std::shared_ptr<const SigningKey> key);
  /// `payload` (an LCM encoding) with its trailer appended, in *out.
  void sign(const std::string& channel, const unsigned char* payload, int size, int64_t utime,
            std::vector<unsigned char>* out);
  int64_t boot() const { return boot_; }

 private:
  std::shared_ptr<const KeyedMac> mac_;
  int64_t boot_;
  int64_t counter_ = 0;
};

/// What a received (or recorded) message is.
enum class Check {
  kOk,        ///< signed with the key, fresh: its payload is the first `payload` bytes
  kUnsigned,  ///< no trailer
  kForged,    ///< a trailer whose MAC is not the key's (a rogue, or a bit flipped)
  kReplay,    ///< its boot id's counter is not above the last one accepted on this channel
  kStale,     ///< live only: its publish time is more than max_age_s from this clock
};
const char* to_string(Check c);

/// Verifies the messages of one channel: the MAC, then per boot id a counter
/// that rises (a replay repeats one), then, live, the publish time within
/// max_age_s of the receiver's clock (a replay of a boot id this receiver
/// never heard). Remembers at most 64 boot ids (the one heard longest ago
/// is forgotten first).
class Verifier {
 public:
  /// max_age_s <= 0: no freshness test (a recording read later).
  Verifier(std::shared_ptr<const SigningKey> key, double max_age_s);
  Check check(const std::string& channel, const void* data, int size, int* payload = nullptr,
              Trailer* t = nullptr);

 private:
  std::shared_ptr<const KeyedMac> mac_;
  double max_age_s_;
  struct Seen {
    int64_t counter = -1;
    long heard = 0;
  };
  std::map<int64_t, Seen> boots_;
  long heard_ = 0;
};

/// The live receivers' freshness window [s]: the rig's clocks must agree
/// this well (one machine, or NTP). A replay of a stream captured earlier is
/// refused once it is this old: with 30 s, a ship's stream replayed into a
/// loop started just after it took the autopilot (found by attack). A
/// consumer that stalls longer drops its backlog as stale; the lockstep ship
/// repeats what was not answered, so the loop goes on.
inline constexpr double kMaxAgeS = 2.0;

}  // namespace signing
}  // namespace nomoto
