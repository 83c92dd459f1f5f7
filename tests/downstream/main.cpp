#include <cmath>
#include <cstdio>

#include "nomoto/sim/closed_loop.hpp"

int main() {
  auto ship = nomoto::ship_from_args("nomoto1+rudder_bias", {"K=0.05", "T=30", "rudder_bias.bias_deg=0.5"});
  nomoto::Hysteresis law(10 * M_PI / 180, 10 * M_PI / 180);
  nomoto::LoopOptions o;
  o.duration_s = 200;
  auto res = nomoto::run_law(ship, law, o);
  std::printf("downstream: %zu rows, %zu switches\n", res.series.size(), res.stats.switch_times_s.size());
  return res.series.size() == 2001 && !res.stats.switch_times_s.empty() ? 0 : 1;
}
