#pragma once
// The fit's ODE of one file, private to src/ident/: the yaw equation of the
// model being fitted (and the gear it simulates), driven by the recorded
// input, with its Jacobian and its sensitivity equations in closed form.
#include <algorithm>
#include <cmath>
#include <vector>

#include "fit_data.hpp"
#include "norrbin.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/sim/integrator.hpp"

namespace nomoto::ident_detail {

/// The ODE of one file for the fit: [psi, r, (z), (delta of the fitted gear)].
class FitOde final : public OdeSystem {
 public:
  FitOde(const Model& m, const Prepared& d, const ModelContext& ctx, size_t np_total)
      : m_(m), d_(d), ctx_(ctx), p_(np_total, 0.0) {
    second_ = m.second_order();
    const auto rate = m.find_role(ParamRole::kRudderRate);
    gear_ = rate.has_value();
    if (gear_) rate_idx_ = *rate;
    n_ = (second_ ? 3 : 2) + (gear_ ? 1 : 0);
    ig_ = second_ ? 3 : 2;
  }
  int n() const { return n_; }
  std::vector<double>& p() { return p_; }
  double input(double t) const { return interp(d_.t, d_.delta, t, &cursor_); }
  double speed(double t) const { return d_.has_speed ? interp(d_.t, d_.speed, t, &cursor_) : NAN; }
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
  /// the recorded input's interval found last (the integrator asks near its last times)
  mutable size_t cursor_ = 0;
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

}  // namespace nomoto::ident_detail
