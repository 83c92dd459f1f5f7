#pragma once
// What every reader's result must satisfy, shared by the libFuzzer targets
// (scripts/fuzz --libfuzzer) and tests/fuzz_test.cpp, which replays their
// corpora in ctest: columns of one length, time finite and increasing,
// every value finite and within the physics the CSV reader checks. A
// violation aborts (libFuzzer reports it as a crash).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "nomoto/model/time_series.hpp"

namespace nomoto::fuzz_checks {

inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz check failed: %s\n", what);
    std::abort();
  }
}

inline void check_series(const TimeSeries& ts) {
  const size_t n = ts.size();
  require(ts.heading_deg.size() == n, "heading column length");
  for (const auto* c : {&ts.rudder_deg, &ts.rudder_cmd_deg, &ts.yaw_rate_degps, &ts.speed_mps, &ts.disturbance_deg})
    require(c->empty() || c->size() == n, "a column's length");
  for (size_t i = 0; i < n; ++i) {
    require(std::isfinite(ts.t_s[i]) && std::abs(ts.t_s[i]) <= 1e10, "time finite, |t| <= 1e10 s");
    require(i == 0 || ts.t_s[i] > ts.t_s[i - 1], "time increasing");
    require(std::isfinite(ts.heading_deg[i]) && std::abs(ts.heading_deg[i]) <= 1.1e7, "heading within the physics");
    if (!ts.rudder_deg.empty()) require(std::abs(ts.rudder_deg[i]) <= 180, "rudder within the physics");
    if (!ts.yaw_rate_degps.empty()) require(std::abs(ts.yaw_rate_degps[i]) <= 360, "yaw rate within the physics");
    if (!ts.speed_mps.empty()) require(ts.speed_mps[i] >= 0 && ts.speed_mps[i] <= 300, "speed within the physics");
  }
}

}  // namespace nomoto::fuzz_checks
