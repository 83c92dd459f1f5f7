#include "nomoto/ident/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace nomoto {

namespace {

/// J^T J of a Jacobian whose rows touch few of its columns (with segments of
/// their own states, a row touches the model's parameters and its segment's
/// states: 10 of 665 columns on the six KVLCC2 runs). Row blocks of 64, each
/// multiplied over the columns it touches only: the same sums as the dense
/// product (up to their order), at a fraction of its cost where it is sparse.
Eigen::MatrixXd normal_matrix(const Eigen::MatrixXd& J) {
  const Eigen::Index N = J.rows(), n = J.cols();
  if (n <= 48) return J.transpose() * J;  // (dense is as fast for a few columns)
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  std::vector<Eigen::Index> cols;
  cols.reserve(static_cast<size_t>(n));
  constexpr Eigen::Index kRows = 64;
  Eigen::MatrixXd B;
  for (Eigen::Index r0 = 0; r0 < N; r0 += kRows) {
    const Eigen::Index m = std::min(kRows, N - r0);
    cols.clear();
    for (Eigen::Index c = 0; c < n; ++c) {
      const double* col = J.data() + c * N + r0;  // (column-major: the block's part of column c)
      for (Eigen::Index i = 0; i < m; ++i)
        if (col[i] != 0.0) {
          cols.push_back(c);
          break;
        }
    }
    const Eigen::Index k = static_cast<Eigen::Index>(cols.size());
    B.resize(m, k);
    for (Eigen::Index a = 0; a < k; ++a) B.col(a) = J.block(r0, cols[a], m, 1);
    const Eigen::MatrixXd BtB = B.transpose() * B;
    for (Eigen::Index a = 0; a < k; ++a)
      for (Eigen::Index b = 0; b < k; ++b) A(cols[a], cols[b]) += BtB(a, b);
  }
  return A;
}

/// R of J P = Q R by Givens rotations, a row at a time, with the columns in
/// P ordered by how many rows touch them (a segment's own states first, the
/// model's parameters, which every row touches, last): a row then fills in
/// only the columns its segment and its neighbours share, and the cost is
/// that of J's nonzeros, not of the dense N x n (which made the covariance of
/// a continuity fit on the six KVLCC2 runs, 97,000 x 665, take two minutes).
/// R has J's singular values and, permuted back by P, its right vectors.
Eigen::MatrixXd r_factor(const Eigen::MatrixXd& J, std::vector<Eigen::Index>* perm) {
  const Eigen::Index N = J.rows(), n = J.cols();
  std::vector<Eigen::Index> touched(static_cast<size_t>(n), 0);
  for (Eigen::Index c = 0; c < n; ++c) {
    const double* col = J.data() + c * N;
    for (Eigen::Index i = 0; i < N; ++i) touched[c] += col[i] != 0.0;
  }
  perm->resize(static_cast<size_t>(n));
  for (Eigen::Index c = 0; c < n; ++c) (*perm)[c] = c;
  std::stable_sort(perm->begin(), perm->end(), [&](Eigen::Index a, Eigen::Index b) { return touched[a] < touched[b]; });
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);  // (row-major use: R(k, k..n-1))
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block;
  std::vector<double> x(static_cast<size_t>(n));
  constexpr Eigen::Index kRows = 64;
  for (Eigen::Index r0 = 0; r0 < N; r0 += kRows) {
    const Eigen::Index m = std::min(kRows, N - r0);
    block.resize(m, n);
    for (Eigen::Index c = 0; c < n; ++c) block.col(c) = J.block(r0, (*perm)[c], m, 1);
    for (Eigen::Index i = 0; i < m; ++i) {
      for (Eigen::Index c = 0; c < n; ++c) x[c] = block(i, c);
      for (Eigen::Index k = 0; k < n; ++k) {
        if (x[k] == 0.0) continue;
        const double a = R(k, k), b = x[k];
        const double h = std::hypot(a, b);
        const double cs = a / h, sn = b / h;
        R(k, k) = h;
        x[k] = 0.0;
        for (Eigen::Index j = k + 1; j < n; ++j) {
          const double rj = R(k, j), xj = x[j];
          if (rj == 0.0 && xj == 0.0) continue;
          R(k, j) = cs * rj + sn * xj;
          x[j] = cs * xj - sn * rj;
        }
      }
    }
  }
  return R;
}

}  // namespace

const char* to_string(Termination t) {
  switch (t) {
    case Termination::kUnevaluable: return "the residuals cannot be evaluated at the start values";
    case Termination::kMaxIterations: return "max iterations";
    case Termination::kNoFreeParameters: return "no free parameters";
    case Termination::kGradient: return "gradient below tolerance";
    case Termination::kPredictedBelowResolution: return "predicted decrease below the residual's resolution";
    case Termination::kPredictedWithinSimulation: return "predicted decrease within the simulation's resolution";
    case Termination::kDecreaseBelowResolution: return "cost decrease below the residual's resolution";
    case Termination::kLocalMinimum: return "no further decrease (local minimum)";
  }
  return "?";
}

// (long: the iteration is one loop over a step, its trials and the stopping
// rules, which share the current point, the damping and the counters: read
// in one piece, as Ceres' trust-region minimiser and MINPACK's lmder are.)
LeastSquaresResult levenberg_marquardt(const LeastSquaresProblem& P, const Eigen::VectorXd& x0,
                                       const LeastSquaresOptions& o) {
  LeastSquaresResult R;
  const Eigen::Index n = x0.size();
  auto lo_of = [&](Eigen::Index i) { return P.lower.size() ? P.lower(i) : -INFINITY; };
  auto hi_of = [&](Eigen::Index i) { return P.upper.size() ? P.upper(i) : INFINITY; };
  auto clamp = [&](Eigen::VectorXd x) {
    for (Eigen::Index i = 0; i < n; ++i) x(i) = std::clamp(x(i), lo_of(i), hi_of(i));
    return x;
  };
  // The step of the damped system A s = -g within the bounds: a parameter
  // that the step would carry across its bound (or out from the bound it
  // sits on) stops on it, and the others are solved for again with it held
  // there (an active set, grown until no step crosses). Clipping the full
  // step instead leaves the free parameters compensating for a move the
  // bound forbids: the fit then crawls (0.1 % per iteration for 60
  // iterations on a delay at 0 s).
  auto bounded_step = [&](const Eigen::MatrixXd& A, const Eigen::VectorXd& g, const Eigen::VectorXd& x) {
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    std::vector<char> held(static_cast<size_t>(n), 0);
    for (Eigen::Index round = 0; round <= n; ++round) {
      std::vector<Eigen::Index> fr;
      for (Eigen::Index i = 0; i < n; ++i)
        if (!held[i]) fr.push_back(i);
      if (fr.empty()) break;
      const Eigen::Index m = static_cast<Eigen::Index>(fr.size());
      Eigen::MatrixXd Af(m, m);
      Eigen::VectorXd bf(m);
      const Eigen::VectorXd As = A * step;  // the held parameters' pull on the free ones
      for (Eigen::Index a = 0; a < m; ++a) {
        bf(a) = -g(fr[a]) - As(fr[a]);
        for (Eigen::Index b = 0; b < m; ++b) Af(a, b) = A(fr[a], fr[b]);
      }
      const Eigen::VectorXd sf = Af.ldlt().solve(bf);
      bool crossed = false;
      for (Eigen::Index a = 0; a < m; ++a) {
        const Eigen::Index i = fr[a];
        step(i) = sf(a);
        const double to = x(i) + sf(a);
        if (to < lo_of(i) || to > hi_of(i)) {
          step(i) = std::clamp(to, lo_of(i), hi_of(i)) - x(i);
          held[i] = 1;
          crossed = true;
        }
      }
      if (!crossed) break;
      for (Eigen::Index a = 0; a < m; ++a)  // the others again, with these on their bounds
        if (!held[fr[a]]) step(fr[a]) = 0;
    }
    return step;
  };
  R.x = clamp(x0);
  if (!P.evaluate(R.x, &R.r, n > 0 ? &R.J : nullptr)) {
    R.stopped = Termination::kUnevaluable, R.termination = to_string(R.stopped);
    return R;
  }
  R.started = true;
  R.cost = 0.5 * R.r.squaredNorm();
  R.stopped = Termination::kMaxIterations, R.termination = to_string(R.stopped);
  if (n == 0) {
    R.converged = true;
    R.stopped = Termination::kNoFreeParameters, R.termination = to_string(R.stopped);
    return R;
  }
  double lambda = o.lambda0;
  double solver_floor = -1.0, floor_cost = 0.0;  // not asked yet; the cost where it was
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    const Eigen::MatrixXd JtJ = normal_matrix(R.J);
    const Eigen::VectorXd g = R.J.transpose() * R.r;
    if (g.lpNorm<Eigen::Infinity>() < o.gradient_tol * std::max(1.0, R.cost)) {
      R.converged = true;
      R.stopped = Termination::kGradient, R.termination = to_string(R.stopped);
      break;
    }
    bool accepted = false, stop = false;
    for (int trial = 0; trial < o.max_trials && !accepted && !stop; ++trial) {
      Eigen::MatrixXd A = JtJ;
      for (Eigen::Index i = 0; i < n; ++i) A(i, i) += lambda * std::max(JtJ(i, i), 1e-12);
      const Eigen::VectorXd step = bounded_step(A, g, R.x);
      const double predicted = -(g.dot(step) + 0.5 * step.dot(JtJ * step));
      const double floor = trial == 0 ? std::max(o.predicted_abs, o.predicted_rel * R.cost)
                                      : std::max(o.predicted_retry_abs, o.predicted_retry_rel * R.cost);
      if (floor > 0 && predicted < floor) {
        R.converged = true;
        R.stopped = Termination::kPredictedBelowResolution, R.termination = to_string(R.stopped);
        stop = true;
        break;
      }
      if (solver_floor > 0 && R.cost >= 0.5 * floor_cost && predicted < 2.0 * solver_floor) {
        R.converged = true;
        R.stopped = Termination::kPredictedWithinSimulation, R.termination = to_string(R.stopped);
        stop = true;
        break;
      }
      const Eigen::VectorXd x_new = clamp(R.x + step);
      Eigen::VectorXd r_new;
      Eigen::MatrixXd J_new;
      if (P.evaluate(x_new, &r_new, nullptr) && std::isfinite(r_new.squaredNorm())) {
        const double c_new = 0.5 * r_new.squaredNorm();
        if (c_new < R.cost && P.evaluate(x_new, &r_new, &J_new)) {
          const double decrease = R.cost - c_new;
          const double moved = (x_new - R.x).norm() / std::max(R.x.norm(), 1e-12);
          R.x = x_new;
          R.r = std::move(r_new);
          R.J = std::move(J_new);
          R.cost = c_new;
          lambda = std::max(lambda / o.lambda_down, 1e-12);
          accepted = true;
          if (o.on_accept) o.on_accept(it + 1, R.cost, lambda);
          if (decrease < std::max(o.decrease_abs, o.decrease_rel * R.cost) || moved < o.step_rel) {
            R.converged = true;
            R.stopped = Termination::kDecreaseBelowResolution, R.termination = to_string(R.stopped);
            stop = true;
          }
          break;
        }
      }
      ++R.rejected_trials;
      if (o.on_reject) o.on_reject(it + 1, trial + 1, lambda, predicted);
      // (asked where the step promises little, near the optimum, where the
      // residual is the noise and the solver's error adds to it; asked again
      // once the cost has halved since)
      if (o.resolution && predicted < 0.05 * R.cost && (solver_floor < 0 || R.cost < 0.5 * floor_cost)) {
        solver_floor = std::max(0.0, o.resolution(R.x, R.cost));
        floor_cost = R.cost;
        R.resolution = solver_floor;
      }
      lambda *= o.lambda_up;
      if (lambda > o.max_lambda) break;
    }
    if (stop) {
      if (accepted) ++it;
      break;
    }
    if (!accepted) {
      R.converged = true;
      R.stopped = Termination::kLocalMinimum, R.termination = to_string(R.stopped);
      break;
    }
  }
  R.iterations = it;
  return R;
}

Covariance covariance_from_jacobian(const Eigen::MatrixXd& J, double s2, double rcond) {
  Covariance c;
  const Eigen::Index n = J.cols();
  c.cov = Eigen::MatrixXd::Zero(n, n);
  if (n == 0) {
    c.full_rank = true;
    return c;
  }
  Eigen::VectorXd sv;
  Eigen::MatrixXd V;
  if (n <= 48 || J.rows() < n) {  // (a few columns: the SVD of J itself, as fast)
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
    sv = svd.singularValues();
    V = svd.matrixV();
  } else {  // many columns, each row touching few: the SVD of J's R factor
    std::vector<Eigen::Index> perm;
    const Eigen::MatrixXd R = r_factor(J, &perm);
    Eigen::BDCSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeThinV);
    sv = svd.singularValues();
    V.resize(n, sv.size());
    for (Eigen::Index i = 0; i < n; ++i) V.row(perm[i]) = svd.matrixV().row(i);
  }
  const double smax = sv.size() ? sv(0) : 0.0;
  for (Eigen::Index k = 0; k < sv.size(); ++k)
    if (smax > 0 && sv(k) > rcond * smax) ++c.rank;
  if (c.rank > 0) {
    const Eigen::MatrixXd Vr = V.leftCols(c.rank);
    const Eigen::VectorXd w = (s2 / sv.head(c.rank).array().square()).matrix();
    c.cov = Vr * w.asDiagonal() * Vr.transpose();
  }
  c.full_rank = c.rank == n;
  for (Eigen::Index k = c.rank; k < n; ++k)
    for (Eigen::Index i = 0; i < n; ++i)
      if (k < V.cols() && std::abs(V(i, k)) > 1e-6) c.cov(i, i) = std::numeric_limits<double>::infinity();
  if (sv.size() < n)  // fewer residuals than parameters: the rest is unidentified too
    for (Eigen::Index i = 0; i < n; ++i) c.cov(i, i) = std::numeric_limits<double>::infinity();
  return c;
}

}  // namespace nomoto
