#pragma once
/// Diagnosis: which physical effect does the model miss? (docs/diagnosis.md)
///
/// The model ladder: fit the base model to all files jointly; then for every
/// effect not yet in the model (and, where an effect declares it, its
/// per-file form) fit the model with it added, starting from the smaller
/// model's estimate (and from the effect's further starts). Every candidate
/// is judged by the same criterion: leave-one-manoeuvre-out validation, the
/// pooled RMS heading error of the whole-run simulation of each held-out file
/// with the parameters fitted to the other files held fixed (only its initial
/// state and its per-file parameters estimated). The best candidate is
/// accepted when
///
///   1. it lowers the validation error by at least `margin` (10 %) of the
///      current model's, and
///   2. the heading error it explains, sqrt(V_cur^2 - V_new^2), is at least
///      the heading noise estimated from the data (an effect smaller than
///      the noise may be statistically visible but is physically negligible:
///      a slow drift of a coloured noise is not a rudder bias), and
///   3. its parameters are significant: the Wald statistic of the effect's
///      parameters against the values at which the effect vanishes
///      (ParamInfo::null_value), with standard errors scaled by the
///      residual's autocorrelation (effective sample size), exceeds the
///      chi-square quantile at `confidence` (99.9 %). An effect with no such
///      parameter (a rate limit, second-order dynamics, speed dependence) is
///      judged on validation error alone.
///
/// Candidates within `margin` of the best validation error cannot be told
/// apart by these data; the one adding fewer free parameters wins. Repeat
/// from the new model until nothing is accepted. The rule is the same for
/// every data set: there are no per-case thresholds.
///
/// Then the final model's residuals are examined: periodogram, windows
/// where the error concentrates, correlation of the residual's rate with
/// candidate regressors, and the residual against the noise level.
///
/// The code is free of I/O: report/diagnosis_json.hpp writes the JSON and
/// apps/ the report.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "nomoto/ident/compare.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/model/time_series.hpp"

namespace nomoto {

struct DiagnoseOptions {
  std::string base = "nomoto1";     ///< nomoto1 or nomoto2
  /// Effects to try; empty: every registered effect (the built-in catalog
  /// plus any loaded plugin).
  std::vector<std::string> effects;
  double margin = 0.10;             ///< relative validation improvement to accept
  double confidence = 0.999;        ///< of the significance test
  int max_steps = 8;                ///< of the ladder
  /// Look-alike ties (two effects a step cannot tell apart) explored as
  /// paths of their own, each run to its end (0: the greedy ladder alone).
  int max_branches = 2;
  FitOptions fit;                   ///< for every fit (starts and per_file are set per candidate)
  /// Stop a candidate's held-out fits once it cannot pass the rule (its
  /// validation error is then reported as a lower bound); false: all of them.
  bool stop_early = true;
  /// Called with one line per candidate judged and per acceptance; may be empty.
  std::function<void(const std::string&)> progress;
  /// Called after every fit and evaluation: how many are done, how many are
  /// planned so far (the current step's candidates at the fits a candidate
  /// took in the step before: an estimate, and later steps are not in it),
  /// and the candidate's label; may be empty. Calls are serialised.
  std::function<void(size_t done, size_t planned, const std::string& model)> on_fit;
};

/// Why a candidate's fit may not be ranked (Evaluation::status says it in words).
enum class FitStatus {
  kOk,
  kNotFitted,          ///< the fit threw (a model that cannot be built on these data)
  kFailedFit,          ///< Levenberg-Marquardt did not converge
  kMultipleShooting,   ///< the fit fell back to multiple shooting: no whole-run error to rank
  kDiverges,           ///< the whole-run simulation diverges
  kUnboundedError,     ///< a parameter's standard error is unbounded: the data do not determine it
  kFitsWorse,          ///< fits worse than the model it extends, which it holds: a failed fit
};

/// What the rule made of a candidate (Evaluation::verdict says it in words).
enum class VerdictClass {
  kNone,
  kBase,             ///< the base model
  kAccepted,         ///< accepted (alone, or with a partner: accepted_together)
  kNotRanked,        ///< its fit may not be ranked (FitStatus)
  kNotBetter,        ///< not `margin` below the current model's validation error
  kBelowNoise,       ///< explains less heading error than the noise
  kVanishes,         ///< its parameters sit where the effect vanishes
  kNotSignificant,   ///< Wald statistic below the chi-square threshold
  kOutranked,        ///< passes the rule, but another validates better
  kTiedMoreParameters,  ///< as good as the chosen one, with more parameters
  kStillNeeded,      ///< backward step: the final model validates `margin` better than it
  kNotWorse,         ///< backward step: not `margin` worse than the final model
};

/// One model judged.
struct Evaluation {
  std::string model;                  ///< spec
  std::string effect;                 ///< the effect this step added ("" for the base)
  std::string form = "shared";        ///< "shared" or "per file"
  std::string label;                  ///< model, with " (bias per file)" where per file
  std::vector<std::string> per_file;  ///< its per-file parameters (full names)
  FitResult fit;                      ///< on all files jointly
  double rms_heading_deg = NAN;       ///< whole-run simulation, all files
  double validation_rms_heading_deg = NAN;  ///< leave-one-out, pooled
  std::vector<double> validation_file_rms_deg;  ///< each held-out file (NaN: not fitted, see below)
  /// The held-out fits stopped once the candidate could no longer pass the
  /// rule: validation_rms_heading_deg is then a lower bound (the files done,
  /// pooled over every file's samples), from validation_files_done files.
  bool validation_stopped = false;
  size_t validation_files_done = 0;
  bool valid = false;                 ///< may be ranked (see status)
  std::string status;                 ///< "ok" or why it may not win
  FitStatus status_kind = FitStatus::kNotFitted;
  size_t added_parameters = 0;
  double wald = NAN, wald_threshold = NAN;  ///< NaN: judged on validation alone
  bool significant = false;
  /// Its parameters sit on their null values (on a bound): the model is its parent's.
  bool vanishes = false;
  bool accepted = false;
  std::string verdict;                ///< why accepted or not, in words
  VerdictClass verdict_class = VerdictClass::kNone;
  int fits = 0;                       ///< fits and evaluations it took
};

struct LadderStep {
  std::string from;                    ///< the model the candidates extend
  double from_validation_rms_deg = NAN;
  std::vector<Evaluation> candidates;
  int accepted = -1;                   ///< index into candidates, -1: none
  /// The backward step after the ladder: its candidates are the final model
  /// smaller (an effect made one value for every file, or left out); one is
  /// accepted when the bigger model does not validate 10 % better.
  bool backward = false;
};

/// The trial that would tell the finalists apart (diagnose(): next_trial).
/// `manoeuvre` names a standard trial ("zigzag 20/20", "turning circle 35 deg",
/// "pull-out 20 deg", "sine 10 deg 60 s", "modified zigzag 5/1") or, where
/// no manoeuvre separates them, the measurement to make ("record the measured
/// rudder angle (rudder_deg)"); `separation_noise` is the finalists' predicted
/// RMS heading difference over it in multiples of the heading noise (the
/// pair least apart, where there are more than two).
struct NextTrial {
  std::string manoeuvre;
  double separation_noise = NAN;
  double duration_s = NAN;
  std::vector<std::string> models;  ///< the finalists' labels it separates
};

struct Untestable {
  std::string effect, reason;
};

struct Indistinguishable {
  std::string a, b;     ///< a: chosen, b: the look-alike
  std::string reason;
};

/// A path through the ladder explored beside the reported one: at `step`
/// (1-based) the look-alike `took` accepted instead of `instead_of`, and
/// the ladder run on from there to its end (its steps and backward step).
struct Branch {
  int step = 0;
  std::string took, instead_of;      ///< the candidates' labels
  std::string final_label;           ///< where that path ended
  double final_validation_rms_deg = NAN;
  int free_parameters = 0;           ///< of its final model
  std::vector<std::string> missing_effects;
  int fits = 0;                      ///< its own, after the point it branched at
  bool chosen = false;               ///< it is the reported path (it validates better)
  std::string why;                   ///< why it was, or was not, chosen
};

/// What a finding is: kPeriodic (a line the manoeuvres do not explain),
/// kManoeuvreHarmonic (a line at a zigzag's own period or a harmonic of it:
/// the model's misfit to the helm), kWindow, kCorrelation, kResidual (RMS
/// against noise), kSensorDrift (the heading drifting against the integrated
/// yaw rate: a sensor's error), kSideFollowingHelm (a per-file helm that
/// takes the rudder's side: a gear's play). to_string: the JSON's word
/// ("periodic", "manoeuvre_harmonic", "window", "correlation", "residual",
/// "sensor_drift", "side_following_helm").
enum class FindingKind { kPeriodic, kManoeuvreHarmonic, kWindow, kCorrelation, kResidual, kSensorDrift, kSideFollowingHelm };
const char* to_string(FindingKind k);

/// Something the final model does not explain.
struct Finding {
  FindingKind kind = FindingKind::kResidual;
  std::string file;     ///< window
  double t0_s = NAN, t1_s = NAN, rms_deg = NAN;          ///< window
  double speed_loss = NAN;  ///< window: the largest 1 - U/U0 in it (NaN: no speed)
  std::string segment;      ///< window: the kind of manoeuvre segment it is in
  double period_s = NAN, amplitude_deg = NAN, power_ratio = NAN;  ///< periodic, manoeuvre_harmonic
  int harmonic = 0;                 ///< manoeuvre_harmonic: k (1: the zigzag's own period)
  double manoeuvre_period_s = NAN;  ///< manoeuvre_harmonic: the zigzag's period (in `file`)
  std::string regressor;                                  ///< correlation
  double correlation = NAN;                               ///< correlation
  double rate_degps = NAN;   ///< sensor_drift: the heading's drift against the integrated yaw rate
  bool significant = false;  ///< periodic and correlation: above the noise rule
  std::string hint;     ///< the physics it suggests, in words
};

struct FileResidual {
  std::string file;
  std::vector<double> t_s, residual_deg;  ///< measured - model (final)
  std::vector<SegmentError> segments;     ///< of the final model
  double rms_deg = NAN, noise_deg = NAN;
};

struct Periodogram {
  std::vector<double> period_s, amplitude_deg;  ///< pooled over the files
  double median_amplitude_deg = NAN;
};

struct Diagnosis {
  std::vector<std::string> inputs;
  Evaluation base;
  std::vector<LadderStep> steps;
  std::vector<std::string> missing_effects;  ///< accepted, in order
  Evaluation final;
  std::vector<Evaluation> accepted_path;     ///< base, then each accepted model
  std::vector<Untestable> untestable;
  std::vector<Indistinguishable> indistinguishable;
  /// The paths explored beside this one (DiagnoseOptions::max_branches);
  /// where one of them won, `steps` are its own and the greedy path is here.
  std::vector<Branch> branches;
  /// The final models these data cannot tell apart, the reported one first
  /// (a look-alike tie's path, the backward step's bigger model, a look-alike
  /// the final model may have absorbed); the reported one alone where the
  /// data decide.
  std::vector<Evaluation> finalists;
  /// Where there is more than one finalist: the trial that separates them
  /// most (empty manoeuvre: one finalist).
  NextTrial next_trial;
  /// Significant periodic lines, windows where the error concentrates, and
  /// a residual above three times the noise; empty when nothing is left.
  std::vector<Finding> unexplained;
  std::vector<Finding> correlations;         ///< every regressor, significant or not
  std::vector<FileResidual> residuals;
  Periodogram periodogram;
  double noise_deg = NAN;                    ///< heading noise estimated from the data
  /// The campaign's envelope: the largest rudder angle and yaw rate any file
  /// reached. A prediction beyond it (imo's 35 deg turn from a campaign that
  /// went to 25 deg) is an extrapolation of the model.
  double max_abs_rudder_deg = NAN, max_abs_yaw_rate_degps = NAN;
  /// Every file records the rudder angle (rudder_deg), not only the command:
  /// without it a lag of the response cannot be put in the gear or the sensors.
  bool rudder_measured = true;
  double residual_rms_deg = NAN;
  std::string stderr_method;
  std::string rule;                          ///< the acceptance rule, in words
  int fits = 0;
  /// One file: nothing to hold out; every "validation" error is the fit's
  /// own (in-sample) error, and the JSON has none (null).
  bool in_sample = false;
};

/// Runs the ladder and the residual analysis. Throws std::invalid_argument
/// for an unusable campaign (check_campaign()).
Diagnosis diagnose(const std::vector<TimeSeries>& files, const DiagnoseOptions& options = {});

/// The reasons a campaign cannot be diagnosed, naming the file and the line
/// (the CSV's line, header = 1) or the reason: fewer than 50 samples, no
/// rudder column, a rudder that never moves, a heading that looks like
/// radians. Throws std::invalid_argument; returns normally if usable.
void check_campaign(const std::vector<TimeSeries>& files);

/// The residual analysis alone, for the final model's whole-run simulation
/// (the files and the model's heading on their samples).
void analyse_residuals(const std::vector<TimeSeries>& files, const FitResult& final_fit, Diagnosis* out);

/// Each file whose heading drifts against its integrated yaw rate by a size
/// that matters (over the record 0.5 deg, three times the noise and five
/// times the scatter), or whose heading's change is off the integrated yaw
/// rate by a scale, adds a kSensorDrift finding: a compass drift, a gyro bias
/// or a sensor's scale, which no effect of the ship makes. Needs out->noise_deg.
void find_sensor_drift(const std::vector<TimeSeries>& files, Diagnosis* out);

/// A per-file residual helm in `fit` that takes the side of the rudder in
/// every one-sided run (three or more turns and pull-outs, to both sides, each
/// helm 3 standard errors and 0.1 deg from zero) adds a kSideFollowingHelm
/// finding: the gear's dead zone or backlash, not a helm.
void find_side_following_helm(const std::vector<TimeSeries>& files, const FitResult& fit, Diagnosis* out);

}  // namespace nomoto
