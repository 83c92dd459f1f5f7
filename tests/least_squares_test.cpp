// The one Levenberg-Marquardt of the identification, and its covariance.
#include <gtest/gtest.h>

#include <cmath>

#include "nomoto/ident/least_squares.hpp"

using nomoto::LeastSquaresProblem;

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
  EXPECT_EQ(b.termination, "predicted decrease within the simulation's resolution");
  EXPECT_NEAR(b.x(0), a.x(0), 0.05);  // the same optimum, to what the simulation resolves
  EXPECT_NEAR(b.x(1), a.x(1), 0.02);
}
