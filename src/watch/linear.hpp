#pragma once
// The watch's linear algebra (Eigen, small fixed-capacity matrices: no
// allocation per sample): a model's yaw equation linearised at rest and its
// exact discretisation for a rudder held over a sample.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "nomoto/model/model.hpp"

namespace nomoto::watch_detail {

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;

/// x' = A x + B delta + f0 (rad, s; x the model's state: psi, r[, z]).
struct Linear {
  Mat A;
  Vec B, f0;
};

/// Model::yaw_rhs linearised at x = 0, delta = 0 by central differences
/// (the bias, a forcing at t = 0, in f0). Throws std::invalid_argument
/// naming the spec if it is not finite.
Linear linearise(const Model& m, const std::vector<double>& p, double speed_mps);

/// x+ = Ad x + Bd delta + cd over dt, delta held (the matrix exponential of
/// the augmented system, scaling and squaring).
struct Discrete {
  Mat Ad;
  Vec Bd, cd;
};
Discrete discretise(const Linear& l, double dt);

}  // namespace nomoto::watch_detail
