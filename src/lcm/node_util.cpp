#include "node_util.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>

#include <poll.h>
#include <sys/prctl.h>
#include <time.h>

namespace nomoto {
namespace {
std::atomic<bool> g_stop{false};
std::atomic<long> g_handovers{0};
}

void request_stop() { g_stop.store(true); }
void request_handover() { g_handovers.fetch_add(1); }
bool stop_requested() { return g_stop.load(); }

long long wall_utime() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

namespace lcm_node {

bool take_handover_request(long* seen) {
  const long now = g_handovers.load();
  if (now == *seen) return false;
  *seen = now;
  return true;
}

double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int64_t new_source_id() {
  std::random_device rd;
  return (static_cast<int64_t>(rd()) << 31) ^ static_cast<int64_t>(rd()) ^ wall_utime();
}

bool opened(lcm::LCM& lcm, const char* who, const std::string& url) {
  if (lcm.good()) return true;
  std::fprintf(stderr, "%s: cannot open LCM (url '%s')\n", who, url.c_str());
  return false;
}

void pump(lcm::LCM& lcm, double seconds) {
  // One wait on LCM's file descriptor and the deadline together, to the
  // nanosecond (lcm.handleTimeout rounds to milliseconds): the only wake-ups
  // are a message or the deadline. Then that one message (select, read and
  // select again for each one waiting cost two system calls more a message).
  const double s = std::max(0.0, seconds);
  timespec ts;
  ts.tv_sec = static_cast<time_t>(s);
  ts.tv_nsec = static_cast<long>((s - static_cast<double>(ts.tv_sec)) * 1e9);
  pollfd fd{lcm.getFileno(), POLLIN, 0};
  const int r = ::ppoll(&fd, 1, &ts, nullptr);
  if (r > 0 && (fd.revents & POLLIN)) lcm.handle();
}

void precise_timers() {
  // the kernel's default timer slack (50 us) delays every wake-up by up to it
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
}

disturbance_t disturbance_message(const Disturbance& sea, long k, double t, int64_t source) {
  disturbance_t d{};
  d.utime = wall_utime();
  d.seq = k;
  d.source = source;
  d.t_sim = t;
  d.wave = sea.wave(t);
  d.wind = sea.wind(t);
  d.total = sea.total(t);
  d.heading_noise = sea.heading_noise(k);
  d.yaw_rate_noise = sea.yaw_rate_noise(k);
  return d;
}

void drain(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

}  // namespace lcm_node
}  // namespace nomoto
