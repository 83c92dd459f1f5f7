// The floor under the lockstep loop's speed on this machine: three processes
// in a ring over LCM udpm, doing nothing but answering (not a test).
//   lcm_ring ROLE STEPS [--filter]
// Role 0 publishes RING_A and waits for RING_C; role 1 answers RING_A with
// RING_B and one more message nobody reads (as the autopilot's status);
// role 2 answers RING_B with RING_C. Four messages a step, as a lockstep
// step of nomoto's three processes; --filter gives each process the
// kernel's delivery by channel (src/lcm/delivery_filter.hpp), as they have.
// Role 0 prints the steps a second. Run inside a private network namespace
// (bench/lcm_ring.sh).
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../src/lcm/delivery_filter.hpp"

namespace {
struct Ring {
  lcm::LCM& lcm;
  int role;
  bool got = false;
  char payload[100] = {};
  void on(const lcm::ReceiveBuffer*, const std::string& channel) {
    if (role == 1 && channel == "RING_A") {
      lcm.publish("RING_B", payload, sizeof payload);
      lcm.publish("RING_STATUS", payload, sizeof payload);
    } else if (role == 2 && channel == "RING_B") {
      lcm.publish("RING_C", payload, sizeof payload);
    } else if (role == 0 && channel == "RING_C") {
      got = true;
    }
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: lcm_ring ROLE STEPS [--filter]\n");
    return 2;
  }
  const int role = std::atoi(argv[1]);
  const long steps = std::atol(argv[2]);
  const bool filter = argc > 3 && std::strcmp(argv[3], "--filter") == 0;
  lcm::LCM lcm;
  if (!lcm.good()) return 1;
  Ring ring{lcm, role};
  const char* reads = role == 0 ? "RING_C" : role == 1 ? "RING_A" : "RING_B";
  lcm.subscribe(reads, &Ring::on, &ring);
  nomoto::lcm_node::note_subscribed(lcm, reads);
  if (filter) std::fprintf(stderr, "ring %d: %s\n", role, nomoto::lcm_node::deliver_only_subscribed(lcm, "").c_str());
  if (role != 0) {
    for (;;) lcm.handle();
  }
  while (!ring.got) {  // until both others answer
    lcm.publish("RING_A", ring.payload, sizeof ring.payload);
    lcm.handleTimeout(100);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    ring.got = false;
    lcm.publish("RING_A", ring.payload, sizeof ring.payload);
    while (!ring.got) lcm.handle();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s %.0f steps/s\n", filter ? "filtered" : "unfiltered", steps / s);
  return 0;
}
