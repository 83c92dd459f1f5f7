#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include "nomoto/core/parallel.hpp"

#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/ident/least_squares.hpp"
#include "linear_fit.hpp"
#include "sparse_rows.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/sim/integrator.hpp"

namespace nomoto {
namespace {
using ident_detail::SparseRows;

/// Local polynomial (Savitzky-Golay) value and slope over +-w samples: least
/// squares in the time offsets from sample i (well conditioned over +-1 s),
/// by the normal equations of the (order + 1) coefficients.
void local_fit(const std::vector<double>& t, const std::vector<double>& x, int w, int order,
               std::vector<double>* value, std::vector<double>* slope) {
  const int n = static_cast<int>(x.size());
  value->assign(n, 0.0);
  slope->assign(n, 0.0);
  const int m = order + 1;
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - w), b = std::min(n - 1, i + w);
    double S[5] = {0, 0, 0, 0, 0}, Y[3] = {0, 0, 0};  // sums of dt^k and x dt^k
    for (int k = a; k <= b; ++k) {
      const double dt = t[k] - t[i];
      double p = 1.0;
      for (int j = 0; j <= 2 * order; ++j, p *= dt) {
        S[j] += p;
        if (j <= order) Y[j] += p * x[k];
      }
    }
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;  // no heap
    using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
    Small N(m, m);
    SmallVec rhs(m);
    for (int r = 0; r < m; ++r) {
      rhs(r) = Y[r];
      for (int c = 0; c < m; ++c) N(r, c) = S[r + c];
    }
    const SmallVec sol = N.ldlt().solve(rhs);
    (*value)[i] = sol(0);
    (*slope)[i] = order >= 1 ? sol(1) : 0.0;
  }
}

double noise_from_second_differences(const std::vector<double>& x) {
  if (x.size() < 5) return 0.0;
  std::vector<double> d;
  for (size_t i = 1; i + 1 < x.size(); ++i) d.push_back(x[i + 1] - 2 * x[i] + x[i - 1]);
  // robust: median absolute deviation
  for (double& v : d) v = std::abs(v);
  return 1.4826 * median(std::move(d)) / std::sqrt(6.0);
}

/// noise_from_second_differences, and where that is 0 because the signal is
/// quantised (most second differences exactly 0: a heading kept to three
/// significant digits), the RMS of the second differences below their 95th
/// percentile: the size of the quantisation noise rather than none. (The
/// fit keeps the MAD with its floor as the weight: a turn's coarse heading
/// resolution must not hand the criterion to the yaw rate.)
double quantisation_aware_noise(const std::vector<double>& x) {
  const double mad = noise_from_second_differences(x);
  if (mad > 0.0 || x.size() < 5) return mad;
  std::vector<double> a;
  for (size_t i = 1; i + 1 < x.size(); ++i) a.push_back(std::abs(x[i + 1] - 2 * x[i] + x[i - 1]));
  std::sort(a.begin(), a.end());
  const size_t keep = a.size() - a.size() / 20;
  double ss = 0;
  for (size_t i = 0; i < keep; ++i) ss += a[i] * a[i];
  return keep ? std::sqrt(ss / static_cast<double>(keep)) / std::sqrt(6.0) : 0.0;
}

struct Prepared {
  std::string name;
  std::vector<double> t, psi, r, delta, speed;  // rad, rad/s, rad, m/s
  std::vector<double> psi_s, r_s, rdot_s;       // smoothed measurements
  bool has_r = false, has_speed = false;
  double u0 = NAN;
  double h = NAN;  // the sampling interval when uniform (to 1e-9), else NaN
  double max_abs_delta = 0.0;  // of the input, after smoothing
  double sig_psi = 0, sig_r = 0;
};

Prepared prepare(const TimeSeries& ts, const Model& model, const FitOptions& o) {
  const std::string name = ts.source.empty() ? "series" : ts.source;
  if (ts.size() < 10) throw std::invalid_argument(name + ": fewer than 10 samples");
  const bool rate_limit = model.has_effect("rudder_rate_limit");
  const std::vector<double>* input = nullptr;
  if (rate_limit && ts.has_rudder_cmd() && !ts.rudder_cmd_complete()) {
    size_t i = 0;
    while (ts.rudder_cmd_deg[i] == ts.rudder_cmd_deg[i]) ++i;
    throw std::invalid_argument(name + ": rudder_cmd_deg is empty at " + std::to_string(ts.rudder_cmd_missing()) +
                                " rows (the first at t = " + std::to_string(ts.t_s[i]) +
                                " s): the recording lost those commands, and rudder_rate_limit needs every one");
  }
  if (rate_limit && ts.has_rudder_cmd()) input = &ts.rudder_cmd_deg;
  else if (ts.has_rudder()) input = &ts.rudder_deg;
  else if (ts.has_rudder_cmd()) input = &ts.rudder_cmd_deg;
  if (!input) throw std::invalid_argument(name + ": no rudder_deg or rudder_cmd_deg column to drive the model");
  if (model.needs_speed() && !ts.has_speed())
    throw std::invalid_argument(name + ": model " + model.spec() + " needs the speed_mps column");
  Prepared d;
  d.name = name;
  d.t = ts.t_s;
  const auto psi_deg = unwrap_deg(ts.heading_deg);
  for (size_t i = 0; i < ts.size(); ++i) {
    d.psi.push_back(psi_deg[i] * kRad);
    d.delta.push_back((*input)[i] * kRad);
  }
  d.has_r = ts.has_yaw_rate() && o.use_yaw_rate;
  if (ts.has_yaw_rate())
    for (double v : ts.yaw_rate_degps) d.r.push_back(v * kRad);
  d.has_speed = ts.has_speed();
  if (d.has_speed) {
    d.speed = ts.speed_mps;
    d.u0 = ts.approach_speed_mps();
  }
  const double dt = (d.t.back() - d.t.front()) / (d.t.size() - 1);
  d.h = dt;
  for (size_t i = 1; i < d.t.size(); ++i)
    if (std::abs(d.t[i] - d.t[i - 1] - dt) > 1e-9 * dt) d.h = NAN;
  const int w = std::max(2, static_cast<int>(std::lround(1.0 / dt)));  // +-1 s
  std::vector<double> slope;
  if (input == &ts.rudder_deg && noise_from_second_differences(d.delta) > 0.005 * kRad) {
    // A measured rudder carries sensor noise; its sample-to-sample jitter would
    // make the integrator step at every sample. A local quadratic over +-0.3 s
    // keeps the gear's ramps and removes the jitter (only where there is jitter).
    std::vector<double> smooth;
    local_fit(d.t, d.delta, std::max(1, static_cast<int>(std::lround(0.3 / dt))), 2, &smooth, &slope);
    d.delta = smooth;
  }
  if (o.known_disturbance && ts.disturbance_deg.size() == ts.size())  // after any smoothing of the measured rudder
    for (size_t i = 0; i < ts.size(); ++i) d.delta[i] += ts.disturbance_deg[i] * kRad;
  for (double v : d.delta) d.max_abs_delta = std::max(d.max_abs_delta, std::abs(v));
  local_fit(d.t, d.psi, w, 2, &d.psi_s, &slope);
  if (!d.r.empty()) {
    local_fit(d.t, d.r, w, 2, &d.r_s, &d.rdot_s);
  } else {
    d.r_s = slope;
    std::vector<double> tmp;
    local_fit(d.t, d.r_s, w, 2, &tmp, &d.rdot_s);
  }
  d.sig_psi = o.sigma_heading_deg > 0 ? o.sigma_heading_deg * kRad
                                      : std::max(noise_from_second_differences(d.psi), 0.01 * kRad);
  if (d.has_r)
    d.sig_r = o.sigma_yaw_rate_degps > 0 ? o.sigma_yaw_rate_degps * kRad
                                         : std::max(noise_from_second_differences(d.r), 0.002 * kRad);
  return d;
}

/// Norrbin's coordinates of a model with a cubic yaw term: the fit estimates
///   u = 1/T,  v = K/T,  w = p/T      (nomoto2: T1 in place of T)
/// in place of K, T, p, so that r' = v (delta + b) - u r - w r^3 passes
/// smoothly through the marginal ship u = 0 (T = +-infinity), where the
/// sign of the linear damping (Norrbin's n1 = sign u) is the data's: a
/// course-unstable ship is u < 0 with w < 0 (n3 > 0). K, T, p are reported.
struct Norrbin {
  int iK = -1, iT = -1, ip = -1;  // indices in the model's parameters; iK < 0: not used
  bool on() const { return iK >= 0; }
  /// u of at least 1e-12 1/s in size (T of at most 1e12 s): K, T, p stay finite.
  static double guard(double u) { return std::abs(u) < 1e-12 ? std::copysign(1e-12, u == 0.0 ? 1.0 : u) : u; }
  void to_internal(double* m) const {
    if (!on()) return;
    const double T = m[iT];
    m[iK] /= T, m[ip] /= T, m[iT] = 1.0 / T;
  }
  void to_model(double* m) const {
    if (!on()) return;
    const double u = guard(m[iT]);
    m[iK] /= u, m[ip] /= u, m[iT] = 1.0 / u;
  }
};

/// The ODE of one file for the fit: [psi, r, (z), (delta of the fitted gear)].
class FitOde final : public OdeSystem {
 public:
  FitOde(const Model& m, const Prepared& d, const ModelContext& ctx, size_t np_total)
      : m_(m), d_(d), ctx_(ctx), p_(np_total, 0.0) {
    second_ = m.second_order();
    gear_ = m.has_effect("rudder_rate_limit");
    if (gear_) rate_idx_ = *m.find_param("rudder_rate_limit.rate_degps");
    n_ = (second_ ? 3 : 2) + (gear_ ? 1 : 0);
    ig_ = second_ ? 3 : 2;
  }
  int n() const { return n_; }
  std::vector<double>& p() { return p_; }
  double input(double t) const { return interp(d_.t, d_.delta, t); }
  double speed(double t) const { return d_.has_speed ? interp(d_.t, d_.speed, t) : NAN; }
  /// The fit estimates K, T, p in Norrbin's coordinates (struct Norrbin).
  void set_norrbin(const Norrbin& n) { norrbin_ = n; }

  int rhs(double t, const double* y, double* ydot) override {
    const double* mp = model_params(p_.data());  // (converted once per call)
    m_.yaw_rhs(m_.coefficients(mp, Signals{speed(t), t}, ctx_), mp, gear_ ? y[ig_] : input(t), y, ydot);
    if (gear_) {
      const double R = p_[rate_idx_] * kRad;
      ydot[ig_] = smooth_rate_limited_rate(input(t), y[ig_], R);
    }
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(ydot[i])) return 1;
    return 0;
  }

  // ---- analytic derivatives: the Newton Jacobian and the sensitivity right-hand sides ----
  void set_analytic(bool on) { analytic_ = on && !m_.has_yaw_terms() && !m_.has_rudder_map(); }
  bool has_jacobian() const override { return analytic_; }
  bool has_sensitivity_rhs() const override { return analytic_; }

  int jacobian(double t, const double* y, double* J) override {
    const YawCoefficients c = m_.coefficients(model_params(p_.data()), Signals{speed(t), t}, ctx_);
    Partials P;
    partials(t, y, c, &P);
    std::copy(P.J, P.J + n_ * n_, J);
    return 0;
  }

  /// ySdot[i] = J yS[i] + df/dtheta[plist[i]]: df/dtheta by the chain rule
  /// through the yaw equation's coefficients (K, T1, T2, T3, p, bias) and the
  /// fitted gear's rate; an initial state's column has no df/dtheta.
  int sensitivity_rhs(double t, const double* y, int ns, const int* plist, const double* const* yS,
                      double* const* ySdot) override {
    const YawCoefficients c = m_.coefficients(model_params(p_.data()), Signals{speed(t), t}, ctx_);
    Partials P;
    partials(t, y, c, &P);
    const size_t np = m_.num_params();
    const double* dc = coefficient_jacobian(t);
    for (int i = 0; i < ns; ++i) {
      const size_t k = static_cast<size_t>(plist[i]);
      for (int a = 0; a < n_; ++a) {
        double v = 0.0;
        for (int b = 0; b < n_; ++b) v += P.J[a * n_ + b] * yS[i][b];
        if (k < np) {
          for (int q = 0; q < 6; ++q) v += P.C[a][q] * dc[q * np + k];
          if (gear_ && k == rate_idx_) v += P.R[a];
        }
        if (!std::isfinite(v)) return 1;
        ySdot[i][a] = v;
      }
    }
    return 0;
  }

  /// State at time t from heading psi, yaw rate r and its derivative rdot.
  /// The fitted gear's rudder starts where it holds the yaw rate r steady
  /// (K (delta + b) = r + p r^3), within the command's range: a record starts
  /// from a steady course or turn, not with the rudder already at a new order.
  /// (With a rudder map, nonlinear_rudder, that rudder is the linear one's: a
  /// start within c delta^3/6 of steady, which the fit's first seconds absorb.)
  void initial_state(double t, double psi, double r, double rdot, const double* params, double* y) const {
    const YawCoefficients c = m_.coefficients(model_params(params), Signals{speed(t), t}, ctx_);
    y[0] = psi;
    y[1] = r;
    double delta = input(t);
    if (gear_ && c.K != 0.0) {
      const double lim = std::max(std::abs(input(t)), d_.max_abs_delta);
      delta = std::clamp((r + c.p * r * r * r) / c.K - c.bias_rad, -lim, lim);
    }
    if (second_) y[2] = m_.z_of(c, model_params(params), delta, rdot);
    if (gear_) y[ig_] = delta;
  }

 private:
  /// The model's own parameters from the fit's (the same unless Norrbin's coordinates are used).
  const double* model_params(const double* p) const {
    if (!norrbin_.on()) return p;
    q_.assign(p, p + m_.num_params());
    norrbin_.to_model(q_.data());
    return q_.data();
  }
  /// df/dy (J, n x n row-major), df/dc (C: per state, K, T1, T2, T3, p,
  /// bias_rad) and df/d(rate_degps) of the fitted gear (R), in closed form.
  struct Partials {
    double J[16] = {};
    double C[4][6] = {};
    double R[4] = {};
  };
  void partials(double t, const double* y, const YawCoefficients& c, Partials* P) const {
    const int n = n_;
    const double d = (gear_ ? y[ig_] : input(t)) + c.bias_rad;
    const double r = y[1];
    const double L = r + c.p * r * r * r, Lr = 1.0 + 3.0 * c.p * r * r;
    P->J[0 * n + 1] = 1.0;  // psi' = r
    if (!second_) {  // r' = (K d - L) / T
      const double f1 = (c.K * d - L) / c.T1;
      P->J[1 * n + 1] = -Lr / c.T1;
      if (gear_) P->J[1 * n + ig_] = c.K / c.T1;
      P->C[1][0] = d / c.T1;
      P->C[1][1] = -f1 / c.T1;
      P->C[1][4] = -r * r * r / c.T1;
      P->C[1][5] = c.K / c.T1;
    } else {  // r' = z + g d,  z' = (K d - L - S r') / (T1 T2)
      const double t12 = c.T1 * c.T2, S = c.T1 + c.T2;
      const double g = c.K * c.T3 / t12;
      const double rdot = y[2] + g * d;
      const double f2 = (c.K * d - L - S * rdot) / t12;
      P->J[1 * n + 2] = 1.0;
      if (gear_) P->J[1 * n + ig_] = g;
      P->C[1][0] = c.T3 * d / t12;
      P->C[1][1] = -(rdot - y[2]) / c.T1;
      P->C[1][2] = -(rdot - y[2]) / c.T2;
      P->C[1][3] = c.K * d / t12;
      P->C[1][5] = g;
      P->J[2 * n + 1] = -Lr / t12;
      P->J[2 * n + 2] = -S / t12;
      if (gear_) P->J[2 * n + ig_] = (c.K - S * g) / t12;
      P->C[2][0] = (d - S * c.T3 * d / t12) / t12;
      P->C[2][1] = (-rdot - S * P->C[1][1]) / t12 - f2 / c.T1;
      P->C[2][2] = (-rdot - S * P->C[1][2]) / t12 - f2 / c.T2;
      P->C[2][3] = -S * c.K * d / (t12 * t12);
      P->C[2][4] = -r * r * r / t12;
      P->C[2][5] = (c.K - S * g) / t12;
    }
    if (gear_) {  // delta' = R tanh((cmd - delta) / (R tau))
      const double R = p_[rate_idx_] * kRad, tau = kSmoothGearTau;
      const double x = (input(t) - y[ig_]) / (R * tau);
      const double th = std::tanh(x), s2 = 1.0 - th * th;
      P->J[ig_ * n + ig_] = -s2 / tau;
      P->R[ig_] = (th - x * s2) * kRad;
    }
  }

  /// dc/dtheta (6 x num_params, row-major): the coefficient map's derivatives
  /// in the model's parameters by central differences (the map is algebraic,
  /// and linear in each parameter for every built-in effect: no truncation
  /// error), then Norrbin's coordinates by the chain rule in closed form.
  /// Kept while the parameters stay and the map does not depend on time.
  const double* coefficient_jacobian(double t) {
    const size_t np = m_.num_params();
    const bool timeless = !m_.needs_speed() && !m_.has_forcing();
    if (timeless && dc_valid_ && std::equal(p_.begin(), p_.begin() + np, dc_p_.begin())) return dc_.data();
    const double* m = model_params(p_.data());
    std::vector<double> mp(m, m + np), dm(6 * np);
    const Signals s{speed(t), t};
    auto put = [](const YawCoefficients& c, double* v) {
      v[0] = c.K, v[1] = c.T1, v[2] = c.T2, v[3] = c.T3, v[4] = c.p, v[5] = c.bias_rad;
    };
    for (size_t k = 0; k < np; ++k) {
      const double x = mp[k], h = 1e-5 * std::max(std::abs(x), 1e-3);
      double hi[6], lo[6];
      mp[k] = x + h;
      put(m_.coefficients(mp.data(), s, ctx_), hi);
      mp[k] = x - h;
      put(m_.coefficients(mp.data(), s, ctx_), lo);
      mp[k] = x;
      for (int q = 0; q < 6; ++q) dm[q * np + k] = (hi[q] - lo[q]) / (2.0 * h);
    }
    // dmp/dtheta: the identity, but for Norrbin's K = v/u, T = 1/u, p = w/u
    dc_ = dm;
    if (norrbin_.on()) {
      const size_t iK = norrbin_.iK, iT = norrbin_.iT, ip = norrbin_.ip;
      const double u = Norrbin::guard(p_[iT]), v = p_[iK], w = p_[ip];
      for (int q = 0; q < 6; ++q) {
        const double* row = &dm[q * np];
        dc_[q * np + iK] = row[iK] / u;
        dc_[q * np + ip] = row[ip] / u;
        dc_[q * np + iT] = -(row[iK] * v + row[iT] + row[ip] * w) / (u * u);
      }
    }
    dc_p_.assign(p_.begin(), p_.begin() + np);
    dc_valid_ = timeless;
    return dc_.data();
  }

  const Model& m_;
  const Prepared& d_;
  ModelContext ctx_;
  std::vector<double> p_;
  bool analytic_ = false;
  bool dc_valid_ = false;
  std::vector<double> dc_, dc_p_;
  bool second_ = false, gear_ = false;
  size_t rate_idx_ = 0;
  int n_ = 2, ig_ = 2;
  Norrbin norrbin_;
  mutable std::vector<double> q_;
};

struct Problem {
  Problem(const Model& m, const FitOptions& o) : model(m), opt(o) {}
  const Model& model;
  std::vector<Prepared> files;
  FitOptions opt;
  std::vector<size_t> free;          // model parameter indices estimated, shared by all files
  std::vector<size_t> pf;            // model parameter indices estimated per file
  std::vector<bool> is_fixed;
  size_t n_ic = 0;                   // per file: psi offset, r0, (rdot0)
  bool ic = true;
  std::vector<double> lower, upper;  // bounds of the model params
  std::vector<double> scale;         // pbar
  long simulations = 0;
  bool linear = false;               // exact discretisation instead of CVODES (linear_fit.hpp)
  int iK = 0, iT1 = 1, iT2 = -1, iT3 = -1, ibias = -1, idelay = -1;  // parameter indices of the linear form
  Norrbin norrbin;                   // K, T, p estimated as 1/T, K/T, p/T (struct Norrbin)

  /// Multiple shooting with continuity (Shooting::kContinuity): each segment
  /// its own estimated initial state, the segments joined by penalties.
  bool cont = false;
  std::vector<size_t> nseg;    // per file: initial states estimated (0, 1, or one per segment)
  std::vector<size_t> nblk;    // per file: initial states held in `ics` (at least 1)
  std::vector<size_t> off;     // per file: theta index of its block
  std::vector<size_t> ic_off;  // per file: index of its first initial state in `ics` (in states)
  std::vector<size_t> extra;   // per file: continuity rows after its sample rows (set by evaluate)
  size_t nth_ = 0;

  /// The theta layout for the current mode (after files, ic, cont are set).
  void layout() {
    nseg.assign(files.size(), 0);
    nblk.assign(files.size(), 1);
    off.assign(files.size(), 0);
    ic_off.assign(files.size(), 0);
    extra.assign(files.size(), 0);
    size_t at = free.size(), ic_at = 0;
    for (size_t f = 0; f < files.size(); ++f) {
      if (cont) nblk[f] = segments_of(f).size();
      nseg[f] = cont ? nblk[f] : (ic ? 1 : 0);
      off[f] = at;
      ic_off[f] = ic_at;
      at += nseg[f] * n_ic + pf.size();
      ic_at += nblk[f];
    }
    nth_ = at;
  }
  std::vector<std::pair<size_t, size_t>> segments_of(size_t f) const;
  size_t nfree_model() const { return free.size(); }
  // theta = [shared free parameters | per file: (initial states), per-file parameters]
  size_t ntheta() const { return nth_; }
  size_t th_ic(size_t f, size_t j, size_t seg = 0) const { return off[f] + seg * n_ic + j; }
  size_t th_pf(size_t f, size_t k) const { return off[f] + nseg[f] * n_ic + k; }
  /// Index in `ics` of initial-state value j of segment seg of file f.
  size_t ic_at(size_t f, size_t j, size_t seg = 0) const { return (ic_off[f] + seg) * n_ic + j; }
  size_t num_ics() const { return files.empty() ? 0 : (ic_off.back() + nblk.back()) * n_ic; }
  /// The model parameters of file f: the shared ones with its per-file values.
  std::vector<double> file_params(const std::vector<double>& mp, const std::vector<double>& pfv, size_t f) const {
    std::vector<double> m = mp;
    for (size_t k = 0; k < pf.size(); ++k) m[pf[k]] = pfv[f * pf.size() + k];
    return m;
  }
};

/// The shooting segments of a file, [start sample, end sample): the whole run,
/// or segments of segment_s seconds (no stub of fewer than 20 samples at the end).
std::vector<std::pair<size_t, size_t>> shooting_segments(const Prepared& d, bool multiple, double segment_s) {
  if (!multiple) return {{0, d.t.size()}};
  std::vector<std::pair<size_t, size_t>> segs;
  size_t a = 0;
  while (a < d.t.size()) {
    size_t b = a + 1;  // at least one sample: the loop always advances
    while (b < d.t.size() && d.t[b] - d.t[a] < segment_s) ++b;
    if (d.t.size() - b < 20) b = d.t.size();
    segs.push_back({a, b});
    a = b;
  }
  return segs;
}

std::vector<std::pair<size_t, size_t>> Problem::segments_of(size_t f) const {
  return shooting_segments(files[f], cont, opt.segment_s);
}

/// One file by the exact discretisation (linear_fit.hpp): residuals, and with
/// `jac` their derivatives by dual numbers. Same layout as the CVODES path.
template <int N>
bool one_linear(const Problem& P, size_t f, const std::vector<double>& mp_shared, const std::vector<double>& ics,
                const std::vector<double>& pfv, bool multiple, bool jac, std::vector<double>* rv,
                SparseRows* jrows, FileFit* ff) {
  using D = linear_fit::Dual<N>;
  const Prepared& d = P.files[f];
  const size_t nfree = P.nfree_model();
  const bool ic_free = !multiple && P.ic;
  const std::vector<double> mp = P.file_params(mp_shared, pfv, f);
  // each model parameter and each initial-state value as a dual number seeded
  // with its component s (theta index theta_of[s]): shared, initial state, per file
  std::vector<size_t> theta_of;
  const size_t pf0 = nfree + (ic_free ? P.n_ic : 0);  // component of the first per-file parameter
  auto param = [&](int idx) -> D {
    if (idx < 0) return D(0.0);
    if (jac) {
      for (size_t j = 0; j < nfree; ++j)
        if (static_cast<int>(P.free[j]) == idx) return D::var(mp[idx], static_cast<int>(j));
      for (size_t k = 0; k < P.pf.size(); ++k)
        if (static_cast<int>(P.pf[k]) == idx) return D::var(mp[idx], static_cast<int>(pf0 + k));
    }
    return D(mp[idx]);
  };
  if (jac) {
    for (size_t j = 0; j < nfree; ++j) theta_of.push_back(j);
    if (ic_free)
      for (size_t j = 0; j < P.n_ic; ++j) theta_of.push_back(P.th_ic(f, j));
    for (size_t k = 0; k < P.pf.size(); ++k) theta_of.push_back(P.th_pf(f, k));
  }
  auto ic = [&](size_t j) -> D {
    const double v = ics[P.ic_at(f, j)];
    return jac && ic_free ? D::var(v, static_cast<int>(nfree + j)) : D(v);
  };
  linear_fit::Coefficients<D> c;
  c.second = P.iT2 >= 0;
  c.K = param(P.iK);
  c.T1 = param(P.iT1);
  c.T2 = param(P.iT2);
  c.T3 = param(P.iT3);
  c.bias = param(P.ibias) * D(kRad);
  const auto st = linear_fit::discretise(c, d.h);
  // A sensor delay tau: the measurement at t is the state at t - tau, which
  // for a linear ship is the response to the rudder delayed by tau (the
  // initial state is the one at t0 - tau, estimated like any other). The
  // delayed rudder is the recorded one interpolated at t - tau, so d/dtau is
  // minus its slope there (the CVODES path does the same in shifted time).
  std::vector<D> udel;
  if (P.idelay >= 0) {
    const D tau = param(P.idelay);
    udel.resize(d.t.size());
    const size_t n = d.t.size();
    for (size_t i = 0; i < n; ++i) {
      const double s = (d.t[i] - d.t[0] - tau.v) / d.h;
      if (s <= 0.0) { udel[i] = D(d.delta[0]); continue; }
      size_t k = static_cast<size_t>(s);
      if (k + 1 >= n) { udel[i] = D(d.delta[n - 1]); continue; }
      const double slope = (d.delta[k + 1] - d.delta[k]) / d.h;
      D u(d.delta[k] + (s - static_cast<double>(k)) * (d.delta[k + 1] - d.delta[k]));
      for (int j = 0; j < N; ++j) u.d[j] = -slope * tau.d[j];
      udel[i] = u;
    }
  }
  const auto segs = shooting_segments(d, multiple, P.opt.segment_s);
  rv->reserve(d.t.size() * (d.has_r ? 2 : 1));
  if (jac) jrows->reserve(d.t.size() * (d.has_r ? 2 : 1), theta_of.size());
  double ss_psi = 0, ss_r = 0;
  size_t count = 0;
  bool ok = true;
  for (const auto& [a, b] : segs) {
    D x[3];
    D rdot0;
    if (!multiple) {
      x[0] = D(d.psi[0]) + ic(0);
      x[1] = ic(1);
      rdot0 = P.n_ic > 2 ? ic(2) : D(0.0);
    } else {
      x[0] = D(d.psi_s[a]);
      x[1] = D(d.r_s[a]);
      rdot0 = D(d.rdot_s[a]);
    }
    const D u_a = udel.empty() ? D(d.delta[a]) : udel[a];
    if (c.second) x[2] = rdot0 - c.K * c.T3 * (u_a + c.bias) / (c.T1 * c.T2);
    if (a == 0 && !multiple) {
      ff->psi0_deg = x[0].v * kDeg;
      ff->r0_degps = x[1].v * kDeg;
      ff->rdot0_degps2 = rdot0.v * kDeg;
    }
    auto out = [&](size_t i, const D* y) {
      if (!std::isfinite(y[0].v) || std::abs(y[1].v) > kImplausibleYawRateRadps) ok = false;
      const double e_psi = y[0].v - d.psi[i];
      ff->model_heading_deg.push_back(y[0].v * kDeg);
      rv->push_back(e_psi / d.sig_psi);
      ss_psi += e_psi * e_psi;
      if (d.has_r) {
        const double e_r = y[1].v - d.r[i];
        rv->push_back(e_r / d.sig_r);
        ss_r += e_r * e_r;
      }
      ++count;
      if (jac) {  // the heading's row, then the yaw rate's
        for (size_t s = 0; s < theta_of.size(); ++s) jrows->add(theta_of[s], y[0].d[s] / d.sig_psi);
        jrows->end_row();
        if (d.has_r) {
          for (size_t s = 0; s < theta_of.size(); ++s) jrows->add(theta_of[s], y[1].d[s] / d.sig_r);
          jrows->end_row();
        }
      }
    };
    if (udel.empty()) linear_fit::run(st, c.bias, d.delta, a, b, x, out);
    else linear_fit::run(st, c.bias, udel, a, b, x, out);
    if (!ok) return false;
  }
  ff->samples = count;
  ff->rms_heading_deg = std::sqrt(ss_psi / count) * kDeg;
  if (d.has_r) ff->rms_yaw_rate_degps = std::sqrt(ss_r / count) * kDeg;
  return true;
}

/// Residuals (and Jacobian) of all files for model params `mp` (all) and
/// initial states `ics` (n_ic per file). Returns false if a simulation failed.
bool evaluate(Problem& P, const std::vector<double>& mp, const std::vector<double>& ics,
              const std::vector<double>& pfv, Eigen::VectorXd* res, Eigen::MatrixXd* jac,
              std::vector<FileFit>* per_file, bool multiple) {
  const size_t nth = P.ntheta();
  std::vector<double> rv;
  const int delay_i = P.model.find_param("sensor_delay.delay_s") ? static_cast<int>(*P.model.find_param("sensor_delay.delay_s")) : -1;
  const double tau = delay_i >= 0 ? mp[delay_i] : 0.0;
  // the delay's theta column (it only shifts time: its derivative is -y' there), -1: none or held
  const int jdelay = delay_i >= 0 && !P.is_fixed[delay_i]
                         ? static_cast<int>(std::find(P.free.begin(), P.free.end(), static_cast<size_t>(delay_i)) - P.free.begin())
                         : -1;
  if (per_file) per_file->clear();
  struct FileOut {
    std::vector<double> rv;
    SparseRows jrows;  // the Jacobian's rows of this file
    FileFit ff;
    bool ok = false;
  };
  std::vector<FileOut> outs(P.files.size());
  auto one = [&](size_t f) -> bool {
    FileOut& out = outs[f];
    auto& rv = out.rv;
    auto& jrows = out.jrows;
    const Prepared& d = P.files[f];
    if (P.linear && std::isfinite(d.h)) {
      out.ff.file = d.name;
      const size_t ns = P.nfree_model() + (!multiple && P.ic ? P.n_ic : 0) + P.pf.size();
      if (!jac) return one_linear<1>(P, f, mp, ics, pfv, multiple, false, &rv, &jrows, &out.ff);
      if (ns <= 4) return one_linear<4>(P, f, mp, ics, pfv, multiple, true, &rv, &jrows, &out.ff);
      if (ns <= 8) return one_linear<8>(P, f, mp, ics, pfv, multiple, true, &rv, &jrows, &out.ff);
      if (ns <= 12) return one_linear<12>(P, f, mp, ics, pfv, multiple, true, &rv, &jrows, &out.ff);
    }
    ModelContext ctx{d.u0};
    FitOde ode(P.model, d, ctx, mp.size() + P.n_ic);
    ode.set_norrbin(P.norrbin);
    ode.set_analytic(P.opt.analytic_sensitivities);
    const std::vector<double> mpf = P.file_params(mp, pfv, f);
    std::copy(mpf.begin(), mpf.end(), ode.p().begin());
    const size_t ic0 = mp.size();
    if (!multiple)
      for (size_t j = 0; j < P.n_ic; ++j) ode.p()[ic0 + j] = ics[P.ic_at(f, j)];
    const int n = ode.n();
    const bool cont = P.cont && !multiple;  // segments with estimated states, joined by penalties
    // sensitivities: free model params (excluding the delay, which only shifts time), then ICs
    std::vector<int> plist;
    std::vector<size_t> theta_of;  // theta index of each sensitivity
    std::vector<double> pbar;
    for (size_t j = 0; j < P.free.size(); ++j) {
      if (static_cast<int>(P.free[j]) == delay_i) continue;
      plist.push_back(static_cast<int>(P.free[j]));
      theta_of.push_back(j);
      pbar.push_back(std::max(std::abs(mp[P.free[j]]), P.scale[P.free[j]]));
    }
    const size_t ic_pos = theta_of.size();  // (the segment's states in continuity mode)
    if (!multiple && P.nseg[f] > 0)
      for (size_t j = 0; j < P.n_ic; ++j) {
        plist.push_back(static_cast<int>(ic0 + j));
        theta_of.push_back(P.th_ic(f, j));
        pbar.push_back(1.0);
      }
    for (size_t k = 0; k < P.pf.size(); ++k) {
      plist.push_back(static_cast<int>(P.pf[k]));
      theta_of.push_back(P.th_pf(f, k));
      pbar.push_back(std::max(std::abs(mpf[P.pf[k]]), P.scale[P.pf[k]]));
    }
    const int ns = static_cast<int>(plist.size());
    rv.reserve(d.t.size() * (d.has_r ? 2 : 1));
    if (jac) jrows.reserve(d.t.size() * (d.has_r ? 2 : 1), plist.size() + 1);
    IntegratorOptions io;
    io.method = IntegratorOptions::Method::kBdf;
    // tolerances from the noise: the simulation need not be more exact than 1e-4 of it
    io.rtol = P.opt.solver_rtol;
    io.atol = std::min(1e-4, P.opt.solver_rtol * 10.0) * std::min(d.sig_psi, d.has_r ? d.sig_r * 10.0 : d.sig_psi);
    io.max_steps = 50000;
    Integrator integ(ode, n, io);
    if (jac && ns > 0) integ.enable_sensitivities(ns, ode.p().data(), pbar, plist);

    const auto segs = shooting_segments(d, multiple || cont, P.opt.segment_s);
    FileFit ff;
    ff.file = d.name;
    double ss_psi = 0, ss_r = 0;
    size_t count = 0;
    std::vector<double> y(n), ydot(n), sens, yS0;
    // continuity: the previous segment's state at this segment's start, its
    // sensitivities and their theta columns; the penalty rows, appended last
    std::vector<double> y_end, S_end, crv, ydot_end(n);
    SparseRows cjrows;
    std::vector<size_t> theta_prev;
    const bool gear = P.model.has_effect("rudder_rate_limit");
    auto sigma_c = [&](int i) {  // 1/10 of a sample's noise: continuity weighs ten samples
      const double sr = d.has_r ? d.sig_r : d.sig_psi;
      if (i == 0 || (gear && i == n - 1)) return 0.1 * d.sig_psi;
      return 0.1 * sr;  // r [rad/s], z [rad/s^2] per second
    };
    for (size_t si = 0; si < segs.size(); ++si) {
      const auto [a, b] = segs[si];
      const double s0 = d.t[a] - tau;
      if (cont) {
        for (size_t j = 0; j < P.n_ic; ++j) {
          ode.p()[ic0 + j] = ics[P.ic_at(f, j, si)];
          if (P.nseg[f] > 0) theta_of[ic_pos + j] = P.th_ic(f, j, si);
        }
      }
      auto y0_of = [&](const double* params) {
        std::vector<double> y0(n);
        if (!multiple) {
          const double* icp = params + ic0;
          ode.initial_state(s0, (cont ? d.psi[a] : d.psi[0]) + icp[0], icp[1], P.n_ic > 2 ? icp[2] : 0.0, params,
                            y0.data());
        } else {
          ode.initial_state(s0, d.psi_s[a], d.r_s[a], d.rdot_s[a], params, y0.data());
        }
        return y0;
      };
      std::vector<double> y0 = y0_of(ode.p().data());
      if (a == 0 && !multiple) {
        ff.psi0_deg = y0[0] * kDeg;
        ff.r0_degps = y0[1] * kDeg;
        ff.rdot0_degps2 = (P.n_ic > 2 ? ode.p()[ic0 + 2] : 0.0) * kDeg;
      }
      try {
        integ.reinit(s0, y0.data());
        integ.set_stop_time(d.t.back() + 1e6);
        if (jac && ns > 0) {
          // initial sensitivities: the algebraic initial-state map, by central differences
          yS0.assign(static_cast<size_t>(ns) * n, 0.0);
          std::vector<double> pp = ode.p();
          for (int s = 0; s < ns; ++s) {
            const size_t k = plist[s];
            const double h = 1e-6 * pbar[s];
            pp[k] += h;
            const auto yp = y0_of(pp.data());
            pp[k] -= 2 * h;
            const auto ym = y0_of(pp.data());
            pp[k] += h;
            for (int i = 0; i < n; ++i) yS0[s * n + i] = (yp[i] - ym[i]) / (2 * h);
          }
          integ.set_initial_sensitivities(yS0);
        }
        if (cont && si > 0) {
          // continuity: the previous segment's end against this start
          for (int i = 0; i < n; ++i) {
            const double sc = sigma_c(i);
            crv.push_back((y_end[i] - y0[i]) / sc);
            if (!jac) continue;
            for (int s = 0; s < ns; ++s) {
              cjrows.add(theta_prev[s], S_end[s * n + i] / sc);
              cjrows.add(theta_of[s], -yS0[s * n + i] / sc);
            }
            if (jdelay >= 0) cjrows.add(jdelay, -ydot_end[i] / sc);
            cjrows.end_row();
          }
        }
        for (size_t i = a; i < b; ++i) {
          const double tout = d.t[i] - tau;
          double tret = s0;
          if (tout > s0) {
            integ.advance(tout, y.data(), &tret);
          } else {
            y = y0;
          }
          if (!std::isfinite(y[0]) || std::abs(y[1]) > kImplausibleYawRateRadps) return false;
          ode.rhs(tout, y.data(), ydot.data());
          const double e_psi = (y[0] - d.psi[i]) / d.sig_psi;
          ff.model_heading_deg.push_back(y[0] * kDeg);
          rv.push_back(e_psi);
          ss_psi += (y[0] - d.psi[i]) * (y[0] - d.psi[i]);
          const bool use_r = d.has_r;
          if (use_r) {
            rv.push_back((y[1] - d.r[i]) / d.sig_r);
            ss_r += (y[1] - d.r[i]) * (y[1] - d.r[i]);
          }
          ++count;
          if (jac) {
            if (ns > 0) {
              if (tout > s0) integ.sensitivities(&sens);
              else sens = yS0;
            }
            // the heading's row, then (with use_r) the yaw rate's
            for (int s = 0; s < ns; ++s) jrows.add(theta_of[s], sens[s * n + 0] / d.sig_psi);
            if (jdelay >= 0) jrows.add(jdelay, -ydot[0] / d.sig_psi);  // psi_meas(t) = psi(t - tau)
            jrows.end_row();
            if (use_r) {
              for (int s = 0; s < ns; ++s) jrows.add(theta_of[s], sens[s * n + 1] / d.sig_r);
              if (jdelay >= 0) jrows.add(jdelay, -ydot[1] / d.sig_r);
              jrows.end_row();
            }
          }
        }
        if (cont && si + 1 < segs.size()) {
          // on to the next segment's first sample: the state it must continue
          const double tb = d.t[b] - tau;
          double tret = tb;
          y_end.assign(n, 0.0);
          integ.advance(tb, y_end.data(), &tret);
          ode.rhs(tb, y_end.data(), ydot_end.data());
          if (jac && ns > 0) integ.sensitivities(&S_end);
          theta_prev = theta_of;
        }
      } catch (const SolverError&) {
        return false;
      }
    }
    P.extra[f] = crv.size();
    rv.insert(rv.end(), crv.begin(), crv.end());
    jrows.append(cjrows);
    ff.samples = count;
    ff.rms_heading_deg = std::sqrt(ss_psi / count) * kDeg;
    if (d.has_r) ff.rms_yaw_rate_degps = std::sqrt(ss_r / count) * kDeg;
    out.ff = ff;
      return true;
  };
  // files are independent: simulate them on the machine's cores
  parallel_for(P.files.size(), [&](size_t f) { outs[f].ok = one(f); });
  P.simulations += static_cast<long>(P.files.size());
  for (const auto& o : outs)
    if (!o.ok) return false;
  std::vector<Eigen::Index> row0(outs.size() + 1, 0);  // each file's first row
  for (size_t f = 0; f < outs.size(); ++f) {
    rv.insert(rv.end(), outs[f].rv.begin(), outs[f].rv.end());
    row0[f + 1] = row0[f] + static_cast<Eigen::Index>(outs[f].rv.size());
    if (per_file) per_file->push_back(outs[f].ff);
  }
  *res = Eigen::Map<Eigen::VectorXd>(rv.data(), rv.size());
  if (jac) {
    // each file's entries straight into its rows (the storage is kept from
    // the last evaluation of the same size)
    jac->resize(nth ? row0.back() : 0, static_cast<Eigen::Index>(nth));
    if (nth) parallel_for(outs.size(), [&](size_t f) { outs[f].jrows.scatter(*jac, row0[f]); });
  }
  return true;
}

/// Equation-error starts over all files: r' = a delta + b r + c
/// (T r' + r = K (delta + bias)), and the same with e r^3 (Norrbin's form,
/// the sign of the linear term decided by the data: T r' + r + p r^3 = K delta).
void data_start(const std::vector<Prepared>& files, DataSummary* s) {
  size_t n = 0;
  double rmax = 0.0, dmax = 0.0;
  for (const auto& d : files) {
    n += d.t.size();
    for (double v : d.r_s) rmax = std::max(rmax, std::abs(v));
    dmax = std::max(dmax, d.max_abs_delta);
  }
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd y(n);
  size_t k = 0;
  const double r3 = rmax > 0.0 ? 1.0 / (rmax * rmax * rmax) : 1.0;  // column of order 1
  for (const auto& d : files)
    for (size_t i = 0; i < d.t.size(); ++i, ++k) {
      A(k, 0) = d.delta[i];
      A(k, 1) = d.r_s[i];
      A(k, 2) = 1.0;
      A(k, 3) = d.r_s[i] * d.r_s[i] * d.r_s[i] * r3;
      y(k) = d.rdot_s[i];
    }
  const Eigen::Vector3d c = A.leftCols(3).colPivHouseholderQr().solve(y);
  double T = std::abs(c(1)) > 1e-6 ? -1.0 / c(1) : 1000.0;
  double K = c(0) * T;
  double bias_deg = std::abs(c(0)) > 1e-12 ? c(2) / c(0) * kDeg : 0.0;
  if (!std::isfinite(T) || std::abs(T) < 1.0) T = 30.0;
  if (!std::isfinite(K) || K == 0.0) K = 0.05;
  if (!std::isfinite(bias_deg) || std::abs(bias_deg) > 10.0) bias_deg = 0.0;
  s->K0 = K, s->T0 = T, s->bias0_deg = bias_deg;
  s->max_abs_yaw_rate_radps = rmax;
  s->max_abs_rudder_rad = dmax;
  s->K0_cubic = s->T0_cubic = s->p0_cubic = NAN;
  // the cubic form only where the yaw rate makes r^3 differ from r (0.05 deg/s,
  // cubic_yaw's own testability bound)
  if (!(rmax > 0.05 * kRad)) return;
  const Eigen::Vector4d q = A.colPivHouseholderQr().solve(y);
  if (!(std::abs(q(1)) > 1e-6)) return;
  const double Tc = -1.0 / q(1), Kc = q(0) * Tc, pc = q(3) * r3 / q(1);
  if (std::isfinite(Tc) && std::abs(Tc) >= 1.0 && std::isfinite(Kc) && Kc != 0.0 && std::isfinite(pc))
    s->K0_cubic = Kc, s->T0_cubic = Tc, s->p0_cubic = pc;
}

DataSummary summarise(const std::vector<Prepared>& files, const std::vector<TimeSeries>& series) {
  DataSummary s;
  data_start(files, &s);
  s.rudder_measured = !series.empty();
  s.rudder_commanded = !series.empty();
  s.speed = !series.empty();
  for (const auto& ts : series) {
    s.rudder_measured = s.rudder_measured && ts.has_rudder();
    s.rudder_commanded = s.rudder_commanded && ts.rudder_cmd_complete();
    s.speed = s.speed && ts.has_speed();
  }
  double hsum = 0;
  size_t hn = 0;
  for (const auto& d : files) {
    hsum += d.t.back() - d.t.front();
    hn += d.t.size() - 1;
    if (d.has_speed && d.u0 > 0) {
      // 2nd percentile: robust to a noisy sample
      s.speed_loss = std::max(s.speed_loss, 1.0 - order_statistic(d.speed, d.speed.size() / 50) / d.u0);
    }
  }
  if (hn) s.sample_s = hsum / static_cast<double>(hn);
  return s;
}

bool time_constant(const std::string& name) {
  return name == "nomoto1.T" || name == "nomoto2.T1" || name == "nomoto2.T2";
}

FitResult solve(const std::vector<TimeSeries>& series, const std::string& spec, const FitOptions& opt,
                const std::vector<double>* fixed_params, bool multiple, bool continuity = false) {
  if (!(opt.segment_s > 0.0 && std::isfinite(opt.segment_s)))
    throw std::invalid_argument("multiple shooting segment length must be > 0 s (got " +
                                std::to_string(opt.segment_s) + ")");
  if (opt.max_iterations < 0) throw std::invalid_argument("max iterations must be >= 0");
  Model model = Model::parse(spec);
  Problem P(model, opt);
  for (const auto& ts : series) P.files.push_back(prepare(ts, model, opt));
  const auto names = model.param_names();
  const size_t np = model.num_params();
  P.n_ic = model.second_order() ? 3 : 2;
  P.ic = opt.estimate_initial_state && !multiple;
  P.cont = continuity && !multiple;
  // Linear in the state (only rudder_bias and second_order on top of the
  // base): the exact discretisation replaces CVODES (linear_fit.hpp).
  {
    bool linear = opt.exact_linear && !P.cont;
    for (const auto& e : model.effects())
      if (e->name() != "rudder_bias" && e->name() != "second_order" && e->name() != "sensor_delay") linear = false;
    if (linear) {
      P.linear = true;
      P.iK = static_cast<int>(*model.find_param(model.second_order() ? "nomoto2.K" : "nomoto1.K"));
      P.iT1 = static_cast<int>(*model.find_param(model.second_order() ? "nomoto2.T1" : "nomoto1.T"));
      if (model.second_order()) {
        P.iT2 = static_cast<int>(*model.find_param("nomoto2.T2"));
        P.iT3 = static_cast<int>(*model.find_param("nomoto2.T3"));
      }
      if (auto b = model.find_param("rudder_bias.bias_deg")) P.ibias = static_cast<int>(*b);
      if (auto b = model.find_param("sensor_delay.delay_s")) P.idelay = static_cast<int>(*b);
    }
  }

  // start values and scales: the base model's from the equation-error
  // regression, each effect's from its own start() and fit_scales()
  std::vector<double> mp(np, 0.0);
  DataSummary summary = summarise(P.files, series);
  if (model.has_effect("rudder_rate_limit")) {
    // The regression start needs the rudder the ship saw, not the command:
    // pass each command through a gear at the effect's start rate, from rest.
    double rate0[1] = {2.0};
    for (const auto& b : model.blocks())
      if (b.name == "rudder_rate_limit") b.effect->start(summary, rate0);
    std::vector<Prepared> seen = P.files;
    for (auto& d : seen) {
      double delta = 0.0;
      for (size_t i = 0; i < d.delta.size(); ++i) {
        const double cmd = d.delta[i];
        if (i > 0) {
          const double step = rate0[0] * kRad * (d.t[i] - d.t[i - 1]);
          delta += std::clamp(cmd - delta, -step, step);
        }
        d.delta[i] = delta;
      }
    }
    data_start(seen, &summary);
  }
  P.scale.assign(np, 1.0);
  P.lower.assign(np, -INFINITY);
  P.upper.assign(np, INFINITY);
  for (size_t i = 0; i < np; ++i) {
    const ParamInfo& info = model.param_info(i);
    P.lower[i] = info.lower;
    P.upper[i] = info.upper;
  }
  double K0 = summary.K0, T0 = summary.T0;  // the base's start, unless an effect implies another
  for (const auto& e : model.effects()) e->base_start(summary, &K0, &T0);
  for (const auto& b : model.blocks()) {
    if (b.effect) {
      if (b.params.empty()) continue;
      b.effect->start(summary, &mp[b.offset]);
      b.effect->fit_scales(summary, &P.scale[b.offset]);
      continue;
    }
    for (size_t j = 0; j < b.params.size(); ++j) {
      const std::string& nm = b.params[j].name;
      const size_t i = b.offset + j;
      if (nm == "K") mp[i] = K0, P.scale[i] = std::abs(K0);
      else if (nm == "T" || nm == "T1") mp[i] = T0, P.scale[i] = std::abs(T0);
      else mp[i] = 0.1 * std::abs(T0), P.scale[i] = 1.0;  // T2, T3
    }
  }
  for (const auto& [name, v] : opt.start) {
    auto idx = model.find_param(name);
    if (!idx) throw std::invalid_argument("start value for unknown parameter " + name + " of model " + spec);
    mp[*idx] = v;
  }
  P.is_fixed.assign(np, false);
  if (fixed_params) {
    mp = *fixed_params;
    P.is_fixed.assign(np, true);
  }
  for (const auto& name : opt.fixed) {
    auto idx = model.find_param(name);
    if (!idx) throw std::invalid_argument("cannot fix unknown parameter " + name + " of model " + spec);
    P.is_fixed[*idx] = true;
  }
  for (const auto& name : opt.per_file) {
    auto idx = model.find_param(name);
    if (!idx) throw std::invalid_argument("cannot estimate unknown parameter " + name + " of model " + spec + " per file");
    if (!model.param_info(*idx).per_file)
      throw std::invalid_argument("parameter " + name + " cannot be estimated per file (its effect does not declare it so)");
    if (std::find(P.pf.begin(), P.pf.end(), *idx) == P.pf.end()) P.pf.push_back(*idx);
  }
  for (size_t i = 0; i < np; ++i)
    if (!P.is_fixed[i] && std::find(P.pf.begin(), P.pf.end(), i) == P.pf.end()) P.free.push_back(i);
  std::vector<double> pfv(P.pf.size() * P.files.size(), 0.0);
  for (size_t f = 0; f < P.files.size(); ++f)
    for (size_t k = 0; k < P.pf.size(); ++k) pfv[f * P.pf.size() + k] = mp[P.pf[k]];
  for (const auto& [name, values] : opt.start_per_file) {
    auto idx = model.find_param(name);
    const auto at = idx ? std::find(P.pf.begin(), P.pf.end(), *idx) : P.pf.end();
    if (at == P.pf.end() || values.size() != P.files.size()) continue;
    for (size_t f = 0; f < P.files.size(); ++f)
      if (std::isfinite(values[f])) pfv[f * P.pf.size() + (at - P.pf.begin())] = values[f];
  }

  // A model with a cubic is estimated in Norrbin's coordinates (struct
  // Norrbin) unless one of K, T, p is held or per file.
  if (!P.linear && model.find_param("cubic_yaw.p")) {
    Norrbin n;
    n.iK = static_cast<int>(*model.find_param(model.second_order() ? "nomoto2.K" : "nomoto1.K"));
    n.iT = static_cast<int>(*model.find_param(model.second_order() ? "nomoto2.T1" : "nomoto1.T"));
    n.ip = static_cast<int>(*model.find_param("cubic_yaw.p"));
    bool usable = mp[n.iT] != 0.0;
    for (int i : {n.iK, n.iT, n.ip})
      usable = usable && !P.is_fixed[i] && std::find(P.pf.begin(), P.pf.end(), static_cast<size_t>(i)) == P.pf.end();
    if (usable) {
      const double T0 = mp[n.iT];
      P.scale[n.iK] = std::max(std::abs(mp[n.iK]), P.scale[n.iK]) / std::abs(T0);
      P.scale[n.ip] = std::max(std::abs(mp[n.ip]), P.scale[n.ip]) / std::abs(T0);
      P.scale[n.iT] = 1.0 / std::abs(T0);
      for (int i : {n.iK, n.iT, n.ip}) P.lower[i] = -INFINITY, P.upper[i] = INFINITY;
      n.to_internal(mp.data());
      P.norrbin = n;
    }
  }

  // initial states (of each segment with continuity): heading offset 0,
  // measured yaw rate and its derivative
  P.layout();
  std::vector<double> ics(P.num_ics(), 0.0);
  for (size_t f = 0; f < P.files.size(); ++f) {
    const auto segs = P.segments_of(f);
    const auto& d = P.files[f];
    for (size_t si = 0; si < P.nblk[f]; ++si) {
      const size_t a = P.cont ? segs[si].first : 0;
      ics[P.ic_at(f, 0, si)] = d.psi_s[a] - d.psi[a];
      ics[P.ic_at(f, 1, si)] = d.r_s[a];
      if (P.n_ic > 2) ics[P.ic_at(f, 2, si)] = d.rdot_s[a];
    }
    if (opt.start_states.size() == P.files.size()) {
      const auto& s = opt.start_states[f];
      if (std::isfinite(s[0])) ics[P.ic_at(f, 0)] = s[0] * kRad - d.psi[0];
      if (std::isfinite(s[1])) ics[P.ic_at(f, 1)] = s[1] * kRad;
      if (P.n_ic > 2 && std::isfinite(s[2])) ics[P.ic_at(f, 2)] = s[2] * kRad;
    }
  }

  const size_t npf = P.pf.size();
  auto pack = [&]() {
    Eigen::VectorXd th(P.ntheta());
    for (size_t j = 0; j < P.free.size(); ++j) th(j) = mp[P.free[j]];
    for (size_t f = 0; f < P.files.size(); ++f) {
      for (size_t si = 0; si < P.nseg[f]; ++si)
        for (size_t j = 0; j < P.n_ic; ++j) th(P.th_ic(f, j, si)) = ics[P.ic_at(f, j, si)];
      for (size_t k = 0; k < npf; ++k) th(P.th_pf(f, k)) = pfv[f * npf + k];
    }
    return th;
  };
  auto unpack = [&](const Eigen::VectorXd& th, std::vector<double>* m, std::vector<double>* ic,
                    std::vector<double>* pv) {
    *m = mp;
    *ic = ics;
    *pv = pfv;
    for (size_t j = 0; j < P.free.size(); ++j)
      (*m)[P.free[j]] = std::clamp(th(j), P.lower[P.free[j]], P.upper[P.free[j]]);
    for (size_t f = 0; f < P.files.size(); ++f) {
      for (size_t si = 0; si < P.nseg[f]; ++si)
        for (size_t j = 0; j < P.n_ic; ++j) (*ic)[P.ic_at(f, j, si)] = th(P.th_ic(f, j, si));
      for (size_t k = 0; k < npf; ++k)
        (*pv)[f * npf + k] = std::clamp(th(P.th_pf(f, k)), P.lower[P.pf[k]], P.upper[P.pf[k]]);
    }
  };
  auto valid = [&](const std::vector<double>& m) {
    for (size_t i = 0; i < np; ++i) {
      // a yaw time constant shorter than the sampling interval is beyond what the data resolve
      if (time_constant(names[i]) && std::abs(m[i]) < std::max(0.05, summary.sample_s)) return false;
      if (names[i].find(".K") != std::string::npos && names[i].rfind("nomoto", 0) == 0 && m[i] == 0.0) return false;
    }
    if (model.second_order()) {
      const double T1 = m[1], T2 = m[2];
      if (T2 <= 0.0 || std::abs(T2) > std::abs(T1)) return false;
    }
    return true;
  };

  FitResult R;
  R.model = spec;
  R.names = names;
  R.shooting = P.cont ? "continuity" : multiple ? "multiple" : "single";
  R.segment_s = multiple || P.cont ? opt.segment_s : 0.0;
  // The one bounded Levenberg-Marquardt (least_squares.hpp) over the free
  // parameters and, with single shooting, each file's initial state.
  LeastSquaresProblem lsq;
  lsq.lower = Eigen::VectorXd::Constant(P.ntheta(), -INFINITY);
  lsq.upper = Eigen::VectorXd::Constant(P.ntheta(), INFINITY);
  for (size_t j = 0; j < P.free.size(); ++j) {
    lsq.lower(j) = P.lower[P.free[j]];
    lsq.upper(j) = P.upper[P.free[j]];
  }
  for (size_t f = 0; f < P.files.size(); ++f)
    for (size_t k = 0; k < npf; ++k) {
      lsq.lower(P.th_pf(f, k)) = P.lower[P.pf[k]];
      lsq.upper(P.th_pf(f, k)) = P.upper[P.pf[k]];
    }
  std::vector<FileFit> per_file;
  bool at_start = true;  // the start values are evaluated as given; trials must be valid
  lsq.evaluate = [&](const Eigen::VectorXd& th, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    std::vector<double> m, ic, pv;
    unpack(th, &m, &ic, &pv);
    std::vector<double> mm = m;
    P.norrbin.to_model(mm.data());
    if (!at_start && !valid(mm)) return false;
    at_start = false;
    return evaluate(P, m, ic, pv, r, J, J ? &per_file : nullptr, multiple);
  };
  LeastSquaresOptions lo;
  lo.max_iterations = opt.max_iterations;
  // Converged when the model predicts less decrease than the simulation's own
  // noise can resolve (chi-square units): at the first trial, or once a trial
  // has failed there; or when an accepted step gains less than that.
  lo.predicted_abs = 0.01;
  lo.predicted_rel = 1e-6;
  lo.predicted_retry_abs = 0.5;
  lo.predicted_retry_rel = 1e-5;
  lo.decrease_abs = 0.1;
  lo.decrease_rel = 1e-5;
  // The simulation's own resolution: the cost at the solver's tolerance
  // against a tenth of it. A whole-run simulation's global error can inflate
  // the cost by a percent (4 x 5,000 samples at rtol 1e-5: 193 of 20,727),
  // and a Gauss-Newton step that promises less than that is chasing it.
  lo.resolution = [&](const Eigen::VectorXd& th, double cost) {
    std::vector<double> m, ic, pv;
    unpack(th, &m, &ic, &pv);
    const double keep = P.opt.solver_rtol;
    P.opt.solver_rtol = keep / 10.0;
    Eigen::VectorXd r;
    const bool ok = evaluate(P, m, ic, pv, &r, nullptr, nullptr, multiple);
    P.opt.solver_rtol = keep;
    return ok && std::isfinite(r.squaredNorm()) ? std::abs(cost - 0.5 * r.squaredNorm()) : 0.0;
  };
  if (opt.progress) {
    lo.on_accept = [&](int it, double cost, double lambda) {
      char b[256];
      std::snprintf(b, sizeof b, "%s: iteration %d cost %.6g lambda %.2g", spec.c_str(), it, cost, lambda);
      opt.progress(it, b);
    };
    lo.on_reject = [&](int it, int trial, double lambda, double predicted) {
      char b[256];
      std::snprintf(b, sizeof b, "%s: iteration %d trial %d rejected (lambda %.2g, predicted decrease %.3g)",
                    spec.c_str(), it, trial, lambda, predicted);
      opt.progress(it, b);
    };
  }
  const LeastSquaresResult L = levenberg_marquardt(lsq, pack(), lo);
  if (!L.started) {
    R.termination = "the simulation diverged at the start values";
    R.converged = false;
    R.params = mp;
    P.norrbin.to_model(R.params.data());
    R.simulations = P.simulations;
    R.stderr_.assign(np, 0.0);
    R.fitted_z.assign(np, NAN);
    R.fixed = P.is_fixed;
    R.at_bound.assign(np, false);
    return R;
  }
  unpack(L.x, &mp, &ics, &pfv);
  if (per_file.size() != P.files.size()) {  // nothing free: the Jacobian was never asked for
    Eigen::VectorXd r0;
    if (!evaluate(P, mp, ics, pfv, &r0, nullptr, &per_file, multiple)) per_file.clear();
  }
  const Eigen::VectorXd& res = L.r;
  const Eigen::MatrixXd& J = L.J;
  R.converged = L.converged;
  R.termination = L.termination;
  R.iterations = L.iterations;
  R.params = mp;
  R.cost = L.cost;
  R.fixed = P.is_fixed;
  R.stderr_.assign(np, 0.0);
  R.fitted_z.assign(np, NAN);
  R.at_bound.assign(np, false);
  const Eigen::Index N = res.size(), Pn = static_cast<Eigen::Index>(P.ntheta());
  for (size_t i : P.pf) R.per_file.push_back(names[i]);
  R.files = per_file;
  for (size_t f = 0; f < R.files.size(); ++f) {
    R.files[f].per_file_values.assign(pfv.begin() + f * npf, pfv.begin() + (f + 1) * npf);
    R.files[f].per_file_stderr.assign(npf, 0.0);
  }
  // a per-file parameter is reported as its mean over the files; an angle
  // modulo a period (a phase) wrapped, each file's and their circular mean
  for (size_t k = 0; k < npf; ++k) {
    const double period = P.model.param_info(P.pf[k]).period;
    if (std::isfinite(period) && period > 0) {
      double c = 0, sn = 0;
      for (size_t f = 0; f < P.files.size(); ++f) {
        const double a = 2 * M_PI * pfv[f * npf + k] / period;
        c += std::cos(a), sn += std::sin(a);
        double& v = R.files[f].per_file_values[k];
        v = std::fmod(v, period);
        if (v < 0) v += period;
      }
      double m = std::atan2(sn, c) * period / (2 * M_PI);
      if (m < 0) m += period;
      mp[P.pf[k]] = m;
      continue;
    }
    double s = 0;
    for (size_t f = 0; f < P.files.size(); ++f) s += pfv[f * npf + k];
    mp[P.pf[k]] = s / static_cast<double>(P.files.size());
  }
  R.params = mp;
  P.norrbin.to_model(R.params.data());
  // The heading residual's colour (whole runs of a model that misses an
  // effect are far from white) shrinks the information in N samples.
  const bool errors = opt.standard_errors && (!P.free.empty() || npf > 0);
  if (errors) {
    std::vector<double> e;
    double fac_sum = 0;
    size_t fac_n = 0;
    size_t at = 0;
    for (size_t f = 0; f < P.files.size() && f < per_file.size(); ++f) {
      const size_t stride = P.files[f].has_r ? 2 : 1;
      e.clear();
      for (size_t i = 0; i < per_file[f].samples && at < static_cast<size_t>(res.size()); ++i, at += stride)
        e.push_back(res(static_cast<Eigen::Index>(at)));
      at += P.extra[f];  // (continuity rows follow a file's samples)
      fac_sum += autocorrelation_factor(e) * static_cast<double>(e.size());
      fac_n += e.size();
    }
    R.stderr_inflation = fac_n ? std::sqrt(std::max(1.0, fac_sum / static_cast<double>(fac_n))) : 1.0;
  }
  if (errors && Pn > 0 && N > Pn && J.rows() == N) {
    const double s2 = res.squaredNorm() / static_cast<double>(N - Pn);
    const Covariance cov = covariance_from_jacobian(J, s2);
    const double g = R.stderr_inflation;
    for (size_t j = 0; j < P.free.size(); ++j) R.stderr_[P.free[j]] = g * std::sqrt(std::max(0.0, cov.cov(j, j)));
    for (size_t k = 0; k < npf; ++k) {
      double v = 0;  // variance of the mean: (1/n^2) sum_ij C_ij over the files' values
      for (size_t f = 0; f < P.files.size(); ++f) {
        const double cf = cov.cov(P.th_pf(f, k), P.th_pf(f, k));
        R.files[f].per_file_stderr[k] = g * std::sqrt(std::max(0.0, cf));
        for (size_t h = 0; h < P.files.size(); ++h) v += cov.cov(P.th_pf(f, k), P.th_pf(h, k));
      }
      const double n = static_cast<double>(P.files.size());
      R.stderr_[P.pf[k]] = g * std::sqrt(std::max(0.0, v)) / n;
    }
    for (size_t j = 0; j < P.free.size(); ++j)
      R.fitted_z[P.free[j]] = mp[P.free[j]] / R.stderr_[P.free[j]];
    if (P.norrbin.on()) {
      // K, T, p from u, v, w by the delta method (the z's stay Norrbin's:
      // p/T vanishes exactly where p does, and is what the data determine)
      const Norrbin& nb = P.norrbin;
      auto at = [&](int i) { return std::find(P.free.begin(), P.free.end(), static_cast<size_t>(i)) - P.free.begin(); };
      const Eigen::Index ju = at(nb.iT), jv = at(nb.iK), jw = at(nb.ip);
      Eigen::Matrix3d C;
      const Eigen::Index js[3] = {ju, jv, jw};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) C(a, b) = g * g * cov.cov(js[a], js[b]);
      const double u = Norrbin::guard(mp[nb.iT]), v = mp[nb.iK], w = mp[nb.ip];
      Eigen::Matrix3d G;  // rows K, T, p; columns u, v, w
      G << -v / (u * u), 1.0 / u, 0.0, -1.0 / (u * u), 0.0, 0.0, -w / (u * u), 0.0, 1.0 / u;
      const Eigen::Matrix3d V = G * C * G.transpose();
      R.stderr_[nb.iK] = std::sqrt(std::max(0.0, V(0, 0)));
      R.stderr_[nb.iT] = std::sqrt(std::max(0.0, V(1, 1)));
      R.stderr_[nb.ip] = std::sqrt(std::max(0.0, V(2, 2)));
      R.norrbin = true;
    }
  }
  for (size_t i = 0; i < np; ++i)
    R.at_bound[i] = !P.is_fixed[i] && (mp[i] <= P.lower[i] + 1e-12 || mp[i] >= P.upper[i] - 1e-12);
  // whole-run simulation and short-horizon prediction, beside the criterion
  std::vector<FileFit> sim_files, pred_files;
  Eigen::VectorXd tmp;
  bool sim_ok = true;
  if (P.cont) {
    // the whole run from each file's first segment's state
    std::vector<double> ics1;
    for (size_t f = 0; f < P.files.size(); ++f)
      for (size_t j = 0; j < P.n_ic; ++j) ics1.push_back(ics[P.ic_at(f, j)]);
    P.cont = false;
    P.layout();
    sim_ok = evaluate(P, mp, ics1, pfv, &tmp, nullptr, &sim_files, false);
    P.cont = true;
    P.layout();
    if (sim_ok)
      for (size_t f = 0; f < R.files.size(); ++f) R.files[f].model_heading_deg = sim_files[f].model_heading_deg;
  } else if (multiple || !P.ic) {
    sim_ok = evaluate(P, mp, ics, pfv, &tmp, nullptr, &sim_files, false);
  } else {
    sim_files = per_file;  // single shooting: the criterion is the whole-run simulation
  }
  const bool pred_ok = evaluate(P, mp, ics, pfv, &tmp, nullptr, &pred_files, true);
  double ss = 0, ss_sim = 0, ss_pred = 0;
  size_t cnt = 0;
  for (size_t f = 0; f < R.files.size(); ++f) {
    auto& ff = R.files[f];
    ff.sim_rms_heading_deg = sim_ok ? sim_files[f].rms_heading_deg : NAN;
    ff.pred_rms_heading_deg = pred_ok ? pred_files[f].rms_heading_deg : NAN;
    if (multiple && sim_ok) {
      ff.psi0_deg = sim_files[f].psi0_deg;
      ff.r0_degps = sim_files[f].r0_degps;
    }
    ss += ff.rms_heading_deg * ff.rms_heading_deg * ff.samples;
    ss_sim += ff.sim_rms_heading_deg * ff.sim_rms_heading_deg * ff.samples;
    ss_pred += ff.pred_rms_heading_deg * ff.pred_rms_heading_deg * ff.samples;
    cnt += ff.samples;
  }
  R.rms_heading_deg = std::sqrt(ss / cnt);
  R.sim_rms_heading_deg = std::sqrt(ss_sim / cnt);
  R.pred_rms_heading_deg = std::sqrt(ss_pred / cnt);
  R.simulations = P.simulations;
  return R;
}

/// A single-shooting fit that must not stand: not converged, a marginal or
/// vanishing model, a whole-run simulation that diverged, or a course-unstable
/// linear part with nothing to bound it (its open-loop simulation grows
/// without limit). An unstable ship whose yaw equation has a stabilising
/// cubic (T < 0 with p < 0: Norrbin's n1 < 0, n3 > 0, a spiral loop) stands.
bool collapsed(const FitResult& r) {
  if (!r.converged) return true;
  const double T = r.params[1], K = r.params[0];
  // (a time constant beyond 500 s is a collapse of T r' + r = K delta, but in
  // Norrbin's coordinates a nearly marginal ship, u = 1/T near 0, is a result)
  if ((std::abs(T) > 500.0 && !r.norrbin) || std::abs(K) < 1e-4 || !std::isfinite(r.sim_rms_heading_deg)) return true;
  if (T >= 0.0) return false;
  const YawCoefficients c = Model::parse(r.model).coefficients(r.params.data(), Signals{}, ModelContext{});
  return !(c.p < 0.0);
}

}  // namespace

double noise_level(const std::vector<double>& x) { return quantisation_aware_noise(x); }

DataSummary summarise_data(const std::vector<TimeSeries>& series) {
  const Model m = Model::parse("nomoto1");
  std::vector<Prepared> files;
  FitOptions o;
  for (const auto& ts : series) files.push_back(prepare(ts, m, o));
  return summarise(files, series);
}

double autocorrelation_factor(const std::vector<double>& e) {
  const size_t n = e.size();
  if (n < 8) return 1.0;
  double mean = 0;
  for (double v : e) mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0;
  for (double v : e) c0 += (v - mean) * (v - mean);
  if (!(c0 > 0)) return 1.0;
  double sum = 0;
  for (size_t k = 1; k < n / 2; ++k) {
    double ck = 0;
    for (size_t i = k; i < n; ++i) ck += (e[i] - mean) * (e[i - k] - mean);
    const double rho = ck / c0;
    if (rho < 0.05) break;
    sum += rho;
  }
  return 1.0 + 2.0 * sum;
}

std::vector<double> unwrap_deg(const std::vector<double>& h) {
  std::vector<double> out(h.size());
  double off = 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    if (i > 0) {
      const double d = h[i] - h[i - 1];
      if (d > 180.0) off -= 360.0;
      else if (d < -180.0) off += 360.0;
    }
    out[i] = h[i] + off;
  }
  return out;
}

NorrbinForm norrbin_form(const FitResult& r) {
  NorrbinForm n;
  const bool two = std::find(r.names.begin(), r.names.end(), "nomoto2.T1") != r.names.end();
  const std::string kn = two ? "nomoto2.K" : "nomoto1.K", tn = two ? "nomoto2.T1" : "nomoto1.T";
  for (const auto& name : {kn, tn, std::string("cubic_yaw.p")})
    if (std::find(r.names.begin(), r.names.end(), name) == r.names.end()) return n;
  const double K = r.param(kn), T = r.param(tn), p = r.param("cubic_yaw.p");
  if (!std::isfinite(T) || T == 0.0) return n;
  n.valid = true;
  n.n1 = T < 0.0 ? -1.0 : 1.0;
  n.T_s = std::abs(T);
  n.K_per_s = n.n1 * K;
  n.n3_s2 = n.n1 * p;
  if (n.n1 < 0.0 && n.n3_s2 > 0.0) n.loop_yaw_rate_degps = kDeg / std::sqrt(n.n3_s2);
  return n;
}

std::string describe(const NorrbinForm& n) {
  if (!n.valid) return {};
  std::ostringstream o;
  o.precision(4);
  o << "Norrbin form: " << n.T_s << " r' " << (n.n1 < 0 ? "- r" : "+ r") << (n.n3_s2 < 0 ? " - " : " + ")
    << std::abs(n.n3_s2) << " r^3 = " << n.K_per_s << " delta: course-" << (n.n1 < 0 ? "unstable" : "stable");
  if (std::isfinite(n.loop_yaw_rate_degps)) o << ", spiral loop to +-" << n.loop_yaw_rate_degps << " deg/s";
  return o.str();
}

double FitResult::param(const std::string& full_name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == full_name) return params[i];
  throw std::invalid_argument("fit result has no parameter " + full_name);
}

std::string FitResult::report() const {
  std::ostringstream o;
  o.precision(5);
  o << "fit of " << model << " (" << (shooting == "continuity" ? std::string("multiple") : shooting) << " shooting";
  if (shooting == "multiple") o << ", " << segment_s << " s segments re-initialised from the measured state";
  if (shooting == "continuity") o << " with continuity: " << segment_s << " s segments, each its own estimated state, joined by penalties";
  o << ")\n";
  for (size_t i = 0; i < names.size(); ++i) {
    o << "  " << names[i] << " = " << params[i];
    if (fixed[i]) o << " (fixed)";
    else o << " +- " << stderr_[i];
    if (at_bound[i]) o << " (at its bound)";
    o << "\n";
  }
  if (const std::string n = describe(norrbin_form(*this)); !n.empty())
    o << "  " << n << (norrbin ? " (estimated as 1/T, K/T, p/T)" : "") << "\n";
  o << "  RMS heading " << rms_heading_deg << " deg (whole-run simulation " << sim_rms_heading_deg
    << " deg, short-horizon prediction " << pred_rms_heading_deg << " deg)\n";
  for (const auto& f : files)
    o << "    " << f.file << ": " << f.rms_heading_deg << " deg over " << f.samples << " samples\n";
  o << "  " << (converged ? "converged" : "NOT converged") << " after " << iterations << " iterations, "
    << simulations << " simulations: " << termination << "\n";
  return o.str();
}

FitResult fit_model(const std::vector<TimeSeries>& files, const std::string& spec, const FitOptions& o) {
  if (files.empty()) throw std::invalid_argument("fit needs at least one file");
  if (o.shooting == Shooting::kMultiple) return solve(files, spec, o, nullptr, true);
  if (o.shooting == Shooting::kContinuity) return solve(files, spec, o, nullptr, false, true);
  FitResult single = solve(files, spec, o, nullptr, false);
  if (o.shooting == Shooting::kSingle || !collapsed(single)) return single;
  // multiple shooting joined by continuity penalties: finite where a whole
  // run drifts away, and at its optimum the whole run's own (nearly)
  const std::string why = " (single shooting " +
                          (single.converged ? std::string("converged to an unstable or collapsed model")
                                            : "failed: " + single.termination);
  FitResult cont = solve(files, spec, o, nullptr, false, true);
  if (!collapsed(cont)) {
    cont.termination += why + ", so multiple shooting with continuity)";
    return cont;
  }
  FitResult multi = solve(files, spec, o, nullptr, true);
  multi.termination += why + ", so multiple shooting)";
  return multi;
}

FitResult evaluate_model(const std::vector<TimeSeries>& files, const std::string& spec,
                         const std::vector<double>& params, const FitOptions& o) {
  FitResult best = solve(files, spec, o, &params, o.shooting == Shooting::kMultiple, o.shooting == Shooting::kContinuity);
  if (o.per_file.empty()) return best;
  // A per-file parameter of a new file (a wave's phase) may have local
  // minima: start it also from its effect's further starts and the values
  // given in per_file_starts; keep the best.
  const Model model = Model::parse(spec);
  std::vector<std::vector<double>> alts;
  const DataSummary summary = summarise_data(files);
  for (const auto& b : model.blocks()) {
    if (!b.effect) continue;
    for (const auto& ms : b.effect->more_starts(summary))
      for (size_t j = 0; j < ms.size() && j < b.params.size(); ++j) {
        const std::string full = b.name + "." + b.params[j].name;
        if (std::find(o.per_file.begin(), o.per_file.end(), full) == o.per_file.end()) continue;
        std::vector<double> p = params;
        p[b.offset + j] = ms[j];
        alts.push_back(p);
      }
  }
  for (const auto& [name, v] : o.per_file_starts) {
    auto idx = model.find_param(name);
    if (!idx) continue;
    std::vector<double> p = params;
    p[*idx] = v;
    alts.push_back(p);
  }
  for (const auto& p : alts) {
    FitResult r = solve(files, spec, o, &p, o.shooting == Shooting::kMultiple, o.shooting == Shooting::kContinuity);
    if (std::isfinite(r.cost) && (!std::isfinite(best.cost) || r.cost < best.cost)) best = std::move(r);
  }
  return best;
}

}  // namespace nomoto
