#pragma once
/// The watch's detector: the identified model run beside the ship on the
/// measured rudder, re-anchored on the measured heading and yaw rate by a
/// Kalman filter on the model's linearised state, and a sequential change
/// test on what the measurements then say that the model does not.
///
/// The filter (Eigen): the model's yaw equation linearised at r = 0, delta = 0
/// (Model::yaw_rhs, central differences: any effect the model holds, its
/// bias as a constant input), discretised exactly for a rudder held over a
/// sample (the matrix exponential of the augmented system); process noise a
/// white equivalent rudder angle, measurement noise the heading's (and yaw
/// rate's) noise; the steady-state gain.
///
/// The test: for each change it looks for (a candidate: the base model's K,
/// a rudder bias, a sensor delay) the signature of that change in the
/// filter's innovations (the innovations' sensitivity to the candidate's
/// parameter, propagated through the filter), and the score w' S^-1 nu of
/// each sample, summed over blocks. On a warm-up window the blocks' mean,
/// covariance and lag-one autocorrelation are measured (the seaway the
/// innovations show), and every later block's scores are whitened by them.
/// Each whitened score feeds a two-sided CUSUM (reference k), whose
/// threshold h is set by Siegmund's approximation of its in-control average
/// run length, ARL0 = (exp(2kb) - 2kb - 1) / (2k^2), b = h + 1.166, so that
/// all the one-sided tests together give the false-alarm rate asked for.
/// No files, no clock, no LCM: it can run in a process.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nomoto/model/model.hpp"

namespace nomoto {

struct WatchOptions {
  double false_alarms_per_day = 1.0;  ///< of the whole test, at sea time
  double settle_s = 60.0;    ///< from the start (and after a new model): the filter settles, no score is used
  double warm_up_s = 1200.0;  ///< the seaway's statistics from settle_s to here (from the start)
  double block_s = 10.0;     ///< the scores are summed over blocks of this length
  double cusum_k = 0.5;      ///< the CUSUM's reference value, in whitened block units
  /// The filter's process noise: a white equivalent rudder angle of this
  /// standard deviation per sample [deg]. The measurement noise: the given
  /// heading (yaw-rate) noise, else each signal's white-noise level
  /// measured on the first settle_s of the recording.
  double process_noise_deg = 0.5;
  double heading_noise_deg = 0.0, yaw_rate_noise_degps = 0.0;
  /// Naming: the window since the change is at least this long (the alarm
  /// waits for it) and at most max_window_s.
  double min_window_s = 45.0, max_window_s = 300.0;
  /// A change the window's fits do not name yet is tried again every
  /// retry_s on the longer window, until it is this long (then: unexplained).
  double name_by_s = 120.0, retry_s = 15.0;
  /// A candidate names the change when its fit lowers the window's cost
  /// (the fit's weighted squares of heading and yaw rate) by this fraction
  /// against the model as it was, the next candidate's cost is above its own
  /// by `margin` of it, its parameter's interval excludes the value it had
  /// (or its effect's null value) and the value is one a ship can take.
  double explains = 0.1, margin = 0.05;
  /// A named change is confirmed on the window from its start to this long
  /// after it (its parameter fitted again there), and the watch goes on
  /// from the confirmed value.
  double confirm_s = 240.0;
  /// The window's fits start from the filter's state at its first sample;
  /// anchored: held there (else estimated from it, the default: the
  /// filter's state a few seconds into a change has begun to follow it).
  bool anchored_start = false;
  /// The test looks for a sensor delay's signature too (its score's mean
  /// in a seaway is not steady enough: off, a delay is then found only
  /// where it moves the other directions' scores).
  bool delay_direction = false;
};

/// One change the watch looks for and names: the model with one parameter
/// free (the base model's K: effect = the base's name; an effect added at
/// its null value, or the model's own: effect = its name).
struct Candidate {
  std::string effect;           ///< "nomoto2", "rudder_bias", "sensor_delay"
  std::string spec;             ///< the model with the candidate's effect
  std::vector<double> params;   ///< its parameters, the model's values, the effect's at its null value
  size_t free = 0;              ///< the parameter the change moves
};

/// The candidates of a model (spec, params): its K, a rudder_bias and a
/// sensor_delay where the catalog has them (each added at its null value
/// unless the model holds it).
std::vector<Candidate> candidates(const std::string& spec, const std::vector<double>& params);

/// The CUSUM's threshold h for a false-alarm rate: `tests` one-sided
/// CUSUMs with reference k, on blocks of block_s seconds (Siegmund).
double cusum_threshold(double false_alarms_per_day, double k, int tests, double block_s);
/// Siegmund's in-control average run length (blocks) of one one-sided CUSUM.
double cusum_arl0(double h, double k);

struct DetectorStep {
  bool alarm = false;      ///< the statistic crossed the threshold at this sample
  bool ready = false;      ///< past the warm-up: the test is on
  double statistic = 0.0;  ///< the largest of the CUSUMs (0 before the warm-up)
  double began_s = 0.0;    ///< with an alarm: the change's start (the alarming CUSUM's last zero)
  std::string direction;   ///< with an alarm: the candidate whose CUSUM crossed
};

class Detector {
 public:
  /// The model to watch; `yaw_rate`: the yaw rate is measured. Throws
  /// std::invalid_argument naming the model if it cannot be linearised.
  Detector(const std::string& spec, const std::vector<double>& params, const WatchOptions& options,
           bool yaw_rate, double speed_mps);
  ~Detector();
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;

  /// One sample, in time order: heading [deg], yaw rate [deg/s] (ignored
  /// without one), the rudder [deg].
  DetectorStep step(double t_s, double heading_deg, double yaw_rate_degps, double rudder_deg);
  /// Goes on with another model (a change named): the filter's state and
  /// the seaway's statistics kept, the CUSUMs restarted after settle_s
  /// (and not before resume_s: a change being confirmed).
  void rebase(const std::string& spec, const std::vector<double>& params, double resume_s = 0.0);
  /// Forgets the seaway's statistics: a new warm-up from t_s (a change the
  /// catalog does not explain becomes the norm).
  void rewarm(double t_s);
  double threshold() const;
  /// The filter's estimate after the last sample: heading [deg] (unwrapped),
  /// yaw rate [deg/s], yaw acceleration [deg/s^2]; NaN before it filters.
  std::array<double, 3> state_deg() const;
  /// The standard error the seaway alone gives a change of `effect`'s
  /// parameter estimated from a window of window_s: the spread of the
  /// estimate sum(score) / sum(information) over the warm-up's windows as
  /// long (at least the scores' long-run spread over a window's
  /// information); NaN before the warm-up or for a direction the test has
  /// not. It widens a fit's interval, which the fit computes as if the sea
  /// were white noise.
  double seaway_se(const std::string& effect, double window_s) const;
  /// The names of the test's directions (the candidates' effects).
  std::vector<std::string> directions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nomoto
