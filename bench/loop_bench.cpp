// In-process closed loop, 1 h of ship time at 10 Hz control: nomoto2+cubic_yaw
// (the Fig. 2 freighter with p = 200 s^2) in a 10/10 zigzag, against a
// fixed-step RK4 reference (tests/rk4_reference.hpp). Reports solver steps,
// re-initialisations and the max heading difference to RK4 as counters.
//
//   ./bench/loop_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <cmath>

#include "nomoto/core/units.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "rk4_reference.hpp"

namespace {
using nomoto::kDeg;
using nomoto::kRad;

nomoto::Ship ship() {
  return nomoto::ship_from_args("nomoto2+cubic_yaw", {"K=0.09", "T1=45", "T2=6", "T3=10", "cubic_yaw.p=200"});
}

void run_cvode(benchmark::State& state, nomoto::IntegratorOptions::Method method, double rtol) {
  const nomoto::Ship s = ship();
  nomoto::LoopOptions o;
  o.duration_s = 3600.0;
  o.integrator.method = method;
  o.integrator.rtol = rtol;
  o.integrator.atol = rtol * 1e-2;
  nomoto::LoopResult res;
  for (auto _ : state) {
    nomoto::Hysteresis law(10 * kRad, 10 * kRad);
    res = nomoto::run_law(s, law, o);
    benchmark::DoNotOptimize(res.series.heading_deg.data());
  }
  nomoto::Hysteresis ref_law(10 * kRad, 10 * kRad);
  const auto ref = nomoto::test::rk4_zigzag_heading({0.09, 45, 6, 10, 200, 0.0, true}, s.gear, ref_law, 0.1,
                                                    3600.0, 20);
  double worst = 0;
  for (size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] * kDeg - res.series.heading_deg[i]));
  state.counters["ticks"] = static_cast<double>(res.stats.ticks);
  state.counters["steps"] = static_cast<double>(res.stats.steps);
  state.counters["reinits"] = static_cast<double>(res.stats.reinits);
  state.counters["max_err_vs_rk4_deg"] = worst;
  state.counters["ns_per_tick"] = benchmark::Counter(static_cast<double>(res.stats.ticks),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void BM_Zigzag1h_Adams_rtol1e8(benchmark::State& s) { run_cvode(s, nomoto::IntegratorOptions::Method::kAdams, 1e-8); }
void BM_Zigzag1h_Adams_rtol1e6(benchmark::State& s) { run_cvode(s, nomoto::IntegratorOptions::Method::kAdams, 1e-6); }
void BM_Zigzag1h_Bdf_rtol1e8(benchmark::State& s) { run_cvode(s, nomoto::IntegratorOptions::Method::kBdf, 1e-8); }

/// Every law: 1 h, the PID and the dead band from 20 deg off the course (the
/// PID's output changes at every tick: some 36,000 commands, 72,000 kinks).
void run_law_bench(benchmark::State& state, const nomoto::LawSpec& spec,
                   nomoto::IntegratorOptions::Method method = nomoto::IntegratorOptions::Method::kAdams,
                   double wave_rms_deg = 0.0) {
  nomoto::Ship s = ship();
  s.sea.wave_rms_deg = wave_rms_deg;  // (0.6 rad/s, zeta 0.1, seed 1: the README's sea)
  nomoto::LoopOptions o;
  o.integrator.method = method;
  o.duration_s = 3600.0;
  o.heading0_deg = -20.0;
  o.setpoint_deg = 0.0;
  nomoto::LoopResult res;
  for (auto _ : state) {
    auto law = spec.make();
    res = nomoto::run_law(s, *law, o);
    benchmark::DoNotOptimize(res.series.heading_deg.data());
  }
  double worst = NAN;
  if (wave_rms_deg == 0.0) {  // (the RK4 reference is calm)
    auto ref_law = spec.make();
    const auto ref = nomoto::test::rk4_zigzag_heading({0.09, 45, 6, 10, 200, 0.0, true}, s.gear, *ref_law, 0.1,
                                                      3600.0, 20, -20.0 * kRad);
    worst = 0;
    for (size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] * kDeg - res.series.heading_deg[i]));
  }
  state.counters["steps"] = static_cast<double>(res.stats.steps);
  state.counters["reinits"] = static_cast<double>(res.stats.reinits);
  state.counters["commands"] = static_cast<double>(res.stats.switch_times_s.size());
  state.counters["max_err_vs_rk4_deg"] = worst;
}
void BM_Pid1h(benchmark::State& s) { run_law_bench(s, {"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}}); }
void BM_Pid1h_Erk(benchmark::State& s) {
  run_law_bench(s, {"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}}, nomoto::IntegratorOptions::Method::kErk);
}
/// The PID hour in the README's sea (5 deg RMS at 0.6 rad/s, zeta 0.1).
void BM_PidWaves1h_Adams(benchmark::State& s) {
  run_law_bench(s, {"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}}, nomoto::IntegratorOptions::Method::kAdams, 5.0);
}
void BM_PidWaves1h_Erk(benchmark::State& s) {
  run_law_bench(s, {"pid", {{"kp", 1.5}, {"ki", 0.002}, {"kd", 30}}}, nomoto::IntegratorOptions::Method::kErk, 5.0);
}
void BM_Deadband1h_Erk(benchmark::State& s) {
  run_law_bench(s, {"deadband", {{"band", 1}, {"gain", 1}, {"lowpass", 10}}}, nomoto::IntegratorOptions::Method::kErk);
}
void BM_Zigzag1h_Erk_rtol1e8(benchmark::State& s) { run_cvode(s, nomoto::IntegratorOptions::Method::kErk, 1e-8); }
void BM_Deadband1h(benchmark::State& s) { run_law_bench(s, {"deadband", {{"band", 1}, {"gain", 1}, {"lowpass", 10}}}); }

void BM_Zigzag1h_Rk4_h5ms(benchmark::State& state) {
  const nomoto::Ship s = ship();
  for (auto _ : state) {
    nomoto::Hysteresis law(10 * kRad, 10 * kRad);
    auto h = nomoto::test::rk4_zigzag_heading({0.09, 45, 6, 10, 200, 0.0, true}, s.gear, law, 0.1, 3600.0, 20);
    benchmark::DoNotOptimize(h.data());
  }
}
}  // namespace

BENCHMARK(BM_Zigzag1h_Adams_rtol1e8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Zigzag1h_Adams_rtol1e6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Zigzag1h_Bdf_rtol1e8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Zigzag1h_Rk4_h5ms)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Zigzag1h_Erk_rtol1e8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pid1h)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pid1h_Erk)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Deadband1h_Erk)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PidWaves1h_Adams)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PidWaves1h_Erk)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Deadband1h)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
