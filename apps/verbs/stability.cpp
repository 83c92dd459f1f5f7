// nomoto stability: describing-function prediction of the self-excited
// oscillations of a ship's loop with a nonlinear autopilot and gear
// (generalised Nyquist criterion), checked against the time-domain simulation.
//
//   Ship + law + gear --> NonlinearLoop --> predict_cycles (harmonic balance, Loeb) --\
//                     \-> run_law (calm water, from an offset course) --> simulated cycle --> report, JSON, Nyquist plot
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "../cli_common.hpp"
#include "nomoto/report/plot.hpp"
#include "../verb.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/limit_cycle.hpp"
#include "nomoto/analysis/stability.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace nomoto::cli {
namespace {

class StabilityVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* s = app.add_subcommand("stability", "describing-function prediction of the loop's self-excited "
                                              "oscillations (amplitude, period, stability) vs simulation");
    ship_.add(s);
    LawArgs::add_law_flag(s, law_.law);
    law_.add(s, false);
    s->add_option("--dt", dt_, "control period [s]")->capture_default_str();
    s->add_option("--duration", duration_, "simulated time [s] (default: 20 predicted periods, at least 3,000 s)");
    s->add_option("--offset", offset_, "initial heading off the course [deg] (default: 1.2 x the smallest stable "
                                       "cycle predicted, else 10)");
    s->add_option("--plot", plot_, "Nyquist plot of the loop with the -1/N(A) loci (PNG)")->check(output_file());
    s->add_option("--json", json_, "write the result as JSON here ('-': stdout)")->check(output_file());
    return s;
  }

  int run() override {
    Ship ship = ship_.build();
    if (ship.sea.any()) std::fprintf(stderr, "stability: the loop is analysed in calm water: the seaway is left out\n");
    ship.sea = SeaState{};
    const LawSpec spec = law_.spec();
    auto law = spec.make();
    const GearParams gear = effective_gear(ship);
    // every registered law that splits into a linear part and an element
    // (Law::element; a relay beyond the gear's travel is clamped in the chain)
    StabilityReport rep;
    try {
      rep = analyse_stability(ship, *law, dt_, offset_, duration_);
    } catch (const std::invalid_argument& ex) {
      throw CLI::ValidationError("--law", ex.what());
    }
    const auto& cycles = rep.cycles;
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s\nlaw %s; gear max %g deg, rate %g deg/s, backlash %g deg, lag %g s; control period %g s\n",
                 ship.describe().c_str(), spec.describe().c_str(), gear.max_deg, gear.rate_degps, gear.deadzone_deg,
                 gear.lag_s, dt_);
    std::fprintf(out, "describing function (harmonic balance 1 + N(A, w) L(jw) = 0): %zu cycle%s\n", cycles.size(),
                 cycles.size() == 1 ? "" : "s");
    for (const auto& c : cycles)
      std::fprintf(out, "  heading amplitude %.3f deg, omega %.4f rad/s, period %.1f s, %s\n", c.amplitude_rad / kRad,
                   c.omega, c.period_s, c.stable ? "stable (a limit cycle)" : "unstable (a threshold)");
    if (cycles.empty()) std::fprintf(out, "  none predicted: the loop settles (or diverges)\n");
    for (const auto& [from, so] : rep.runs) {
      std::fprintf(out, "simulated from %g deg off the course for %g s: ", from, rep.duration_s);
      if (std::isfinite(so.period_s))
        std::fprintf(out, "heading amplitude %.3f deg, period %.1f s\n", so.amplitude_deg, so.period_s);
      else
        std::fprintf(out, "no periodic oscillation (last 40 %%: %.4f deg half peak to peak)\n", so.amplitude_deg);
    }
    if (!rep.agreement.agrees) {
      std::fprintf(out, "WARNING: the prediction and the simulation disagree: %s\n", rep.agreement.reason.c_str());
      if (out != stderr) std::fprintf(stderr, "stability: warning: the prediction and the simulation disagree\n");
    }
    for (const auto& n : rep.notes) std::fprintf(out, "note: %s\n", n.c_str());
    if (!plot_.empty()) nyquist(rep.loop, cycles);
    if (!json_.empty()) write_json(to_json(rep, spec.describe()), json_);
    return 0;
  }

 private:
  /// L(jw) and, at each predicted cycle's frequency (or where L crosses the
  /// negative real axis), the locus -1/N(A, w) for A along its range.
  void nyquist(const NonlinearLoop& l, const std::vector<PredictedCycle>& cycles) const {
    const auto [w_lo, w_hi] = frequency_range(l);
    std::vector<double> ws, re, im;
    for (int i = 0; i < 800; ++i) {
      ws.push_back(w_lo * std::pow(w_hi / w_lo, i / 799.0));
      const auto L = loop_linear_part(l, ws.back());
      re.push_back(L.real()), im.push_back(L.imag());
    }
    std::vector<double> freqs;
    for (const auto& c : cycles) freqs.push_back(c.omega);
    if (freqs.empty()) {  // where the phase of L passes -180 deg
      for (int i = 1; i < 800; ++i)
        if ((im[i - 1] < 0) != (im[i] < 0) && re[i] < 0) {
          freqs.push_back(ws[i]);
          break;
        }
    }
    Gnuplot g(plot_);
    g.data("L", {re, im});
    std::string plot = "plot $L with lines lw 2 title 'L(jw)'";
    double scale = 0;
    const double thr = chain_threshold(l);
    for (size_t k = 0; k < freqs.size(); ++k) {
      std::vector<double> nr, ni;
      for (int i = 0; i < 200; ++i) {
        const double A = std::max(thr * 1.001, 1e-4) * std::pow(1e3, i / 199.0);
        const auto N = chain_describing_function(l, A, freqs[k]);
        if (std::abs(N) < 1e-12) continue;
        const auto m = -1.0 / N;
        nr.push_back(m.real()), ni.push_back(m.imag());
      }
      const std::string name = "N" + std::to_string(k);
      g.data(name, {nr, ni});
      char t[96];
      std::snprintf(t, sizeof t, "-1/N(A) at w = %.4f rad/s", freqs[k]);
      plot += ", $" + name + " with lines lw 2 dt 2 title " + Gnuplot::quote(t);
    }
    for (const auto& c : cycles) {
      const auto L = loop_linear_part(l, c.omega);
      scale = std::max(scale, std::abs(L));
    }
    if (scale == 0) scale = 1;
    char range[160];
    std::snprintf(range, sizeof range, "set xrange [%g:%g]\nset yrange [%g:%g]", -4 * scale, 2 * scale, -3 * scale,
                  3 * scale);
    g.line("set title 'Nyquist: the loop L(jw) and the -1/N(A) loci; a crossing is a predicted oscillation'");
    // the legend below the axes, never over the curves
    g.line("set xlabel 'Re L'\nset ylabel 'Im L'\nset grid\nset key outside below center horizontal\nset size ratio -1");
    g.line(range);
    if (!cycles.empty()) {
      std::vector<double> cr, ci;
      for (const auto& c : cycles) {
        const auto L = loop_linear_part(l, c.omega);
        cr.push_back(L.real()), ci.push_back(L.imag());
      }
      g.data("C", {cr, ci});
      plot += ", $C with points pt 7 ps 2 title 'predicted cycles'";
    }
    g.line(plot);
    if (g.run()) std::fprintf(stderr, "wrote %s\n", plot_.c_str());
  }

  ShipArgs ship_;
  LawArgs law_;
  double dt_ = 0.1, duration_ = NAN, offset_ = NAN;
  std::string plot_, json_;
};

}  // namespace

NOMOTO_REGISTER_VERB(stability, 76, StabilityVerb);

}  // namespace nomoto::cli
