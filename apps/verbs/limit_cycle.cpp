// nomoto limit-cycle and nomoto kstar: the describing-function limit cycles
// of a (psi*, delta*) zigzag (Fujino & Motora eqs. 3-6, 14-15) against the
// simulated cycle, and K*, T* against psi*/delta* (Figs. 5-6).
//
//   Ship --> describing_function_roots, critical_ratio   \
//        --> simulate_limit_cycle (exact relay switching) --> report, JSON
#include <cmath>
#include <cstdio>
#include <string>

#include "../cli_common.hpp"
#include "../verb.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/frequency.hpp"
#include "nomoto/ident/limit_cycle.hpp"
#include "nomoto/analysis/stability.hpp"
#include "nomoto/report/json.hpp"

namespace nomoto::cli {
namespace {

class LimitCycleVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* lc = app.add_subcommand("limit-cycle",
                                  "describing-function limit cycles of a (psi*, delta*) zigzag vs simulation");
    ship_.add(lc);
    lc->add_option("--psi-star", psi_, "switching heading psi* [deg]")->capture_default_str();
    lc->add_option("--delta-star", delta_, "relay rudder delta* [deg]")->capture_default_str();
    lc->add_option("--duration", duration_, "simulated time [s]")->capture_default_str();
    lc->add_option("--json", json_, "write the result as JSON here ('-': stdout)")->check(output_file());
    return lc;
  }

  int run() override {
    if (!(psi_ >= 0.0 && std::isfinite(psi_))) throw CLI::ValidationError("--psi-star", "must be >= 0 deg");
    if (!(delta_ > 0.0 && std::isfinite(delta_))) throw CLI::ValidationError("--delta-star", "must be > 0 deg");
    if (!(duration_ > 0.0 && duration_ <= 1e6)) throw CLI::ValidationError("--duration", "must be in (0, 1e6] s");
    const Ship ship = ship_.build();
    double p = 0.0;
    const Indices ix = ship_indices(ship, &p);
    const double ps = psi_ * kRad, ds = delta_ * kRad;
    const double Lu =
        std::isfinite(ship.length_m) && std::isfinite(ship.speed_mps) ? ship.length_m / ship.speed_mps : NAN;
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s\n(psi*, delta*) = (%g, %g) deg\n", ship.describe().c_str(), psi_, delta_);
    const auto roots = describing_function_roots(ix, p, ps, ds);
    nlohmann::json jr = nlohmann::json::array();
    std::fprintf(out, "describing function (Fujino eqs. 3-6%s): %zu root(s)\n", p != 0 ? ", 14-15" : "",
                 roots.size());
    for (const auto& r : roots) {
      std::fprintf(out, "  amplitude %.5g rad (%.4g deg), omega %.5g rad/s (omega' %.5g), %s\n", r.amplitude,
                   r.amplitude / kRad, r.omega, r.omega * Lu, r.stable ? "stable" : "unstable");
      jr.push_back(to_json(r, Lu));
    }
    const double crit = critical_ratio(ix);
    std::fprintf(out, "critical psi*/delta*: %s\n",
                 std::isfinite(crit) ? std::to_string(crit).c_str() : "none (course-stable ship)");
    const SimulatedCycle c = simulate_limit_cycle(ship, ps, ds, duration_);
    if (c.found)
      std::fprintf(out,
                   "simulated: amplitude %.5g rad (%.4g deg), omega %.5g rad/s (omega' %.5g), K* %.5g 1/s, T* %.5g s\n",
                   c.amplitude_rad, c.amplitude_rad / kRad, c.omega, c.omega * Lu, c.K_star, c.T_star);
    else if (!c.error.empty())
      std::fprintf(out, "simulated: %s\n", c.error.c_str());
    else
      std::fprintf(out, "simulated: no sustained cycle in %g s (%zu switches)\n", duration_, c.switches);
    // The same loop by the harmonic balance of `nomoto stability`: the whole
    // chain (relay, the gear's travel and rate) rather than Fujino's ideal
    // relay; both are judged against the simulation.
    // (the simulation switches at the exact crossing: no hold; the chain
    // clamps the relay to the gear's travel)
    const NonlinearLoop l = with_law(loop_of_ship(ship, 1e-3), Hysteresis(ds, ps));
    const auto loop_cycles = predict_cycles(l);
    std::fprintf(out, "harmonic balance of the whole loop (relay and gear, as nomoto stability): %zu cycle%s\n",
                 loop_cycles.size(), loop_cycles.size() == 1 ? "" : "s");
    nlohmann::json jl = nlohmann::json::array();
    for (const auto& lc : loop_cycles) {
      std::fprintf(out, "  amplitude %.4g deg, omega %.5g rad/s, %s\n", lc.amplitude_rad / kRad, lc.omega,
                   lc.stable ? "stable" : "unstable");
      jl.push_back({{"amplitude_rad", lc.amplitude_rad}, {"omega", lc.omega}, {"stable", lc.stable}});
    }
    SimulatedOscillation so;
    if (c.found) so.amplitude_deg = c.amplitude_rad / kRad, so.period_s = 2 * M_PI / c.omega;
    // Fujino's roots and the whole loop's, each against the simulation
    std::vector<PredictedCycle> fujino;
    for (const auto& r : roots) {
      PredictedCycle pc;
      pc.amplitude_rad = r.amplitude;
      pc.x_amplitude = r.amplitude;
      pc.omega = r.omega;
      pc.period_s = 2 * M_PI / r.omega;
      pc.stable = r.stable;
      fujino.push_back(pc);
    }
    const Agreement a_loop = judge_prediction(loop_cycles, so), a_fujino = judge_prediction(fujino, so);
    if (!a_loop.agrees)
      std::fprintf(out, "WARNING: the whole loop's harmonic balance and the simulation disagree: %s\n",
                   a_loop.reason.c_str());
    if (!a_fujino.agrees)
      std::fprintf(out, "WARNING: Fujino's describing function (an ideal relay%s) and the simulation disagree: %s\n",
                   std::isfinite(l.rate_radps) && l.rate_radps < 1e3 ? ", no rate limit" : "", a_fujino.reason.c_str());
    if (!a_loop.agrees || !a_fujino.agrees)
      std::fprintf(stderr, "limit-cycle: warning: a prediction and the simulation disagree\n");
    write_json({{"describing_function", jr},
                {"critical_ratio", num_or_null(crit)},
                {"simulated", to_json(c, Lu)},
                {"loop_harmonic_balance", jl},
                {"agreement",
                 {{"describing_function", {{"agrees", a_fujino.agrees}, {"reason", a_fujino.reason}}},
                  {"loop_harmonic_balance", {{"agrees", a_loop.agrees}, {"reason", a_loop.reason}}}}}},
               json_);
    return 0;
  }

 private:
  ShipArgs ship_;
  double psi_ = 1.0, delta_ = 5.0, duration_ = 3000.0;
  std::string json_;
};

class KStarVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* ks = app.add_subcommand("kstar", "K*, T* of modified zigzags against psi*/delta* (Fujino Figs. 5-6)");
    ship_.add(ks);
    ks->add_option("--ratios", ratios_, "psi*/delta* values")->delimiter(',');
    ks->add_option("--delta-star", delta_, "relay rudder delta* [deg]")->capture_default_str();
    ks->add_option("--json", json_, "write the result as JSON here ('-': stdout)")->check(output_file());
    return ks;
  }

  int run() override {
    const Ship ship = ship_.build();
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s\nK*, T* against psi*/delta* (delta* = %g deg; Fujino & Motora Figs. 5-6)\n",
                 ship.describe().c_str(), delta_);
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& k : kstar_curve(ship, ratios_, delta_ * kRad)) {
      if (!k.error.empty()) std::fprintf(out, "  psi*/delta* = %g: %s\n", k.ratio, k.error.c_str());
      std::fprintf(out, "  psi*/delta* = %-6g K* = %-10.5g T* = %.5g\n", k.ratio, k.K_star, k.T_star);
      rows.push_back(to_json(k));
    }
    write_json({{"delta_star_deg", delta_}, {"rows", rows}}, json_);
    return 0;
  }

 private:
  ShipArgs ship_;
  std::vector<double> ratios_ = {0.1, 0.2, 0.5, 1.0};
  double delta_ = 10.0;
  std::string json_;
};

}  // namespace

NOMOTO_REGISTER_VERB(limit_cycle, 60, LimitCycleVerb);
NOMOTO_REGISTER_VERB(kstar, 70, KStarVerb);

}  // namespace nomoto::cli
