// The one Levenberg-Marquardt of the identification, and its covariance.
#include <gtest/gtest.h>

#include <cmath>

#include "nomoto/ident/least_squares.hpp"

using nomoto::LeastSquaresProblem;
using nomoto::Termination;

namespace {
/// y = a exp(-b t) sampled at t = 0..19, with a known answer.
LeastSquaresProblem exponential(double a, double b) {
  LeastSquaresProblem p;
  p.evaluate = [a, b](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    r->resize(20);
    if (J) J->resize(20, 2);
    for (int i = 0; i < 20; ++i) {
      const double t = i, e = std::exp(-x(1) * t);
      (*r)(i) = x(0) * e - a * std::exp(-b * t);
      if (J) {
        (*J)(i, 0) = e;
        (*J)(i, 1) = -x(0) * t * e;
      }
    }
    return true;
  };
  return p;
}
}  // namespace

TEST(LeastSquares, ConvergesToTheKnownAnswer) {
  const auto r = nomoto::levenberg_marquardt(exponential(2.0, 0.3), Eigen::Vector2d(1.0, 0.1));
  ASSERT_TRUE(r.converged) << r.termination;
  EXPECT_NEAR(r.x(0), 2.0, 1e-8);
  EXPECT_NEAR(r.x(1), 0.3, 1e-8);
}

TEST(LeastSquares, BoundsAreHonouredByProjection) {
  // the unconstrained answer b = 0.3 lies beyond the bound b <= 0.2: the
  // estimate sits on the bound, never past it
  auto p = exponential(2.0, 0.3);
  p.lower = Eigen::Vector2d(-10, 0.0);
  p.upper = Eigen::Vector2d(10, 0.2);
  bool outside = false;
  auto inner = p.evaluate;
  p.evaluate = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    outside = outside || x(1) > 0.2 || x(1) < 0.0;
    return inner(x, r, J);
  };
  const auto r = nomoto::levenberg_marquardt(p, Eigen::Vector2d(1.0, 0.1));
  EXPECT_FALSE(outside);
  EXPECT_NEAR(r.x(1), 0.2, 1e-12);
}

TEST(LeastSquares, CovarianceIsRankCheckedNotInvertedBlindly) {
  // two columns that are the same: only their sum is identified
  Eigen::MatrixXd J(10, 3);
  for (int i = 0; i < 10; ++i) J.row(i) << 1.0, i, i;
  const auto c = nomoto::covariance_from_jacobian(J, 1.0);
  EXPECT_EQ(c.rank, 2);
  EXPECT_FALSE(c.full_rank);
  EXPECT_TRUE(std::isfinite(c.cov(0, 0)));
  EXPECT_TRUE(std::isinf(c.cov(1, 1)));
  EXPECT_TRUE(std::isinf(c.cov(2, 2)));
  // a well-posed one equals s2 (J^T J)^-1
  Eigen::MatrixXd K(10, 2);
  for (int i = 0; i < 10; ++i) K.row(i) << 1.0, i;
  const auto d = nomoto::covariance_from_jacobian(K, 2.0);
  EXPECT_TRUE(d.full_rank);
  EXPECT_LT((d.cov - 2.0 * (K.transpose() * K).inverse()).norm(), 1e-12);
}

TEST(LeastSquares, AStepWithinTheSimulationsResolutionEndsTheFitInsteadOfRetrying) {
  // A residual computed by an inexact simulation: the exact line fit plus an
  // error that changes irregularly with x (as an ODE solver's does with its
  // step sequence), adding about 0.5 to the cost. Near the optimum the
  // Gauss-Newton step promises less than that and is rejected, again and
  // again; told the resolution, the fit stops at the first such rejection.
  auto make = [](int* evaluations) {
    LeastSquaresProblem p;
    p.evaluate = [evaluations](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
      ++*evaluations;
      r->resize(50);
      if (J) J->resize(50, 2);
      const double h = std::sin(1e7 * x(0)) + std::cos(3e7 * x(1));  // the solver's irregular error
      for (int i = 0; i < 50; ++i) {
        const double t = 0.1 * i, noise = std::sin(7.0 * i);  // the data's own noise
        (*r)(i) = x(0) + x(1) * t - (1.0 + 0.5 * t + noise) + 0.1 * h * std::cos(0.3 * i);
        if (J) (*J)(i, 0) = 1.0, (*J)(i, 1) = t;
      }
      return true;
    };
    return p;
  };
  int plain = 0, told = 0, asked = 0;
  nomoto::LeastSquaresOptions o;
  o.max_iterations = 30;
  const auto a = nomoto::levenberg_marquardt(make(&plain), Eigen::Vector2d(0.0, 0.0), o);
  o.resolution = [&](const Eigen::VectorXd&, double) { ++asked; return 0.5; };
  const auto b = nomoto::levenberg_marquardt(make(&told), Eigen::Vector2d(0.0, 0.0), o);
  EXPECT_GT(a.rejected_trials, b.rejected_trials);
  EXPECT_LT(told, plain);
  EXPECT_EQ(asked, 1);
  EXPECT_TRUE(b.converged);
  EXPECT_EQ(b.stopped, Termination::kPredictedWithinSimulation) << b.termination;
  EXPECT_NEAR(b.x(0), a.x(0), 0.05);  // the same optimum, to what the simulation resolves
  EXPECT_NEAR(b.x(1), a.x(1), 0.02);
}

TEST(LeastSquares, AParameterHeldOnItsBoundLetsTheOthersTakeTheirWholeStep) {
  // y = a u + b v with u and v nearly alike and b >= 0, where the data want
  // b < 0 (as a delay at 0 s wants a negative delay): the optimum in the box
  // is b = 0 and a the one-parameter fit. Clipping the full step left a
  // compensating for the b it could not take: the fit crawled (a model with
  // a sensor delay on its bound: 60 iterations at 0.1 % each, not converged).
  // Held on its bound, b leaves a its own Gauss-Newton step: two iterations.
  const int m = 200;
  Eigen::VectorXd u(m), v(m), y(m);
  for (int i = 0; i < m; ++i) {
    const double t = 0.05 * i;
    u(i) = std::sin(t);
    v(i) = std::sin(t + 0.05);
    y(i) = 2.0 * u(i) - 1.5 * v(i) + 0.01 * std::cos(13.0 * i);
  }
  nomoto::LeastSquaresProblem p;
  p.lower = Eigen::Vector2d(-INFINITY, 0.0);
  p.upper = Eigen::Vector2d(INFINITY, INFINITY);
  p.evaluate = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    *r = x(0) * u + x(1) * v - y;
    if (J) {
      J->resize(m, 2);
      J->col(0) = u;
      J->col(1) = v;
    }
    return true;
  };
  nomoto::LeastSquaresOptions o;
  o.max_iterations = 20;
  o.decrease_rel = 1e-10;
  const auto R = nomoto::levenberg_marquardt(p, Eigen::Vector2d(1.0, 1.0), o);
  const double a_star = u.dot(y) / u.dot(u);  // b on its bound
  EXPECT_TRUE(R.converged) << R.termination;
  EXPECT_LE(R.iterations, 6);
  EXPECT_DOUBLE_EQ(R.x(1), 0.0);
  EXPECT_NEAR(R.x(0), a_star, 1e-6 * std::abs(a_star));
}

namespace {
// A continuity fit's shape: one shared slope a and an offset per segment;
// segment s's rows touch a and its own offset only. 80 segments of 50 rows.
Eigen::MatrixXd segment_jacobian(int segments, int rows, Eigen::VectorXd* y) {
  const int n = segments + 1;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(segments * rows, n);
  y->resize(segments * rows);
  for (int s = 0; s < segments; ++s)
    for (int i = 0; i < rows; ++i) {
      const int k = s * rows + i;
      const double t = 0.1 * i;
      J(k, 0) = t;
      J(k, 1 + s) = 1.0;
      (*y)(k) = 0.7 * t + std::sin(0.3 * s) + 0.05 * std::sin(17.0 * k);
    }
  return J;
}
}  // namespace

TEST(LeastSquares, ManyColumnsEachRowTouchingFewGiveTheDenseCovariance) {
  Eigen::VectorXd y;
  const Eigen::MatrixXd J = segment_jacobian(80, 50, &y);
  const auto c = nomoto::covariance_from_jacobian(J, 2.0);
  const Eigen::MatrixXd dense = 2.0 * (J.transpose() * J).inverse();
  EXPECT_TRUE(c.full_rank);
  EXPECT_EQ(c.rank, 81);
  EXPECT_LT((c.cov - dense).cwiseAbs().maxCoeff(), 1e-9 * dense.cwiseAbs().maxCoeff());
  // a segment whose offset is also another column: both unidentified, the rest not
  Eigen::MatrixXd K(J.rows(), J.cols() + 1);
  K << J, J.col(5);
  const auto d = nomoto::covariance_from_jacobian(K, 2.0);
  EXPECT_FALSE(d.full_rank);
  EXPECT_EQ(d.rank, 81);
  EXPECT_TRUE(std::isinf(d.cov(5, 5)));
  EXPECT_TRUE(std::isinf(d.cov(81, 81)));
  EXPECT_TRUE(std::isfinite(d.cov(0, 0)));
  EXPECT_NEAR(d.cov(0, 0), dense(0, 0), 1e-9 * dense(0, 0));
}

TEST(LeastSquares, ManySegmentsSolveToTheDirectLeastSquares) {
  Eigen::VectorXd y;
  const Eigen::MatrixXd J = segment_jacobian(80, 50, &y);
  nomoto::LeastSquaresProblem p;
  p.evaluate = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* Jo) {
    *r = J * x - y;
    if (Jo) *Jo = J;
    return true;
  };
  const auto R = nomoto::levenberg_marquardt(p, Eigen::VectorXd::Zero(81));
  const Eigen::VectorXd direct = J.colPivHouseholderQr().solve(y);
  EXPECT_TRUE(R.converged) << R.termination;
  EXPECT_LT((R.x - direct).cwiseAbs().maxCoeff(), 1e-6);
}
