#pragma once
// The fit's residuals and Jacobian, private to src/ident/.
#include <Eigen/Dense>
#include <vector>

#include "fit_problem.hpp"
#include "sparse_rows.hpp"

namespace nomoto::ident_detail {

/// Residuals (and Jacobian) of all files for model params `mp` (all) and
/// initial states `ics` (n_ic per file). Returns false if a simulation failed.
/// `multiple`: each segment re-initialised from the measured state.
bool evaluate(Problem& P, const std::vector<double>& mp, const std::vector<double>& ics,
              const std::vector<double>& pfv, Eigen::VectorXd* res, Eigen::MatrixXd* jac,
              std::vector<FileFit>* per_file, bool multiple);

}  // namespace nomoto::ident_detail
