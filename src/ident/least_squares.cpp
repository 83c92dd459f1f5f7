#include "nomoto/ident/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nomoto {

LeastSquaresResult levenberg_marquardt(const LeastSquaresProblem& P, const Eigen::VectorXd& x0,
                                       const LeastSquaresOptions& o) {
  LeastSquaresResult R;
  const Eigen::Index n = x0.size();
  auto clamp = [&](Eigen::VectorXd x) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double lo = P.lower.size() ? P.lower(i) : -INFINITY, hi = P.upper.size() ? P.upper(i) : INFINITY;
      x(i) = std::clamp(x(i), lo, hi);
    }
    return x;
  };
  R.x = clamp(x0);
  if (!P.evaluate(R.x, &R.r, n > 0 ? &R.J : nullptr)) {
    R.termination = "the residuals cannot be evaluated at the start values";
    return R;
  }
  R.started = true;
  R.cost = 0.5 * R.r.squaredNorm();
  R.termination = "max iterations";
  if (n == 0) {
    R.converged = true;
    R.termination = "no free parameters";
    return R;
  }
  double lambda = o.lambda0;
  double solver_floor = -1.0, floor_cost = 0.0;  // not asked yet; the cost where it was
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    const Eigen::MatrixXd JtJ = R.J.transpose() * R.J;
    const Eigen::VectorXd g = R.J.transpose() * R.r;
    if (g.lpNorm<Eigen::Infinity>() < o.gradient_tol * std::max(1.0, R.cost)) {
      R.converged = true;
      R.termination = "gradient below tolerance";
      break;
    }
    bool accepted = false, stop = false;
    for (int trial = 0; trial < o.max_trials && !accepted && !stop; ++trial) {
      Eigen::MatrixXd A = JtJ;
      for (Eigen::Index i = 0; i < n; ++i) A(i, i) += lambda * std::max(JtJ(i, i), 1e-12);
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      const double predicted = -(g.dot(step) + 0.5 * step.dot(JtJ * step));
      const double floor = trial == 0 ? std::max(o.predicted_abs, o.predicted_rel * R.cost)
                                      : std::max(o.predicted_retry_abs, o.predicted_retry_rel * R.cost);
      if (floor > 0 && predicted < floor) {
        R.converged = true;
        R.termination = "predicted decrease below the residual's resolution";
        stop = true;
        break;
      }
      if (solver_floor > 0 && R.cost >= 0.5 * floor_cost && predicted < 2.0 * solver_floor) {
        R.converged = true;
        R.termination = "predicted decrease within the simulation's resolution";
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
            R.termination = "cost decrease below the residual's resolution";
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
      R.termination = "no further decrease (local minimum)";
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
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double smax = sv.size() ? sv(0) : 0.0;
  const Eigen::MatrixXd& V = svd.matrixV();
  for (Eigen::Index k = 0; k < sv.size(); ++k) {
    if (smax > 0 && sv(k) > rcond * smax) {
      ++c.rank;
      c.cov += (s2 / (sv(k) * sv(k))) * V.col(k) * V.col(k).transpose();
    }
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
