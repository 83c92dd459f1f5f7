#pragma once
// Why a fit's Levenberg-Marquardt stopped: the one type the solver
// (least_squares.hpp) and the fit's result (fit.hpp) share.

namespace nomoto {

/// Why the Levenberg-Marquardt stopped (LeastSquaresResult::termination says
/// it in words, from to_string).
enum class Termination {
  kUnevaluable,                ///< the residuals cannot be evaluated at the start values
  kMaxIterations,
  kNoFreeParameters,
  kGradient,                   ///< gradient below tolerance
  kPredictedBelowResolution,   ///< predicted decrease below the residual's resolution
  kPredictedWithinSimulation,  ///< predicted decrease within the simulation's resolution
  kDecreaseBelowResolution,    ///< an accepted step's decrease below the residual's resolution
  kLocalMinimum,               ///< no further decrease
};
const char* to_string(Termination t);

}  // namespace nomoto
