// The IMO manoeuvring criteria of a yaw model (nomoto/analysis/imo.hpp).
#include "nomoto/analysis/imo.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "nomoto/core/format.hpp"
#include "nomoto/core/parallel.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/pilot/programme.hpp"
#include "nomoto/sim/closed_loop.hpp"

namespace nomoto {

double imo_first_overshoot_limit_deg(double lv) {
  if (lv < 10) return 10.0;
  if (lv >= 30) return 20.0;
  return 5.0 + 0.5 * lv;
}

double imo_second_overshoot_limit_deg(double lv) {
  if (lv < 10) return 25.0;
  if (lv >= 30) return 40.0;
  return 17.5 + 0.75 * lv;
}

namespace {

enum Key { kZz10First, kZz10Second, kZz20First, kInitialTurning, kAdvance, kTactical, kStopping, kCount };

/// One ship's values of every criterion (NaN: not assessable, with why).
struct Values {
  double v[kCount];
  std::string why[kCount];
  Values() {
    for (double& x : v) x = NAN;
  }
};

/// A first run's length: 15 L/V and 300 s at least (a zigzag's first two
/// overshoots, a quarter of the turning circle); doubled, up to kLonger
/// times (16 times as long), where the manoeuvre has not done what is
/// measured.
double first_duration(const Ship& s) { return std::max(300.0, 15.0 * s.length_m / s.speed_mps); }
constexpr int kLonger = 4;

/// The 10/10 (or 20/20) zigzag to starboard first: its overshoots [deg].
/// A heading that runs away (more than 90 deg from the course: the law
/// wraps its error at 180 deg, which would look like reversals) is a ship
/// that does not answer the rudder.
void zigzag(const Ship& s, double delta_deg, int first, int second, Values* out, ImoManoeuvre* m) {
  Hysteresis law(delta_deg * kRad, delta_deg * kRad);
  LoopOptions o;
  o.duration_s = first_duration(s);
  try {
    for (int longer = 0;; ++longer, o.duration_s *= 2) {
      law.reset();
      LoopResult run = run_law(s, law, o);
      run.series.heading_deg = run.true_heading_deg;  // (the ship's heading, not a sensor's)
      for (double h : run.true_heading_deg)
        if (std::abs(h - run.true_heading_deg.front()) > 90) throw std::invalid_argument("runs away");
      ZigzagResult z;
      try {
        z = analyse_zigzag(run.series);
      } catch (const std::invalid_argument&) {
        if (longer < kLonger) continue;  // (not two reversals yet)
        throw;
      }
      if (z.overshoots_deg.size() < 2 && longer < kLonger) continue;
      if (z.overshoots_deg.empty()) throw std::invalid_argument("no overshoot");
      if (m) {
        m->name = fmt(delta_deg, 3) + "/" + fmt(delta_deg, 3) + " zigzag";
        m->t_s = run.series.t_s, m->heading_deg = run.true_heading_deg, m->rudder_deg = run.series.rudder_deg;
      }
      out->v[first] = z.overshoots_deg[0];
      if (second >= 0) {
        if (z.overshoots_deg.size() >= 2) out->v[second] = z.overshoots_deg[1];
        else out->why[second] = "the zigzag has no second overshoot within " + fmt(o.duration_s, 4) + " s";
      }
      return;
    }
  } catch (const std::exception&) {
    const std::string why = "the ship does not answer " + fmt(delta_deg, 3) + " deg of rudder: the " +
                            fmt(delta_deg, 3) + "/" + fmt(delta_deg, 3) +
                            " zigzag does not reverse (a course-unstable ship whose spiral loop is wider than "
                            "the rudder), so it cannot be checked";
    out->why[first] = why;
    if (second >= 0) out->why[second] = why;
  }
}

/// The track of a rudder step to starboard at the approach speed: the
/// distance run when the heading has changed 10 deg, and (`circle`) the
/// advance at 90 deg and the transfer at 180 deg.
struct Track {
  double run_at_10 = NAN, advance = NAN, transfer_180 = NAN;
};

Track turn(const Ship& s, double rudder_deg, bool circle, ImoManoeuvre* m) {
  const double rate = std::max(effective_gear(s).rate_degps, 1e-6);
  StepProgramme p(rudder_deg * kRad, rudder_deg / rate);
  LoopOptions o;
  o.duration_s = first_duration(s);
  LoopResult run = run_programme(s, p, o);
  const double goal = circle ? 180 : 10;
  for (int longer = 0; longer < kLonger && !(std::abs(run.true_heading_deg.back() - run.true_heading_deg.front()) >= goal);
       ++longer) {
    o.duration_s *= 2;
    run = run_programme(s, p, o);
  }
  run.series.heading_deg = run.true_heading_deg;  // (the ship's heading, not a sensor's)
  const TimeSeries& ts = run.series;
  Track tr;
  const double U = s.speed_mps;
  const double psi0 = ts.heading_deg.front();
  double x = 0, y = 0;
  if (m) {
    m->name = fmt(rudder_deg, 3) + " deg turn";
    m->t_s = ts.t_s, m->heading_deg = ts.heading_deg, m->rudder_deg = ts.rudder_deg;
    m->x_m = {0.0}, m->y_m = {0.0};
  }
  for (size_t i = 0; i + 1 < ts.t_s.size(); ++i) {
    const double dt = ts.t_s[i + 1] - ts.t_s[i];
    const double d0 = ts.heading_deg[i] - psi0, d1 = ts.heading_deg[i + 1] - psi0;  // turned [deg]
    const double x1 = x + 0.5 * dt * U * (std::cos(d0 * kRad) + std::cos(d1 * kRad));
    const double y1 = y + 0.5 * dt * U * (std::sin(d0 * kRad) + std::sin(d1 * kRad));
    auto at = [&](double deg) { return (deg - d0) / (d1 - d0); };  // where between the samples
    if (!std::isfinite(tr.run_at_10) && d0 < 10 && d1 >= 10) tr.run_at_10 = U * (ts.t_s[i] + at(10) * dt);
    if (circle && !std::isfinite(tr.advance) && d0 < 90 && d1 >= 90) tr.advance = x + at(90) * (x1 - x);
    if (circle && !std::isfinite(tr.transfer_180) && d0 < 180 && d1 >= 180) {
      tr.transfer_180 = y + at(180) * (y1 - y);
      if (!m) break;  // (a plot goes on to the run's end)
    }
    x = x1, y = y1;
    if (m) m->x_m.push_back(x), m->y_m.push_back(y);
  }
  return tr;
}

/// `shown` (may be null): the manoeuvres as simulated, for plots.
Values values_of(const Ship& s, double turn_rudder_deg, const bool (&want)[kCount],
                 std::vector<ImoManoeuvre>* shown = nullptr) {
  Values out;
  ImoManoeuvre m[4];
  auto keep = [&](int i) { return shown ? &m[i] : nullptr; };
  for (int k = 0; k < kCount; ++k)
    if (!want[k]) out.why[k] = "not asked for";
  if (want[kZz10First] || want[kZz10Second]) zigzag(s, 10, kZz10First, kZz10Second, &out, keep(0));
  if (want[kZz20First]) zigzag(s, 20, kZz20First, -1, &out, keep(1));
  const double L = s.length_m;
  if (want[kInitialTurning]) try {
    const Track t10 = turn(s, 10, false, keep(2));
    out.v[kInitialTurning] = t10.run_at_10 / L;
    if (!std::isfinite(t10.run_at_10))
      out.why[kInitialTurning] = "the heading does not change 10 deg after 10 deg rudder";
  } catch (const std::exception& e) {
    out.why[kInitialTurning] = std::string("the 10 deg turn cannot be simulated: ") + e.what();
  }
  if (want[kAdvance] || want[kTactical]) try {
    const Track tc = turn(s, turn_rudder_deg, true, keep(3));
    out.v[kAdvance] = tc.advance / L;
    out.v[kTactical] = tc.transfer_180 / L;
    if (!std::isfinite(tc.advance)) out.why[kAdvance] = "the heading does not change 90 deg";
    if (!std::isfinite(tc.transfer_180)) out.why[kTactical] = "the heading does not change 180 deg";
  } catch (const std::exception& e) {
    out.why[kAdvance] = out.why[kTactical] = std::string("the turning circle cannot be simulated: ") + e.what();
  }
  if (want[kStopping]) out.why[kStopping] = "not from a yaw model: the stopping track reach needs the surge equation (thrust, "
                       "resistance, the engine's astern order), which a Nomoto model does not have";
  if (shown)
    for (auto& x : m)
      if (!x.name.empty()) shown->push_back(std::move(x));
  return out;
}

/// The values on `options.draws` seeded draws of the parameters, theta ~
/// N(theta_hat, C), C's square root from its eigen-decomposition (positive
/// semi-definite; a held parameter's zero row stays at its value). Empty
/// without a covariance.
std::vector<Values> draw_values(const Ship& s, const ImoOptions& options, double turn_rudder_deg,
                                const bool (&want)[kCount]) {
  std::vector<Values> drawn;
  const size_t np = s.params.size();
  if (options.covariance.empty() || options.draws <= 0) return drawn;
  Eigen::MatrixXd C(static_cast<Eigen::Index>(np), static_cast<Eigen::Index>(np));
  for (size_t a = 0; a < np; ++a)
    for (size_t b = 0; b < np; ++b) C(a, b) = 0.5 * (options.covariance[a * np + b] + options.covariance[b * np + a]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  const Eigen::MatrixXd S = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937 gen(options.seed);
  std::normal_distribution<double> n01;
  std::vector<Ship> ships(static_cast<size_t>(options.draws), s);
  for (auto& d : ships) {
    Eigen::VectorXd z(static_cast<Eigen::Index>(np));
    for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = n01(gen);  // (drawn in order: the same on every machine)
    const Eigen::VectorXd dp = S * z;
    for (size_t i = 0; i < np; ++i) d.params[i] += dp(static_cast<Eigen::Index>(i));
  }
  drawn.resize(ships.size());
  parallel_for(ships.size(), [&](size_t k) {
    try {
      drawn[k] = values_of(ships[k], turn_rudder_deg, want);
    } catch (const std::exception&) {
      // (a draw the model cannot be built from: every value not assessable)
    }
  });
  return drawn;
}

}  // namespace

namespace {

/// The manoeuvre a criterion is read from (ImoManoeuvre::name).
std::string manoeuvre_of(const std::string& key, double turn_rudder_deg) {
  if (key.rfind("zigzag_10_10", 0) == 0) return "10/10 zigzag";
  if (key.rfind("zigzag_20_20", 0) == 0) return "20/20 zigzag";
  if (key == "initial_turning_distance_L") return "10 deg turn";
  if (key == "advance_L" || key == "tactical_diameter_L") return fmt(turn_rudder_deg, 3) + " deg turn";
  return {};
}

/// Each criterion's warnings: the model's own error, and its manoeuvre
/// beyond the campaign's envelope (10 % and 0.5 deg, 0.02 deg/s of slack).
void add_warnings(const ImoOptions& o, ImoResult* R) {
  for (auto& c : R->criteria) {
    if (!c.assessable) continue;
    if (!o.model_warning.empty()) c.warnings.push_back(o.model_warning);
    const std::string name = manoeuvre_of(c.key, R->turn_rudder_deg);
    for (const auto& m : R->manoeuvres) {
      if (m.name != name || m.t_s.size() < 3) continue;
      double dmax = 0, rmax = 0;
      for (size_t i = 0; i < m.t_s.size(); ++i) {
        dmax = std::max(dmax, std::abs(m.rudder_deg[i]));
        if (i > 0) rmax = std::max(rmax, std::abs((m.heading_deg[i] - m.heading_deg[i - 1]) / (m.t_s[i] - m.t_s[i - 1])));
      }
      std::string beyond;
      if (std::isfinite(o.campaign_max_rudder_deg) && dmax > 1.1 * o.campaign_max_rudder_deg + 0.5)
        beyond = fmt(dmax, 3) + " deg of rudder against the campaign's largest " + fmt(o.campaign_max_rudder_deg, 3) +
                 " deg";
      if (std::isfinite(o.campaign_max_yaw_rate_degps) && rmax > 1.1 * o.campaign_max_yaw_rate_degps + 0.02)
        beyond += (beyond.empty() ? "" : ", and ") + fmt(rmax, 3) + " deg/s of yaw rate against its largest " +
                  fmt(o.campaign_max_yaw_rate_degps, 3) + " deg/s";
      if (!beyond.empty())
        c.warnings.push_back("an extrapolation: the " + name + " reaches " + beyond +
                             "; the model was not identified there");
    }
  }
}

}  // namespace

ImoResult imo_criteria(const Ship& ship, const ImoOptions& options) {
  if (!(options.length_m > 0) || !(options.speed_mps > 0))
    throw std::invalid_argument("the IMO criteria need the ship's length and approach speed (give --length and --speed, "
                                "or a ship file with length_m and speed_mps)");
  Ship s = ship;
  s.length_m = options.length_m;
  s.speed_mps = options.speed_mps;
  s.sea = SeaState{};  // (calm water: the standard manoeuvres)
  const size_t np = s.params.size();
  if (!options.covariance.empty() && options.covariance.size() != np * np)
    throw std::invalid_argument("covariance is " + std::to_string(options.covariance.size()) + " numbers; the model has " +
                                std::to_string(np) + " parameters (" + std::to_string(np * np) + " wanted)");
  ImoResult R;
  R.L_over_V_s = s.length_m / s.speed_mps;
  R.turn_rudder_deg = std::min(options.turn_rudder_deg, effective_gear(s).max_deg);
  R.speed_note = "the track at the approach speed " + fmt(s.speed_mps, 4) +
                 " m/s throughout (a yaw model has no speed loss in the turn and no drift angle)";
  const double lv = R.L_over_V_s;
  struct Def {
    const char* key;
    const char* name;
    const char* unit;
    double limit;
  };
  const Def defs[kCount] = {
      {"zigzag_10_10_first_overshoot_deg", "10/10 zigzag, first overshoot", "deg", imo_first_overshoot_limit_deg(lv)},
      {"zigzag_10_10_second_overshoot_deg", "10/10 zigzag, second overshoot", "deg", imo_second_overshoot_limit_deg(lv)},
      {"zigzag_20_20_first_overshoot_deg", "20/20 zigzag, first overshoot", "deg", 25.0},
      {"initial_turning_distance_L", "initial turning: distance run to 10 deg of heading after 10 deg rudder", "L", 2.5},
      {"advance_L", "turning circle: advance", "L", 4.5},
      {"tactical_diameter_L", "turning circle: tactical diameter", "L", 5.0},
      {"stopping_track_reach_L", "stopping: track reach", "L", 15.0}};
  bool want[kCount];
  for (int k = 0; k < kCount; ++k)
    want[k] = options.only.empty() ||
              std::find(options.only.begin(), options.only.end(), std::string(defs[k].key)) != options.only.end();
  for (const auto& key : options.only) {
    bool known = false;
    for (const auto& d : defs) known = known || key == d.key;
    if (!known) throw std::invalid_argument("unknown IMO criterion '" + key + "'");
  }
  const Values est = values_of(s, R.turn_rudder_deg, want, &R.manoeuvres);

  const std::vector<Values> drawn = draw_values(s, options, R.turn_rudder_deg, want);
  R.draws = drawn.empty() ? 0 : options.draws;
  for (int k = 0; k < kCount; ++k) {
    ImoCriterion c;
    c.key = defs[k].key;
    c.name = defs[k].name;
    c.unit = defs[k].unit;
    c.limit = defs[k].limit;
    c.value = est.v[k];
    c.assessable = std::isfinite(c.value);
    if (!c.assessable) c.reason = est.why[k].empty() ? "not assessable" : est.why[k];
    else if (k == kAdvance || k == kTactical) c.reason = "an estimate: " + R.speed_note;
    c.pass = c.assessable && c.value <= c.limit;
    if (c.assessable && !drawn.empty()) {
      std::vector<double> v;
      int passed = 0;
      for (const auto& d : drawn)  // (a draw whose manoeuvre cannot be assessed fails it)
        if (std::isfinite(d.v[k])) v.push_back(d.v[k]), passed += d.v[k] <= c.limit ? 1 : 0;
      c.draws_used = static_cast<int>(v.size());
      if (!v.empty()) {
        c.ci_lo = quantile(v, 0.025);
        c.ci_hi = quantile(v, 0.975);
      }
      c.p_pass = static_cast<double>(passed) / static_cast<double>(drawn.size());
    }
    R.criteria.push_back(c);
  }
  add_warnings(options, &R);
  return R;
}

}  // namespace nomoto
