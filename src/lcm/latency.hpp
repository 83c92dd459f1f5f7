#pragma once
// A realtime ship's timing report: the latency from each state published to
// the rudder state answering it, and the percentiles of a sample. Private to
// src/lcm/.

#include <algorithm>

#include "nomoto/core/stats.hpp"
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace nomoto::lcm_node {

/// p50, p99 and max of a sample (not empty).
struct Percentiles {
  double p50, p99, max;
  explicit Percentiles(const std::vector<double>& s)
      : p50(quantile(s, 0.5)), p99(quantile(s, 0.99)), max(quantile(s, 1.0)) {}
};

struct Latency {
  std::vector<double> us;
  void report(const std::string& file, long missed, long late, long ticks) const {
    if (us.empty()) {
      std::fprintf(stderr, "ship: no loop latency measured\n");
      return;
    }
    const Percentiles q(us);
    std::fprintf(stderr,
                 "ship: loop latency over %zu ticks: p50 %.0f us, p99 %.0f us, max %.0f us; missed ticks %ld, late "
                 "(> 1 ms) %ld of %ld\n",
                 us.size(), q.p50, q.p99, q.max, missed, late, ticks);
    if (!file.empty()) {
      std::ofstream out(file);
      for (double v : us) out << v << "\n";
    }
  }
};

}  // namespace nomoto::lcm_node
