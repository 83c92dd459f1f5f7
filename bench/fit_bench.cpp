// nomoto fit of nomoto1+rudder_bias+cubic_yaw to 4 manoeuvres x 5,000 samples
// at 10 Hz (10/10 and 20/20 zigzags, (1, 5) modified zigzag, 35 deg turn),
// simulated with noise (seeded). Reports simulations and iterations.
//   ./bench/fit_bench --benchmark_min_time=3
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "nomoto/core/units.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace {

std::vector<nomoto::TimeSeries> campaign() {
  const auto ship = nomoto::ship_from_args("nomoto1+rudder_bias+cubic_yaw",
                                           {"K=0.06", "T=25", "rudder_bias.bias_deg=0.5", "cubic_yaw.p=800"});
  std::mt19937 gen(2026);
  std::normal_distribution<double> n_psi(0.0, 0.05), n_r(0.0, 0.02), n_d(0.0, 0.05);
  std::vector<nomoto::TimeSeries> out;
  nomoto::LoopOptions o;
  o.duration_s = 499.9;  // 5,000 samples
  auto noisy = [&](nomoto::TimeSeries ts) {
    for (size_t i = 0; i < ts.size(); ++i) {
      ts.heading_deg[i] += n_psi(gen);
      ts.yaw_rate_degps[i] += n_r(gen);
      ts.rudder_deg[i] += n_d(gen);
    }
    return ts;
  };
  for (auto [d, p] : {std::pair{10.0, 10.0}, std::pair{20.0, 20.0}, std::pair{5.0, 1.0}}) {
    nomoto::Hysteresis law(d * nomoto::kRad, p * nomoto::kRad);
    out.push_back(noisy(nomoto::run_law(ship, law, o).series));
  }
  nomoto::StepProgramme turn(35 * nomoto::kRad, 35.0 / 2.32);
  out.push_back(noisy(nomoto::run_programme(ship, turn, o).series));
  return out;
}

/// The cubic model under CVODES: analytic sensitivity right-hand sides and
/// Jacobian (default) or CVODES' difference quotients.
void fit_cubic(benchmark::State& state, bool analytic) {
  const auto files = campaign();
  nomoto::FitOptions o;
  o.analytic_sensitivities = analytic;
  nomoto::FitResult r;
  for (auto _ : state) {
    r = nomoto::fit_model(files, "nomoto1+rudder_bias+cubic_yaw", o);
    benchmark::DoNotOptimize(r.params.data());
  }
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters["iterations"] = r.iterations;
  state.counters["K"] = r.param("nomoto1.K");
  state.counters["T"] = r.param("nomoto1.T");
  state.counters["bias_deg"] = r.param("rudder_bias.bias_deg");
  state.counters["p"] = r.param("cubic_yaw.p");
  state.counters["samples"] = static_cast<double>(files[0].size() * files.size());
}
void BM_Fit4x5000(benchmark::State& s) { fit_cubic(s, true); }
void BM_Fit4x5000_DifferenceQuotients(benchmark::State& s) { fit_cubic(s, false); }
}  // namespace

/// The linear models on the same campaign: the exact discretisation (default)
/// against CVODES with difference-quotient sensitivities (exact_linear off).
void fit_linear(benchmark::State& state, const std::string& spec, bool exact) {
  const auto files = campaign();
  nomoto::FitOptions o;
  o.exact_linear = exact;
  nomoto::FitResult r;
  for (auto _ : state) {
    r = nomoto::fit_model(files, spec, o);
    benchmark::DoNotOptimize(r.params.data());
  }
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters["iterations"] = r.iterations;
  state.counters["K"] = r.params[0];
}
void BM_FitNomoto1_Exact(benchmark::State& s) { fit_linear(s, "nomoto1", true); }
void BM_FitNomoto1_Cvodes(benchmark::State& s) { fit_linear(s, "nomoto1", false); }
void BM_FitNomoto1Bias_Exact(benchmark::State& s) { fit_linear(s, "nomoto1+rudder_bias", true); }
void BM_FitNomoto1Bias_Cvodes(benchmark::State& s) { fit_linear(s, "nomoto1+rudder_bias", false); }
void BM_FitNomoto2_Exact(benchmark::State& s) { fit_linear(s, "nomoto2", true); }

/// A ladder step: nomoto1+rudder_bias started from the nomoto1 estimate (nested start).
void BM_LadderStepNestedStart(benchmark::State& state) {
  const auto files = campaign();
  const auto base = nomoto::fit_model(files, "nomoto1");
  nomoto::FitOptions o;
  o.start = {{"nomoto1.K", base.param("nomoto1.K")}, {"nomoto1.T", base.param("nomoto1.T")}};
  nomoto::FitResult r;
  for (auto _ : state) {
    r = nomoto::fit_model(files, "nomoto1+rudder_bias", o);
    benchmark::DoNotOptimize(r.params.data());
  }
  state.counters["iterations"] = r.iterations;
  state.counters["bias_deg"] = r.param("rudder_bias.bias_deg");
}

BENCHMARK(BM_Fit4x5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fit4x5000_DifferenceQuotients)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitNomoto1_Exact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitNomoto1_Cvodes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitNomoto1Bias_Exact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitNomoto1Bias_Cvodes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitNomoto2_Exact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LadderStepNestedStart)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
