#pragma once
// The fit's reported values and standard errors, private to src/ident/.
#include <Eigen/Dense>
#include <vector>

#include "fit_problem.hpp"

namespace nomoto::ident_detail {

/// Each file's values of the per-file parameters into out->files, and the
/// value over the files into mp (their mean; an angle modulo its period
/// wrapped, and their circular mean).
void per_file_values(const Problem& P, const std::vector<double>& pfv, std::vector<double>* mp, FitResult* out);

/// out->stderr_, fitted_z, stderr_inflation (and, in Norrbin's coordinates,
/// the errors of K, T, p and out->norrbin) from the residual and Jacobian at
/// the estimate mp (the fit's coordinates).
void standard_errors(const Problem& P, const Eigen::VectorXd& res, const Eigen::MatrixXd& J,
                     const std::vector<FileFit>& per_file, const std::vector<double>& mp, FitResult* out);

}  // namespace nomoto::ident_detail
