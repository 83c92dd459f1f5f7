#include "delivery_filter.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <stdexcept>

namespace nomoto::lcm_node {
namespace {

constexpr uint32_t kShortMagic = 0x4c433032;  // "LC02": an LCM message in one datagram
constexpr uint32_t kUdpHeader = 8;            // the program sees the datagram from its UDP header
constexpr uint32_t kChannelAt = kUdpHeader + 8;  // magic, sequence number, then the channel, NUL-ended
constexpr uint32_t kPass = 0xffffffffu, kDrop = 0;
constexpr size_t kMaxChannel = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr const char* kSelfTest = "LCM_SELF_TEST";  // LCM's own, when it opens the receive side

sock_filter op(uint16_t code, uint32_t k, uint8_t jt = 0, uint8_t jf = 0) { return sock_filter{code, jt, jf, k}; }

/// LCM takes a subscription as a regular expression: a name with none of its
/// metacharacters matches itself alone, and only such a name can be compared.
bool literal(const std::string& c) { return c.find_first_of(".[]{}()\\*+?|^$") == std::string::npos; }

struct Registry {
  std::vector<Delivered> channels;
  int fd = -1;  // the receive socket the filter is on (-1: none installed)
};
std::map<const lcm::LCM*, Registry>& registry() {
  static std::map<const lcm::LCM*, Registry> r;
  return r;
}

/// The UDP port of a udpm URL (0: not udpm). Empty: LCM's default URL.
int udpm_port(std::string url) {
  if (url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    url = env && *env ? env : "udpm://239.255.76.67:7667";
  }
  const std::string scheme = "udpm://";
  if (url.compare(0, scheme.size(), scheme) != 0) return 0;
  const std::string host = url.substr(scheme.size(), url.find('?') - scheme.size());
  const auto colon = host.find(':');
  if (colon == std::string::npos) return 7667;
  const int port = std::atoi(host.c_str() + colon + 1);
  return port > 0 && port < 65536 ? port : 0;
}

/// The process's UDP sockets bound to `port` on every address: LCM's
/// receive socket (its sending socket is not bound to the port).
std::vector<int> sockets_on(int port) {
  std::vector<int> found;
  DIR* d = opendir("/proc/self/fd");
  if (!d) return found;
  const int own = dirfd(d);
  while (dirent* e = readdir(d)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (*end != '\0' || fd == own || fd <= 2) continue;
    int type = 0;
    socklen_t len = sizeof type;
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) continue;
    sockaddr_in a{};
    len = sizeof a;
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&a), &len) != 0 || a.sin_family != AF_INET)
      continue;
    if (ntohs(a.sin_port) == port && a.sin_addr.s_addr == htonl(INADDR_ANY)) found.push_back(static_cast<int>(fd));
  }
  closedir(d);
  return found;
}

std::vector<sock_filter> program_for(const Registry& r) {
  std::vector<Delivered> names = r.channels;
  names.push_back(Delivered{kSelfTest, 0});
  return delivery_program(names);
}

/// Re-attaches the filter to a registry's socket after a change; where it
/// cannot express the subscriptions, every channel is delivered again.
void refresh(Registry& r) {
  if (r.fd < 0) return;
  bool ok = std::all_of(r.channels.begin(), r.channels.end(), [](const Delivered& d) { return literal(d.channel); });
  if (ok) {
    try {
      ok = attach_program(r.fd, program_for(r));
    } catch (const std::invalid_argument&) {
      ok = false;
    }
  }
  if (!ok) {
    setsockopt(r.fd, SOL_SOCKET, SO_DETACH_FILTER, nullptr, 0);
    r.fd = -1;
  }
}

}  // namespace

/// One channel's test: its name (and a runt's), then its except_source and
/// flags rules; on a match it ends the program, else it goes on after itself.
static void emit_channel(std::vector<sock_filter>& p, const Delivered& ch) {
  const std::string& c = ch.channel;
  if (c.size() > kMaxChannel || c.empty() || c.find('\0') != std::string::npos)
    throw std::invalid_argument("delivery_program: '" + c + "' is no LCM channel name");
  // The name and its NUL, a 32-bit word at a time (big-endian loads; the
  // last word masked). The length is checked first: a load past the end
  // would end the program, dropping the datagram. Every LCM message has an
  // 8-byte fingerprint after the NUL; a datagram too short for the name's
  // words (a runt, which no publisher sends) is compared a byte at a time,
  // as LCM reads it: the channel is the bytes up to a NUL or the end, and
  // a runt of this channel passes, for LCM and the handler to refuse, counted.
  // Conditional jumps reach 255 instructions at most: every jump to the
  // next name's test, or over the runt's test, is a JA (32-bit offset)
  // that a condition falls into or skips.
  const size_t bytes = c.size() + 1, words = (bytes + 3) / 4;
  std::vector<size_t> to_next;  // the JAs to the next name's test
  auto next_unless = [&](uint16_t cond, uint32_t k) {
    p.push_back(op(BPF_JMP | cond | BPF_K, k, 1, 0));
    to_next.push_back(p.size());
    p.push_back(op(BPF_JMP | BPF_JA, 0));
  };
  const auto byte = [&](size_t i) { return static_cast<uint32_t>(static_cast<unsigned char>(i < c.size() ? c[i] : '\0')); };
  p.push_back(op(BPF_MISC | BPF_TXA, 0));
  p.push_back(op(BPF_JMP | BPF_JGE | BPF_K, static_cast<uint32_t>(kChannelAt + 4 * words), 0, 1));
  const size_t to_words = p.size();
  p.push_back(op(BPF_JMP | BPF_JA, 0));
  for (size_t i = 0; i < bytes; ++i) {  // the runt's test
    const auto at = static_cast<uint32_t>(kChannelAt + i);
    p.push_back(op(BPF_MISC | BPF_TXA, 0));
    p.push_back(op(BPF_JMP | BPF_JGT | BPF_K, at, 1, 0));
    if (i + 1 == bytes) {
      p.push_back(op(BPF_RET | BPF_K, kPass));  // it ends where the NUL would be: LCM reads the name
    } else {
      to_next.push_back(p.size());
      p.push_back(op(BPF_JMP | BPF_JA, 0));  // it ends within the name: another channel
    }
    p.push_back(op(BPF_LD | BPF_B | BPF_ABS, at));
    next_unless(BPF_JEQ, byte(i));
  }
  p.push_back(op(BPF_RET | BPF_K, kPass));
  p[to_words].k = static_cast<uint32_t>(p.size() - to_words - 1);
  for (size_t w = 0; w < words; ++w) {
    uint32_t value = 0, mask = 0;
    for (size_t i = 0; i < 4; ++i) {
      const size_t at = 4 * w + i;
      const uint32_t shift = 24 - 8 * static_cast<uint32_t>(i);
      if (at < bytes) {
        value |= byte(at) << shift;
        mask |= 0xffu << shift;
      }
    }
    p.push_back(op(BPF_LD | BPF_W | BPF_ABS, static_cast<uint32_t>(kChannelAt + 4 * w)));
    if (mask != 0xffffffffu) p.push_back(op(BPF_ALU | BPF_AND | BPF_K, mask));
    next_unless(BPF_JEQ, value);
  }
  if (ch.except_source != 0) {
    // the process's own publications on it: after the fingerprint, utime
    // and seq, the source (big-endian int64); a datagram too short for it
    // passes (LCM's decoding refuses it)
    const auto at = static_cast<uint32_t>(kChannelAt + bytes + 24);
    const auto u = static_cast<uint64_t>(ch.except_source);
    p.push_back(op(BPF_MISC | BPF_TXA, 0));
    p.push_back(op(BPF_JMP | BPF_JGE | BPF_K, at + 8, 1, 0));
    p.push_back(op(BPF_RET | BPF_K, kPass));
    p.push_back(op(BPF_LD | BPF_W | BPF_ABS, at));
    p.push_back(op(BPF_JMP | BPF_JEQ | BPF_K, static_cast<uint32_t>(u >> 32), 1, 0));
    p.push_back(op(BPF_RET | BPF_K, kPass));
    p.push_back(op(BPF_LD | BPF_W | BPF_ABS, at + 4));
    p.push_back(op(BPF_JMP | BPF_JEQ | BPF_K, static_cast<uint32_t>(u), 0, 1));
    p.push_back(op(BPF_RET | BPF_K, kDrop));
  }
  if (ch.flags_mask != 0) {
    // the flags word (big-endian int32): none of the bits set, dropped; a
    // datagram too short for it passes (LCM's decoding refuses it)
    const auto at = static_cast<uint32_t>(kChannelAt + bytes + ch.flags_at);
    p.push_back(op(BPF_MISC | BPF_TXA, 0));
    p.push_back(op(BPF_JMP | BPF_JGE | BPF_K, at + 4, 1, 0));
    p.push_back(op(BPF_RET | BPF_K, kPass));
    p.push_back(op(BPF_LD | BPF_W | BPF_ABS, at));
    p.push_back(op(BPF_JMP | BPF_JSET | BPF_K, ch.flags_mask, 1, 0));
    p.push_back(op(BPF_RET | BPF_K, kDrop));
  }
  p.push_back(op(BPF_RET | BPF_K, kPass));
  for (size_t j : to_next) p[j].k = static_cast<uint32_t>(p.size() - j - 1);
}

std::vector<sock_filter> delivery_program(const std::vector<Delivered>& channels) {
  if (channels.empty()) throw std::invalid_argument("delivery_program: no channel");
  std::vector<sock_filter> p;
  // X = the datagram's length; too short to be an LCM message: pass
  p.push_back(op(BPF_LD | BPF_W | BPF_LEN, 0));
  p.push_back(op(BPF_MISC | BPF_TAX, 0));
  p.push_back(op(BPF_JMP | BPF_JGE | BPF_K, kChannelAt, 1, 0));
  p.push_back(op(BPF_RET | BPF_K, kPass));
  // not "LC02" (a fragment, or not LCM at all): pass
  p.push_back(op(BPF_LD | BPF_W | BPF_ABS, kUdpHeader));
  p.push_back(op(BPF_JMP | BPF_JEQ | BPF_K, kShortMagic, 1, 0));
  p.push_back(op(BPF_RET | BPF_K, kPass));
  for (const Delivered& ch : channels) emit_channel(p, ch);
  p.push_back(op(BPF_RET | BPF_K, kDrop));
  if (p.size() > BPF_MAXINSNS) throw std::invalid_argument("delivery_program: too many channels");
  return p;
}

bool attach_program(int fd, const std::vector<sock_filter>& program) {
  sock_fprog prog{static_cast<unsigned short>(program.size()), const_cast<sock_filter*>(program.data())};
  return setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog) == 0;
}

void note_subscribed(lcm::LCM& lcm, const std::string& channel) {
  Registry& r = registry()[&lcm];
  for (const auto& d : r.channels)
    if (d.channel == channel) return;
  r.channels.push_back(Delivered{channel, 0});
  refresh(r);  // a subscription after the filter: let it in, or let everything in
}

void note_unsubscribed(lcm::LCM& lcm, const std::string& channel) {
  Registry& r = registry()[&lcm];
  const auto it = std::find_if(r.channels.begin(), r.channels.end(), [&](const Delivered& d) { return d.channel == channel; });
  if (it == r.channels.end()) return;
  r.channels.erase(it);
  if (r.channels.empty()) {  // (a program needs a channel; LCM drops everything anyway)
    if (r.fd >= 0) setsockopt(r.fd, SOL_SOCKET, SO_DETACH_FILTER, nullptr, 0);
    r.fd = -1;
    return;
  }
  refresh(r);
}

void note_only_flagged(lcm::LCM& lcm, const std::string& channel, uint32_t mask, uint32_t at) {
  Registry& r = registry()[&lcm];
  for (auto& d : r.channels)
    if (d.channel == channel) {
      d.flags_mask = mask;
      d.flags_at = at;
      refresh(r);
      return;
    }
  throw std::logic_error("note_only_flagged: " + channel + " is not subscribed");
}

void note_own_source(lcm::LCM& lcm, const std::string& channel, int64_t source) {
  Registry& r = registry()[&lcm];
  for (auto& d : r.channels)
    if (d.channel == channel) {
      d.except_source = source;
      refresh(r);
      return;
    }
  throw std::logic_error("note_own_source: " + channel + " is not subscribed");
}

std::string deliver_only_subscribed(lcm::LCM& lcm, const std::string& url) {
  const char* off = std::getenv("NOMOTO_LCM_FILTER");
  if (off && std::string(off) == "0") return "every channel delivered (NOMOTO_LCM_FILTER=0)";
  Registry& r = registry()[&lcm];
  if (r.channels.empty()) return "every channel delivered (no subscription noted)";
  for (const auto& d : r.channels)
    if (!literal(d.channel)) return "every channel delivered (the subscription '" + d.channel + "' is a pattern)";
  const int port = udpm_port(url);
  if (port == 0) return "every channel delivered (not a udpm URL)";
  lcm.getFileno();  // (LCM opens its receive side here if it has not yet)
  const auto fds = sockets_on(port);
  if (fds.size() != 1)
    return "every channel delivered (" + std::to_string(fds.size()) + " sockets on port " + std::to_string(port) + ")";
  if (!attach_program(fds[0], program_for(r)))
    return std::string("every channel delivered (SO_ATTACH_FILTER: ") + std::strerror(errno) + ")";
  r.fd = fds[0];
  return "the kernel delivers only its " + std::to_string(r.channels.size()) + " channels";
}

}  // namespace nomoto::lcm_node
