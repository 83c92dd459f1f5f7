#pragma once
/// A fitted model to judge on new data: a `nomoto fit --json` file (top-level
/// `model`, `params`), a `diagnosis.json` (schema `nomoto.diagnosis/1`: its
/// `final`), told apart by `schema`, or a ship file (`.toml`).

#include <cmath>
#include <string>
#include <vector>

namespace nomoto {

struct FittedModel {
  std::string spec;            ///< model spec
  std::vector<double> params;  ///< in the spec's parameter order
  std::string kind;            ///< "fit", "diagnosis" or "ship"
  /// Parameters the model estimated per file (full names; `per_file_params`
  /// of the JSON): on new data they are estimated again for each file.
  std::vector<std::string> per_file;
  /// The estimates' covariance (params x params, row-major, the JSON's
  /// `covariance.matrix` in `covariance.names` order, which must be the
  /// spec's); empty where the file has none (a ship file, an older JSON).
  std::vector<double> covariance;
  /// What a diagnosis said of the model (NaN / false where the file says
  /// nothing: a fit's JSON, a ship file): its held-out (else in-sample) heading
  /// error against the heading noise, whether something is left unexplained,
  /// and the campaign's envelope (largest rudder angle and yaw rate).
  double error_deg = NAN, noise_deg = NAN;
  bool unexplained = false;
  double max_abs_rudder_deg = NAN, max_abs_yaw_rate_degps = NAN;
  /// The model does not explain its data to the noise: its error above twice
  /// the heading noise, or something left unexplained. In words, "" if it does.
  std::string model_error_warning() const;
};

/// Throws std::runtime_error naming the file and the missing or bad field.
FittedModel load_fitted_model(const std::string& path);

}  // namespace nomoto
