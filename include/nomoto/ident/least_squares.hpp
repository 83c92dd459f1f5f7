#pragma once
/// The one nonlinear least-squares solver of the identification: bounded
/// Levenberg-Marquardt (Marquardt's diagonal scaling, projection onto the
/// bounds), used by the time-domain output-error fit and the frequency-
/// response fit alike, and the covariance of its estimates from the SVD of
/// the Jacobian with a rank check.
///
///   minimise  cost(x) = 1/2 |r(x)|^2   subject to  lower <= x <= upper
///   step:     (J^T J + lambda diag(J^T J)) dx = -J^T r,  x+ = clamp(x + dx)

#include <Eigen/Dense>

#include "nomoto/ident/termination.hpp"
#include <cmath>
#include <functional>
#include <string>

namespace nomoto {

struct LeastSquaresProblem {
  Eigen::VectorXd lower, upper;  ///< bounds on x (size n; +-inf for none)
  /// r(x) and, when J is not null, dr/dx (rows: residuals). Returns false when
  /// x cannot be evaluated (outside the model's domain, a diverged simulation):
  /// the solver then treats the trial as rejected.
  std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J)> evaluate;
};

struct LeastSquaresOptions {
  int max_iterations = 60;
  int max_trials = 5;            ///< rejected trials (lambda raised) per iteration before "local minimum"
  double max_lambda = 1e10;      ///< also stop when lambda exceeds this
  double gradient_tol = 1e-10;   ///< stop when |J^T r|_inf < gradient_tol max(1, cost)
  /// Stop when the step's predicted decrease is below what the residual's own
  /// noise can resolve: max(abs, rel cost) at an iteration's first trial,
  /// max(retry_abs, retry_rel cost) once a trial has failed (0: never).
  double predicted_abs = 0, predicted_rel = 0, predicted_retry_abs = 0, predicted_retry_rel = 0;
  /// Stop after an accepted step that decreased the cost by less than
  /// max(decrease_abs, decrease_rel cost), or moved x by less than step_rel |x|.
  double decrease_abs = 0, decrease_rel = 1e-14, step_rel = 1e-10;
  double lambda0 = 1e-3, lambda_up = 5.0, lambda_down = 3.0;
  /// The cost's own numerical resolution at x (an ODE solver's error: the
  /// cost at its tolerance against a tighter one), asked once, at the first
  /// rejected trial; from then on a predicted decrease below twice it stops
  /// the fit ("within the simulation's resolution") instead of retrying
  /// steps the solver cannot resolve. Unset: none.
  std::function<double(const Eigen::VectorXd& x, double cost)> resolution;
  std::function<void(int iteration, double cost, double lambda)> on_accept;
  std::function<void(int iteration, int trial, double lambda, double predicted)> on_reject;
};


struct LeastSquaresResult {
  bool started = false;      ///< the start values could be evaluated
  Eigen::VectorXd x, r;      ///< estimate and its residuals
  Eigen::MatrixXd J;         ///< Jacobian at x
  double cost = NAN;         ///< 1/2 |r|^2
  int iterations = 0;
  int rejected_trials = 0;
  double resolution = NAN;   ///< the cost's numerical resolution, where it was asked
  bool converged = false;
  Termination stopped = Termination::kUnevaluable;
  std::string termination;  ///< to_string(stopped)
};

LeastSquaresResult levenberg_marquardt(const LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
                                       const LeastSquaresOptions& options = {});

struct Covariance {
  Eigen::MatrixXd cov;  ///< s2 (J^T J)^+ ; +inf on the diagonal of an unidentifiable parameter
  int rank = 0;         ///< numerical rank of J
  bool full_rank = false;
};

/// The covariance s2 (J^T J)^-1 from the SVD of J (never forming the inverse
/// of a singular J^T J): singular values below rcond times the largest are
/// dropped, and a parameter with a component along a dropped direction gets
/// an infinite variance (it cannot be told from the data).
Covariance covariance_from_jacobian(const Eigen::MatrixXd& J, double s2, double rcond = 1e-10);

}  // namespace nomoto
