#include "nomoto/core/units.hpp"
#include "nomoto/ident/limit_cycle.hpp"

#include <algorithm>
#include <cmath>

#include "nomoto/ident/zigzag.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace nomoto {

Indices ship_indices(const Ship& ship, double* p) {
  auto of = [&](ParamRole role) {  // (0 where the model has no such parameter: T2, T3 of nomoto1)
    const auto i = ship.model.find_role(role);
    return i ? ship.params[*i] : 0.0;
  };
  Indices ix{of(ParamRole::kGain), of(ParamRole::kTimeConstant), of(ParamRole::kSecondTimeConstant),
             of(ParamRole::kLeadTime)};
  if (p) *p = of(ParamRole::kCubic);
  return ix;
}

SimulatedCycle simulate_limit_cycle(const Ship& ship, double psi_star, double delta_star, double duration_s) {
  SimulatedCycle c;
  Hysteresis law(delta_star, psi_star);
  LoopOptions o;
  o.duration_s = duration_s;
  o.switching = Switching::kContinuous;
  LoopResult res;
  try {
    res = run_law(ship, law, o);
  } catch (const SolverError& e) {
    c.error = e.what();
    return c;
  }
  const auto& sw = res.stats.switch_times_s;
  c.switches = sw.size();
  if (sw.size() < 6) return c;
  c.found = true;
  const double from = sw[sw.size() - 5];
  const double period = (sw.back() - from) / 2.0;
  double hi = -1e300, lo = 1e300;
  for (size_t i = 0; i < res.series.size(); ++i)
    if (res.series.t_s[i] >= from) {
      hi = std::max(hi, res.series.heading_deg[i]);
      lo = std::min(lo, res.series.heading_deg[i]);
    }
  c.amplitude_rad = deg_to_rad(0.5 * (hi - lo));
  c.omega = 2 * M_PI / period;
  try {
    const auto z = analyse_zigzag(res.series);
    c.K_star = z.K;
    c.T_star = z.T;
  } catch (const std::exception&) {
  }
  return c;
}

std::vector<KStarPoint> kstar_curve(const Ship& ship, const std::vector<double>& ratios, double delta_star,
                                    double duration_s) {
  std::vector<KStarPoint> out;
  for (double q : ratios) {
    KStarPoint k;
    k.ratio = q;
    Hysteresis law(delta_star, q * delta_star);
    LoopOptions o;
    o.duration_s = duration_s;
    o.switching = Switching::kContinuous;
    try {
      const auto z = analyse_zigzag(run_law(ship, law, o).series);
      k.K_star = z.K;
      k.T_star = z.T;
    } catch (const std::exception& e) {
      k.error = e.what();
    }
    out.push_back(k);
  }
  return out;
}

}  // namespace nomoto
