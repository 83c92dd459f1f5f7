// The whole `nomoto stability` analysis (stability.hpp: analyse_stability),
// in the library so that the CLI and the Python package run the same.
#include <algorithm>

#include "nomoto/analysis/stability.hpp"

namespace nomoto {

StabilityReport analyse_stability(Ship ship, const Law& law, double dt, double offset_deg, double duration_s) {
  ship.sea = SeaState{};  // (calm water: the loop is analysed without the seaway)
  StabilityReport r;
  double p = 0.0;
  r.loop = with_law(loop_of_ship(ship, dt, &p), law);
  r.cycles = predict_cycles(r.loop);
  if (p != 0)
    r.notes.push_back("the ship's cubic yaw term is not in the linear part: the prediction uses its linear model");
  const SimulationPlan plan = simulation_plan(r.cycles);
  const double offset = std::isfinite(offset_deg) ? offset_deg : plan.offset_deg;
  r.duration_s = std::isfinite(duration_s) ? duration_s : plan.duration_s;
  auto l = law.clone();
  r.simulated = simulate_oscillation(ship, *l, dt, offset, r.duration_s);
  r.simulated_offset_deg = offset;
  r.runs.push_back({offset, r.simulated});
  if (!std::isfinite(offset_deg) && plan.smallest_stable_deg == 0 && !std::isfinite(r.simulated.period_s)) {
    // nothing predicted and nothing from far off: a cycle may still live
    // near the course (the loop's behaviour depends on where it starts)
    const double near = std::max(1.5 * chain_threshold(r.loop) / kRad, 0.5);
    auto l2 = law.clone();
    const SimulatedOscillation s2 = simulate_oscillation(ship, *l2, dt, near, r.duration_s);
    r.runs.push_back({near, s2});
    if (std::isfinite(s2.period_s)) r.simulated = s2, r.simulated_offset_deg = near;
  }
  r.agreement = judge_prediction(r.cycles, r.simulated);
  return r;
}

}  // namespace nomoto
