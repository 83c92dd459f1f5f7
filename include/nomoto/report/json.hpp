#pragma once
/// The JSON forms of the results (what `--json` writes), one to_json per
/// result type, so that every verb and the diagnosis write the same shape.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nomoto/ident/compare.hpp"
#include "nomoto/model/derivatives.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/ident/frequency.hpp"
#include "nomoto/ident/limit_cycle.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/analysis/stability.hpp"
#include "nomoto/io/model_file.hpp"
#include "nomoto/sim/keeping.hpp"

namespace nomoto {

/// A number, or null when it is not finite (JSON has no NaN).
nlohmann::json num_or_null(double v);
/// {"nomoto1": {"K": ..}, "rudder_bias": {"bias_deg": ..}} from full names ("rudder_bias.bias_deg") and values.
nlohmann::json params_by_block(const std::vector<std::string>& names, const std::vector<double>& values);

/// The estimates' covariance: {"names": [...], "matrix": [[...], ...]}, null where there is none.
nlohmann::json covariance_json(const FitResult& r);
nlohmann::json to_json(const FitResult& r);
/// params_by_block of a fit, where a per-file parameter holds its mean and
/// beside it its value in each file as "NAME@FILE" (FILE: the file's name).
nlohmann::json fit_params_json(const FitResult& r, bool errors);
nlohmann::json to_json(const FileFit& f);
/// With length L [m] and speed U [m/s] (both finite) also K' and T'.
nlohmann::json to_json(const ZigzagResult& z, const std::string& file, double length_m = NAN, double speed_mps = NAN);
nlohmann::json to_json(const FrequencyPoint& p);
nlohmann::json to_json(const Indices& ix);
nlohmann::json to_json(const NondimIndices& ix);
/// L/U [s] (NaN if unknown) gives the nondimensional omega'.
nlohmann::json to_json(const DfRoot& r, double L_over_U);
nlohmann::json to_json(const SimulatedCycle& c, double L_over_U);
nlohmann::json to_json(const KStarPoint& k);
/// A manoeuvre segment's errors (its kind, times, RMS and largest heading
/// error, speed loss); the comparison adds its samples, the diagnosis its verdict.
nlohmann::json to_json(const SegmentError& s);
/// The comparison without its time series: per file and per segment errors.
nlohmann::json to_json(const Comparison& c);
/// K' = K L/U and each time constant T' = T U/L of a fit (found by role:
/// K_nd, T_nd (T of nomoto1, T1 of nomoto2), T1_nd, T2_nd, T3_nd), with L, U.
nlohmann::json nondimensional_json(const FitResult& f, double length_m, double speed_mps);
/// Where a compared model came from: its file and kind (fit, diagnosis, ship).
nlohmann::json to_json(const FittedModel& m, const std::string& path);
/// Course keeping (keep): the metrics of one run or of their mean.
nlohmann::json to_json(const KeepMetrics& m);
/// `nomoto stability --json`: the law (in words), the predicted cycles, the
/// simulation judged and where it started, the notes, the agreement.
nlohmann::json to_json(const StabilityReport& r, const std::string& law);
/// The loop's stability (stability): a predicted cycle, the simulated
/// oscillation (period null where none), the agreement between them.
nlohmann::json to_json(const PredictedCycle& c);
nlohmann::json to_json(const SimulatedOscillation& s);
nlohmann::json to_json(const Agreement& a);

/// Writes `j` to `out`: a file, or stdout for "-" (then nothing else goes to
/// stdout). Throws std::runtime_error naming the file if it cannot be written.
void write_json(const nlohmann::json& j, const std::string& out);

}  // namespace nomoto
