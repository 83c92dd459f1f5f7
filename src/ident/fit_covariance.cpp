// The fit's reported values and standard errors (fit_covariance.hpp): a
// per-file parameter's value over the files (an angle's circular mean), the
// covariance from the Jacobian inflated by the residual's colour, and K, T,
// p from Norrbin's coordinates by the delta method.
#include "fit_covariance.hpp"

#include <algorithm>
#include <cmath>

#include "nomoto/ident/least_squares.hpp"

namespace nomoto::ident_detail {

void per_file_values(const Problem& P, const std::vector<double>& pfv, std::vector<double>* mp_out, FitResult* out) {
  FitResult& R = *out;
  std::vector<double>& mp = *mp_out;
  const size_t npf = P.pf.size();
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
}

/// FitResult::covariance from the theta covariance C (free parameters
/// first, in P.free's order): scaled by g^2, Norrbin's u, v, w carried to
/// T, K, p by the delta method (the Jacobian G of (K, T, p) in (u, v, w),
/// identity for every other parameter).
static void covariance_into(const Problem& P, const Eigen::MatrixXd& C, double g, const std::vector<double>& mp,
                     FitResult* out) {
  FitResult& R = *out;
  const size_t np = R.stderr_.size(), nf = P.free.size();
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
  if (P.norrbin.on()) {
    const Norrbin& nb = P.norrbin;
    auto at = [&](int i) { return std::find(P.free.begin(), P.free.end(), static_cast<size_t>(i)) - P.free.begin(); };
    const Eigen::Index ju = at(nb.iT), jv = at(nb.iK), jw = at(nb.ip);
    const double u = Norrbin::guard(mp[nb.iT]), v = mp[nb.iK], w = mp[nb.ip];  // (mp: Norrbin's)
    G(jv, ju) = -v / (u * u), G(jv, jv) = 1.0 / u;  // K = v / u
    G(ju, ju) = -1.0 / (u * u);                      // T = 1 / u
    G(jw, ju) = -w / (u * u), G(jw, jw) = 1.0 / u;  // p = w / u
  }
  const auto n = static_cast<Eigen::Index>(nf);
  const Eigen::MatrixXd V = g * g * G * C.topLeftCorner(n, n) * G.transpose();
  R.covariance.assign(np * np, 0.0);
  for (size_t a = 0; a < nf; ++a)
    for (size_t b = 0; b < nf; ++b) R.covariance[P.free[a] * np + P.free[b]] = V(a, b);
  for (size_t k = 0; k < P.pf.size(); ++k) R.covariance[P.pf[k] * np + P.pf[k]] = R.stderr_[P.pf[k]] * R.stderr_[P.pf[k]];
}

void standard_errors(const Problem& P, const Eigen::VectorXd& res, const Eigen::MatrixXd& J,
                     const std::vector<FileFit>& per_file, const std::vector<double>& mp, FitResult* out) {
  FitResult& R = *out;
  const FitOptions& opt = P.opt;
  const size_t npf = P.pf.size();
  const Eigen::Index N = res.size(), Pn = static_cast<Eigen::Index>(P.ntheta());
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
    covariance_into(P, cov.cov, g, mp, &R);
    if (P.norrbin.on()) {
      // K, T, p from u, v, w by the delta method, in the covariance (the
      // z's stay Norrbin's: p/T vanishes exactly where p does, and is what
      // the data determine)
      const size_t np = R.stderr_.size();
      for (const int i : {P.norrbin.iK, P.norrbin.iT, P.norrbin.ip})
        R.stderr_[i] = std::sqrt(std::max(0.0, R.covariance[static_cast<size_t>(i) * np + static_cast<size_t>(i)]));
      R.norrbin = true;
    }
  }
}

}  // namespace nomoto::ident_detail
