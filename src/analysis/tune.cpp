// The heading autopilot designed for an identified ship: the closed form,
// Koyama's criterion on seeded seas, Nelder-Mead over the law's gains, and
// the checks of the result (nomoto/analysis/tune.hpp).
#include "nomoto/analysis/tune.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "nomoto/core/format.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace nomoto {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The law's options the refinement moves, per law.
std::vector<std::string> tuned_options(const std::string& law) {
  if (law == "pid") return {"kp", "kd", "ki"};
  if (law == "deadband") return {"gain", "band", "lowpass"};
  throw std::invalid_argument("tune: --law must be pid or deadband (a relay has no gains to tune), not '" + law + "'");
}

/// A PID placed on the first-order model: natural frequency wn, damping
/// zeta, the integral's corner c wn (kd is 0 where the ship's own damping
/// is more than zeta asks).
void place_pid(const FirstOrder& f, double wn, double zeta, double c, LawSpec* s) {
  s->values["kp"] = f.T * wn * wn / f.K;
  s->values["kd"] = std::max((2 * zeta * wn * f.T - 1) / f.K, 0.0);
  s->values["ki"] = s->values["kp"] * wn * c;
}

/// The search's coordinates: for a PID the logarithms of (wn, zeta, c),
/// which move the three gains together as the closed form does (a slower
/// loop lowers kp, kd and ki at once); for a dead band the logarithms of
/// its gain, band and low-pass.
struct Coordinates {
  std::string law;
  FirstOrder f;
  std::vector<double> start;
  LawSpec base;
  LawSpec at(const std::vector<double>& x) const {
    LawSpec s = base;
    if (law == "pid") {
      place_pid(f, std::exp(x[0]), std::exp(x[1]), std::exp(x[2]), &s);
    } else {
      const auto names = tuned_options(law);
      for (size_t i = 0; i < names.size(); ++i) s.values[names[i]] = std::exp(x[i]);
    }
    return s;
  }
};

/// Nelder-Mead on f from x0 with steps of `step` along each axis, at most
/// `budget` evaluations of f (the caller keeps the best it saw).
void nelder_mead(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0, double step,
                 int budget) {
  const size_t n = x0.size();
  std::vector<std::vector<double>> p(n + 1, x0);
  std::vector<double> fp(n + 1);
  int used = 0;
  auto eval = [&](const std::vector<double>& x) {
    ++used;
    return f(x);
  };
  for (size_t i = 0; i < n; ++i) p[i + 1][i] += step;
  for (size_t i = 0; i <= n && used < budget; ++i) fp[i] = eval(p[i]);
  while (used < budget) {
    std::vector<size_t> order(n + 1);
    for (size_t i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return fp[a] < fp[b]; });
    const size_t best = order[0], worst = order[n], second = order[n - 1];
    double size = 0;
    for (size_t i = 0; i <= n; ++i)
      for (size_t k = 0; k < n; ++k) size = std::max(size, std::abs(p[i][k] - p[best][k]));
    if (size < 0.01) return;  // (gains within 1 %)
    std::vector<double> c(n, 0.0);
    for (size_t i = 0; i <= n; ++i)
      if (i != worst)
        for (size_t k = 0; k < n; ++k) c[k] += p[i][k] / n;
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (size_t k = 0; k < n; ++k) x[k] = c[k] + t * (p[worst][k] - c[k]);
      return x;
    };
    const auto xr = along(-1.0);
    const double fr = eval(xr);
    if (fr < fp[best] && used < budget) {
      const auto xe = along(-2.0);
      const double fe = eval(xe);
      if (fe < fr) p[worst] = xe, fp[worst] = fe;
      else p[worst] = xr, fp[worst] = fr;
    } else if (fr < fp[second]) {
      p[worst] = xr, fp[worst] = fr;
    } else if (used < budget) {
      const auto xc = along(fr < fp[worst] ? -0.5 : 0.5);
      const double fc = eval(xc);
      if (fc < std::min(fr, fp[worst])) {
        p[worst] = xc, fp[worst] = fc;
      } else {  // shrink towards the best
        for (size_t i = 0; i <= n && used < budget; ++i) {
          if (i == best) continue;
          for (size_t k = 0; k < n; ++k) p[i][k] = p[best][k] + 0.5 * (p[i][k] - p[best][k]);
          fp[i] = eval(p[i]);
        }
      }
    }
  }
}

/// Sets e.feasible, e.violated and e.violation from the constraints (the
/// time limit `limit_s`, 0 or inf: none).
void judge(TuneEvaluation& e, const TuneOptions& o, double limit_s) {
  e.violated.clear();
  e.feasible = false;
  e.violation = 0;
  if (!std::isfinite(e.cost)) {
    e.violated = e.diverged;
    return;
  }
  std::vector<std::string> v;
  if (e.keep.rate_limited_frac > o.max_rate_frac)
    v.push_back("at the gear's rate " + fmt(100 * e.keep.rate_limited_frac, 3) + " % of the time (at most " +
                fmt(100 * o.max_rate_frac, 3) + " %)");
  if (e.overshoot_deg > o.max_overshoot_deg)
    v.push_back("overshoot " + fmt(e.overshoot_deg, 3) + " deg (at most " + fmt(o.max_overshoot_deg, 3) + ")");
  if (limit_s > 0 && !(e.change_time_s <= limit_s))
    v.push_back("course change " + fmt(e.change_time_s, 4) + " s (at most " + fmt(limit_s, 4) + ")");
  for (const auto& s : v) e.violated += (e.violated.empty() ? "" : "; ") + s;
  e.feasible = v.empty();
  e.violation = std::max(0.0, e.keep.rate_limited_frac - o.max_rate_frac) / std::max(o.max_rate_frac, 1e-3) +
                std::max(0.0, e.overshoot_deg - o.max_overshoot_deg) / std::max(o.max_overshoot_deg, 0.1);
  if (limit_s > 0 && std::isfinite(limit_s))
    e.violation += std::isfinite(e.change_time_s) ? std::max(0.0, e.change_time_s / limit_s - 1) : 10.0;
}

/// A run long enough for the course change to settle.
double change_duration(const FirstOrder& f) { return std::clamp(6.0 * std::abs(f.T), 600.0, 3600.0); }

}  // namespace

FirstOrder first_order_of(const Ship& ship) {
  const NonlinearLoop l = loop_of_ship(ship, 0.1);
  FirstOrder f;
  f.K = l.ship.K;
  f.T = equivalent_first_order_T(l.ship);
  return f;
}

LawSpec closed_form_design(const Ship& ship, const TuneOptions& o, std::string* why, double* wn_out, double* c_out) {
  tuned_options(o.law);  // (the law is one we tune)
  const FirstOrder f = first_order_of(ship);
  if (!(std::isfinite(f.K) && std::isfinite(f.T) && f.K != 0 && f.T != 0))
    throw std::invalid_argument("tune: the ship's model has no finite K and T for the closed-form design");
  const GearParams gear = effective_gear(ship);
  const double w_ship = 1.0 / std::abs(f.T);
  const double w_gear = deg_to_rad(gear.rate_degps) / deg_to_rad(10.0);
  const double w_wave = ship.sea.wave_rms_deg > 0 ? ship.sea.wave_omega_radps : kInf;
  const double w_tick = M_PI / o.dt;
  // the hull's own rate U/L: a loop faster than the ship runs its length
  // asks for turns the hull does not make (and a gear that is fast on paper
  // would otherwise set it)
  const double w_hull = ship.speed_mps > 0 && ship.length_m > 0 ? ship.speed_mps / ship.length_m : kInf;
  double wn = std::min({std::sqrt(w_ship * w_gear), w_gear / 3, w_hull, w_wave / 4, w_tick / 5});
  const bool unstable = f.T < 0;
  if (unstable) wn = std::max(wn, 3 * w_ship);
  LawSpec s;
  s.law = o.law;
  std::string note = "first-order K " + fmt(f.K, 4) + " 1/s, T " + fmt(f.T, 4) + " s" +
                     (unstable ? " (course-unstable: Norrbin's linear part)" : "") + "; bandwidth wn " + fmt(wn, 3) +
                     " rad/s (ship 1/|T| " + fmt(w_ship, 3) + ", gear at 10 deg " + fmt(w_gear, 3) + ", hull U/L " +
                     (std::isfinite(w_hull) ? fmt(w_hull, 3) : std::string("unknown")) + ", waves " +
                     (std::isfinite(w_wave) ? fmt(w_wave, 3) : std::string("none")) + ", tick " + fmt(w_tick, 3) + ")";
  if (o.law == "pid") {
    // the integral's corner: a tenth of wn, halved while the course change
    // overshoots more than allowed (its integral winds up in the turn)
    double c = 0.1;
    for (int halvings = 0;; ++halvings, c /= 2) {
      place_pid(f, wn, o.zeta, c, &s);
      double over = NAN, time = NAN;
      try {
        course_change(ship, s, o.change_deg, o.dt, change_duration(f), &over, &time);
      } catch (const std::exception&) {
        break;  // (the runs will say why)
      }
      if (over <= o.max_overshoot_deg || halvings == 8) break;
    }
    note += ", damping " + fmt(o.zeta, 3) + ": kp = T wn^2 / K, kd = (2 zeta wn T - 1) / K, ki = kp wn c with c = 1/" +
            fmt(1 / c, 4) + (c < 0.1 ? " (1/10 halved until the " + fmt(o.change_deg, 3) + " deg course change overshoots <= " +
                                           fmt(o.max_overshoot_deg, 3) + " deg)" : "");
    if (c_out) *c_out = c;
  } else {
    const double zeta = 0.5;
    s.values["gain"] = 1.0 / (4 * zeta * zeta * f.T * f.K);
    s.values["band"] = 0.5;
    s.values["lowpass"] = std::isfinite(w_wave) ? 2 * M_PI / w_wave / 3 : 2.0;
    note += ": gain = 1 / (4 zeta^2 T K) for zeta 0.5, band 0.5 deg, low-pass a third of the waves' period";
    // T psi'' + psi' + K g psi = 0 has the damping 1/T: negative when T < 0,
    // whatever the gain
    if (unstable || !(s.values["gain"] > 0))
      throw std::invalid_argument("tune: a dead band cannot hold a course-unstable ship (no derivative: the loop's "
                                  "damping is the ship's 1/T < 0): use --law pid");
  }
  s.make();  // (valid)
  if (why) *why = note;
  if (wn_out) *wn_out = wn;
  return s;
}

void course_change(const Ship& ship, const LawSpec& law, double change_deg, double dt, double duration_s,
                   double* overshoot_deg, double* change_time_s) {
  Ship calm = ship;
  calm.sea = SeaState{};
  LoopOptions o;
  o.dt = dt;
  o.duration_s = duration_s;
  o.heading0_deg = 0;
  o.setpoint_deg = change_deg;
  auto l = law.make();
  const LoopResult r = run_law(calm, *l, o);
  const auto& t = r.series.t_s;
  const auto& h = r.true_heading_deg;
  double over = 0;
  size_t last_out = h.size();  // the last tick outside 1 deg of the new course
  for (size_t i = 0; i < h.size(); ++i) {
    over = std::max(over, (h[i] - change_deg) * (change_deg > 0 ? 1 : -1));
    if (std::abs(h[i] - change_deg) > 1.0) last_out = i;
  }
  *overshoot_deg = over;
  *change_time_s = last_out == h.size() ? 0.0 : (last_out + 1 < h.size() ? t[last_out + 1] : kInf);
}

TuneEvaluation evaluate_law(const Ship& ship, const LawSpec& law, const TuneOptions& o, double limit_s) {
  TuneEvaluation e;
  e.law = law;
  std::vector<KeepMetrics> runs(o.seeds);
  std::vector<std::string> errors(o.seeds);
  LoopOptions lo;
  lo.dt = o.dt;
  lo.duration_s = o.duration_s;
  parallel_for(runs.size(), [&](size_t i) {
    try {
      Ship s = ship;
      s.sea.seed = o.seed + i;
      auto l = law.make();
      runs[i] = keep_run(s, *l, lo, o.skip_s);  // (the course kept: 0, the initial heading)
    } catch (const std::exception& ex) {
      errors[i] = ex.what();
    }
  });
  for (const auto& err : errors)
    if (!err.empty()) {
      e.diverged = "the loop diverges in the seaway (" + err + ")";
      e.cost = kInf;
      judge(e, o, limit_s);
      return e;
    }
  e.keep = mean_metrics(runs);
  e.cost = 0;
  for (const auto& m : runs) e.cost += (m.rms_heading_deg * m.rms_heading_deg + o.lambda * m.rms_rudder_deg * m.rms_rudder_deg) / runs.size();
  try {
    course_change(ship, law, o.change_deg, o.dt, change_duration(first_order_of(ship)), &e.overshoot_deg, &e.change_time_s);
  } catch (const std::exception& ex) {
    e.diverged = "the course change diverges (" + std::string(ex.what()) + ")";
    e.cost = kInf;
    judge(e, o, limit_s);
    return e;
  }
  judge(e, o, limit_s);
  return e;
}

LinearMargins linear_margins(const NonlinearLoop& loop) {
  const auto [lo, hi] = frequency_range(loop);
  constexpr int kN = 4000;
  std::vector<double> w(kN), mag(kN), ph(kN);
  for (int i = 0; i < kN; ++i) {
    w[i] = lo * std::pow(hi / lo, i / (kN - 1.0));
    const auto L = loop_linear_part(loop, w[i]);
    mag[i] = std::abs(L);
    double a = std::arg(L);
    if (i == 0) {
      if (a > 0) a -= 2 * M_PI;  // (a loop with integrators starts at or below -90 deg)
    } else {
      while (a - ph[i - 1] > M_PI) a -= 2 * M_PI;
      while (a - ph[i - 1] < -M_PI) a += 2 * M_PI;
    }
    ph[i] = a;
  }
  LinearMargins m;
  int cross = -1;
  for (int i = 1; i < kN; ++i)
    if ((mag[i - 1] - 1) * (mag[i] - 1) <= 0 && mag[i - 1] != mag[i]) cross = i;
  if (cross < 0) return m;
  const double f = (1 - mag[cross - 1]) / (mag[cross] - mag[cross - 1]);
  m.crossover_radps = w[cross - 1] + f * (w[cross] - w[cross - 1]);
  m.phase_margin_deg = rad_to_deg(ph[cross - 1] + f * (ph[cross] - ph[cross - 1])) + 180.0;
  m.gain_margin_db = kInf;
  for (int i = cross; i < kN; ++i) {
    const double a = ph[i - 1] + M_PI, b = ph[i] + M_PI;
    if (a * b <= 0 && a != b) {
      const double g = a / (a - b);
      m.phase_crossover_radps = w[i - 1] + g * (w[i] - w[i - 1]);
      m.gain_margin_db = -20 * std::log10(mag[i - 1] + g * (mag[i] - mag[i - 1]));
      break;
    }
  }
  return m;
}

bool TuneResult::limit_cycle() const {
  for (const auto& c : cycles)
    if (c.stable) return true;
  return std::isfinite(simulated.period_s);
}

TuneResult tune_autopilot(const Ship& ship, const TuneOptions& o) {
  if (!(o.lambda >= 0)) throw std::invalid_argument("tune: lambda must be >= 0");
  if (!(o.seeds >= 1)) throw std::invalid_argument("tune: the refinement needs at least one seed");
  if (!(o.skip_s >= 0 && o.skip_s < o.duration_s))
    throw std::invalid_argument("tune: the settling time must be below the runs' duration");
  if (!(o.max_rate_frac >= 0 && o.max_rate_frac <= 1)) throw std::invalid_argument("tune: the rate share must be in [0, 1]");
  TuneResult r;
  r.indices = first_order_of(ship);
  double wn = NAN, c = 0.1;
  const LawSpec cf = closed_form_design(ship, o, &r.design_note, &wn, &c);
  r.closed_form = evaluate_law(ship, cf, o, 0.0);
  r.change_time_limit_s = o.max_change_time_s > 0 ? o.max_change_time_s : 1.25 * r.closed_form.change_time_s;
  if (!std::isfinite(r.change_time_limit_s))
    r.notes.push_back("the closed-form design never settles within 1 deg of the course change: no time limit");
  judge(r.closed_form, o, r.change_time_limit_s);
  r.evaluations = 1;
  r.tuned = r.closed_form;
  Coordinates xy{o.law, r.indices, {}, cf};
  if (o.law == "pid") xy.start = {std::log(wn), std::log(o.zeta), std::log(c)};
  else
    for (const auto& n : tuned_options(o.law)) xy.start.push_back(std::log(std::max(cf.get(n), 1e-6)));
  // Penalised: a violation costs in proportion to the closed form's J, so
  // the search walks back to the feasible set; the answer is the best
  // feasible candidate seen.
  const double scale = std::isfinite(r.closed_form.cost) && r.closed_form.cost > 0 ? r.closed_form.cost : 1.0;
  std::vector<double> best_x = xy.start;
  auto objective = [&](const std::vector<double>& x) {
    TuneEvaluation e = evaluate_law(ship, xy.at(x), o, r.change_time_limit_s);
    ++r.evaluations;
    const bool better = e.feasible ? (!r.tuned.feasible || e.cost < r.tuned.cost) : (!r.tuned.feasible && e.cost < r.tuned.cost);
    if (better) r.tuned = e, best_x = x;
    if (!std::isfinite(e.cost) || !std::isfinite(e.overshoot_deg)) return kInf;
    return e.cost + 10 * scale * e.violation + (e.violation > 0 ? scale : 0.0);
  };
  // two rounds: from the closed form with wide steps, then again from the
  // best found with narrower ones (Nelder-Mead's simplex collapses early on
  // a penalised surface; a restart recovers it)
  const int first = o.max_evaluations * 3 / 5;
  if (first > 0) nelder_mead(objective, xy.start, 0.7, first);
  if (o.max_evaluations - first > 0) nelder_mead(objective, best_x, 0.25, o.max_evaluations - first);

  // the checks, in calm water with the ship file's gear (backlash included)
  Ship calm = ship;
  calm.sea = SeaState{};
  double p = 0;
  auto law = r.tuned.law.make();
  const NonlinearLoop loop = with_law(loop_of_ship(calm, o.dt, &p), *law);
  r.cycles = predict_cycles(loop);
  r.margins = linear_margins(loop);
  const SimulationPlan plan = simulation_plan(r.cycles);
  r.simulated_from_deg = plan.offset_deg;
  r.simulated = simulate_oscillation(calm, *law, o.dt, plan.offset_deg, plan.duration_s);
  if (p != 0) r.notes.push_back("the describing function and the margins use the ship's linear model (its cubic yaw term is left out); the runs keep it");
  if (r.indices.T < 0)
    r.notes.push_back("the open loop is unstable (a course-unstable ship): the margins are read on a loop the pilot "
                      "must stabilise; the runs show that it does");
  return r;
}

}  // namespace nomoto
