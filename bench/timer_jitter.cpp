// The bare timer's own jitter on this machine: a std::this_thread::sleep_until
// loop at HZ for SECONDS, each wake-up's lateness against its due time
// (p50, p99, max), with the kernel's default timer slack and with 1 ns (as
// the realtime processes set it). The floor under the loop's tick lateness.
//   bench/timer_jitter [HZ] [SECONDS]
#include <sys/prctl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  const double hz = argc > 1 ? std::atof(argv[1]) : 50.0;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 60.0;
  for (unsigned long slack : {0UL, 1UL}) {
    if (slack) prctl(PR_SET_TIMERSLACK, slack, 0, 0, 0);
    using clk = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(1.0 / hz));
    const long n = static_cast<long>(hz * seconds);
    std::vector<double> late;
    late.reserve(n);
    auto due = clk::now() + period;
    for (long k = 0; k < n; ++k, due += period) {
      std::this_thread::sleep_until(due);
      late.push_back(std::chrono::duration<double, std::micro>(clk::now() - due).count());
    }
    std::sort(late.begin(), late.end());
    auto q = [&](double p) { return late[std::min(late.size() - 1, static_cast<size_t>(p * (late.size() - 1) + 0.5))]; };
    std::printf("sleep_until at %g Hz for %g s (%s timer slack): lateness p50 %.0f us, p99 %.0f us, max %.0f us\n", hz,
                seconds, slack ? "1 ns" : "default", q(0.5), q(0.99), late.back());
  }
  return 0;
}
