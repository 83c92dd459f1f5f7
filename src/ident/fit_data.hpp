#pragma once
// The fit's data, private to src/ident/: a recording prepared for the fit
// (radians, the smoothed state, the weights) and what the data say before
// a fit starts (the equation-error starts of DataSummary).
#include <string>
#include <vector>

#include "nomoto/ident/fit.hpp"
#include "nomoto/model/model.hpp"

namespace nomoto::ident_detail {

struct Prepared {
  std::string name;
  std::vector<double> t, psi, r, delta, speed;  // rad, rad/s, rad, m/s
  std::vector<double> psi_s, r_s, rdot_s;       // smoothed measurements
  bool has_r = false, has_speed = false;
  double u0 = NAN;
  double h = NAN;  // the sampling interval when uniform (to 1e-9), else NaN
  double max_abs_delta = 0.0;  // of the input, after smoothing
  double sig_psi = 0, sig_r = 0;
};

/// A recording prepared for a fit of `model`: the input the model is driven
/// by (the command where the fit simulates the gear, else the rudder angle),
/// smoothed where it is noisy, the heading unwrapped, the noise of each
/// measured signal (the residuals' weights). Throws std::invalid_argument
/// naming the file and the column where it cannot be fitted.
Prepared prepare(const TimeSeries& ts, const Model& model, const FitOptions& o);

/// Equation-error starts over all files: r' = a delta + b r + c
/// (T r' + r = K (delta + bias)), and the same with e r^3 (Norrbin's form,
/// the sign of the linear term decided by the data: T r' + r + p r^3 = K delta).
void data_start(const std::vector<Prepared>& files, DataSummary* s);

/// data_start, and what the recordings hold (a measured rudder, a complete
/// command, a speed; the largest speed loss; the sampling interval).
DataSummary summarise(const std::vector<Prepared>& files, const std::vector<TimeSeries>& series);

}  // namespace nomoto::ident_detail
