#pragma once
/// A model with fixed parameters against recordings it was not fitted to
/// (MATLAB's `compare`, for ship steering): each file's initial state
/// (heading offset, yaw rate, yaw acceleration) is estimated, the parameters
/// are not; the whole-run simulation is judged per file and per manoeuvre
/// segment.
///
///   fit %  = 100 (1 - |psi - psi_model| / |psi - mean(psi)|)   (NRMSE fit, 100 = perfect)
///
/// Segments follow the rudder, measured from where it stood at the start (a
/// real ship's neutral rudder is off zero): the stretch before the helm;
/// each half-cycle of a zigzag (from one rudder reversal to the next); for a
/// turn its transient (from the start of helm until the yaw rate is within
/// 10 % of its value at the end of the helm) and its steady part; and, where
/// the rudder is brought back to where it stood, the rest of the record
/// ("rudder released": the ship's own stability shows there).

#include <string>
#include <vector>

#include "nomoto/ident/fit.hpp"
#include "nomoto/model/time_series.hpp"

namespace nomoto {

/// The kind of a manoeuvre segment (to_string: the JSON's and the report's word).
enum class SegmentKind { kNoHelm, kBeforeHelm, kHalfCycle, kTransient, kSteady, kRudderReleased };
/// "no helm", "before helm", "half-cycle", "transient", "steady", "rudder released".
const char* to_string(SegmentKind k);

/// What the diagnosis says of a segment of the final model (verdict in words).
enum class SegmentVerdict { kNone, kExplained, kBeyondNomoto, kNotExplained };

struct SegmentError {
  SegmentKind kind = SegmentKind::kNoHelm;
  double t0_s = NAN, t1_s = NAN;
  double rms_heading_deg = NAN, max_heading_deg = NAN;
  size_t samples = 0;
  /// The largest speed loss in it, 1 - U/U0 (U0: TimeSeries::approach_speed_mps; NaN without speed).
  double speed_loss = NAN;
  /// The diagnosis's verdict on the final model here (empty elsewhere).
  std::string verdict;
  SegmentVerdict verdict_class = SegmentVerdict::kNone;
};

struct FileComparison {
  std::string file;
  size_t samples = 0;
  double rms_heading_deg = NAN;  ///< whole-run simulation
  double max_heading_deg = NAN;  ///< largest |error|
  double fit_percent = NAN;      ///< NRMSE fit
  double psi0_deg = NAN, r0_degps = NAN;  ///< estimated initial state
  std::vector<SegmentError> segments;
  std::vector<double> t_s, measured_heading_deg, model_heading_deg;  ///< for plots
};

struct Comparison {
  std::string model;                 ///< spec
  std::vector<std::string> names;    ///< full parameter names
  std::vector<double> params;
  std::vector<FileComparison> files;
  double rms_heading_deg = NAN;      ///< pooled over every sample of every file
  bool ok = false;                   ///< false: the simulation diverged on some file
  std::string note;                  ///< why not, if not
};

/// Throws std::invalid_argument for an unusable file or a parameter vector of
/// the wrong size for `spec`.
/// Parameters named in `per_file` (full names) are estimated for each file,
/// like its initial state; the others are held at `params`.
Comparison compare_model(const std::vector<TimeSeries>& files, const std::string& spec,
                         const std::vector<double>& params, const std::vector<std::string>& per_file = {});

/// The manoeuvre segments of a record, from its rudder (measured, else commanded).
std::vector<SegmentError> manoeuvre_segments(const TimeSeries& ts);

}  // namespace nomoto
