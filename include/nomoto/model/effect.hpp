#pragma once
/// The effect interface: one physical effect composable onto a base Nomoto model.
///
/// A new effect is one class in one file: derive from Effect, override the
/// hooks it needs, and register it with NOMOTO_REGISTER_EFFECT(ClassName) in
/// that file. The spec parser, the ship files, the CLI (`--param name.p=v`) and
/// the fit then know it by name().

#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <string>
#include <vector>

namespace nomoto {

/// One named parameter of a base model or an effect, in the unit of its name
/// (a `_deg` suffix means degrees; otherwise SI).
/// What a parameter is to the yaw equation, for code that must find one
/// without knowing the model's layout or its effects' names (the fit's
/// Norrbin coordinates, its exact-linear path, the diagnosis's starts):
/// the base model's K, T (T1), T2 and T3, and the effects' parameters the
/// fit treats specially. kNone for every other (a plugin's, mostly).
enum class ParamRole {
  kNone,
  kGain,              ///< K [1/s]
  kTimeConstant,      ///< T of nomoto1, T1 of nomoto2 [s]
  kSecondTimeConstant,  ///< T2 [s]
  kLeadTime,          ///< T3 [s]
  kCubic,             ///< p of T r' + r + p r^3 = K delta [s^2]
  kRudderBias,        ///< an offset of the rudder the ship responds to [deg]
  kRudderRate,        ///< the rate of a gear the fit simulates [deg/s]
  kDelay,             ///< a delay of the measurements [s]
};

struct ParamInfo {
  std::string name;
  std::string unit;
  double lower = -std::numeric_limits<double>::infinity();  ///< allowed range,
  double upper = std::numeric_limits<double>::infinity();   ///< inclusive
  double typical = 0.0;  ///< a sensible starting value for a fit
  std::string doc;
  /// The fit's scale of this parameter (the size of a step that matters);
  /// 0: max(1, |typical|).
  double scale = 0.0;
  /// The value at which the effect vanishes (0 for a bias, a cubic, a delay),
  /// against which the diagnosis tests significance; NaN: none (a rate
  /// limit vanishes only at infinity), then the effect is judged on
  /// validation error alone.
  double null_value = std::numeric_limits<double>::quiet_NaN();
  /// May be estimated per file (each manoeuvre its own value: the neutral
  /// rudder of runs in different wind); the diagnosis tries both forms.
  bool per_file = false;
  /// An angle modulo this (360 for a phase in degrees): a per-file value is
  /// reported wrapped to [0, period), and the value over the files is their
  /// circular mean, never the plain mean (60 and 300 deg are 0, not 180);
  /// NaN: not an angle of that kind (a helm of 0.8 deg is not modulo anything).
  double period = std::numeric_limits<double>::quiet_NaN();
  /// What it is to the yaw equation (ParamRole); kNone: nothing special.
  ParamRole role = ParamRole::kNone;
};

/// What a fit knows about the data before it starts: equation-error
/// estimates of the base model and the size of the signals. Effects take their
/// start values and decide whether the data can test them from it.
struct DataSummary {
  double K0 = 0.05, T0 = 30.0;     ///< equation-error K [1/s] and T [s] of nomoto1
  double bias0_deg = 0.0;          ///< equation-error rudder bias [deg]
  /// The same regression with a cubic yaw term (Norrbin's form
  /// T r' + n1 r + n3 r^3 = K delta, n1 = +-1 decided by the data; written in
  /// nomoto's names: T r' + r + p r^3 = K delta, so an unstable ship has K, T
  /// and p all negative). NaN where the regression cannot tell them.
  double K0_cubic = std::numeric_limits<double>::quiet_NaN();
  double T0_cubic = std::numeric_limits<double>::quiet_NaN();
  double p0_cubic = std::numeric_limits<double>::quiet_NaN();
  double max_abs_yaw_rate_radps = 0.0;
  double max_abs_rudder_rad = 0.0;  ///< largest |delta| recorded (or commanded)
  double sample_s = 0.1;           ///< mean sampling interval [s]
  bool rudder_measured = false;    ///< every file records rudder_deg
  bool rudder_commanded = false;   ///< every file records rudder_cmd_deg
  bool speed = false;              ///< every file records speed_mps
  double speed_loss = 0.0;         ///< largest 1 - U/U0 of any file
  /// The strongest line in the residual of the model being extended (the
  /// diagnosis fills these; NaN in a plain fit): a periodic effect starts there.
  double residual_period_s = std::numeric_limits<double>::quiet_NaN();
  double residual_amplitude_deg = std::numeric_limits<double>::quiet_NaN();
};

/// Coefficients of the yaw equation at one instant, SI units, radians:
///   T1 T2 r'' + (T1 + T2) r' + r + p r^3 + n(r) = K (delta + bias) + K T3 delta'
/// For a first-order model T1 = T, T2 = T3 = 0.
struct YawCoefficients {
  double K = 0.0;
  double T1 = 0.0;
  double T2 = 0.0;
  double T3 = 0.0;
  double p = 0.0;          ///< cubic yaw coefficient [s^2]
  double bias_rad = 0.0;   ///< residual helm [rad]
};

/// Measured signals an effect may depend on, and the time.
struct Signals {
  double speed_mps = std::numeric_limits<double>::quiet_NaN();
  double t_s = 0.0;  ///< time of the record or simulation [s]
};

/// Context fixed for a run or a file: the approach speed U0.
struct ModelContext {
  double approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
};

class Effect {
 public:
  virtual ~Effect() = default;
  /// Registered name, as written in a spec string.
  virtual std::string name() const = 0;
  /// The physics it stands for, with its paper source where there is one.
  virtual std::string physics() const = 0;
  /// Its parameters, in the order of the `p` arrays passed to the hooks.
  virtual std::vector<ParamInfo> params() const = 0;

  /// Adds this effect's terms to the coefficients (first pass, all effects).
  virtual void contribute(YawCoefficients& /*c*/, const double* /*p*/) const {}
  /// Rescales the coefficients with measured signals (second pass).
  virtual void scale(YawCoefficients& /*c*/, const Signals& /*s*/,
                     const ModelContext& /*ctx*/, const double* /*p*/) const {}
  /// Extra yaw-damping term n(r) on the left-hand side [rad/s].
  virtual double yaw_term(double /*r*/, const YawCoefficients& /*c*/,
                          const double* /*p*/) const {
    return 0.0;
  }
  /// Whether yaw_term() is overridden (lets the right-hand side skip it).
  virtual bool has_yaw_term() const { return false; }
  /// Pure transport delay on heading and yaw-rate measurements [s].
  virtual double sensor_delay_s(const double* /*p*/) const { return 0.0; }
  /// Rudder travel-rate limit applied to a commanded rudder [rad/s].
  virtual double rudder_rate_limit_radps(const double* /*p*/) const {
    return std::numeric_limits<double>::infinity();
  }
  /// The rudder angle the hull responds to for a rudder at delta [rad]: a
  /// lift that is not linear in the angle (the default: delta itself). It
  /// acts on the rudder angle (measured, or the gear's), before the bias.
  virtual double rudder_map(double delta_rad, const double* /*p*/) const { return delta_rad; }
  /// Whether rudder_map() is overridden.
  virtual bool has_rudder_map() const { return false; }
  /// True for `second_order`, which turns nomoto1 into nomoto2.
  virtual bool makes_second_order() const { return false; }
  /// True when the effect needs the measured speed (`speed_mps`).
  virtual bool needs_speed() const { return false; }

  /// A time-dependent forcing, as an equivalent rudder angle added to delta
  /// (a wave-induced yaw moment M(t) is the rudder angle M / (K-moment)):
  /// adds to c.bias_rad at time t_s (third pass, after scale()).
  virtual void force(YawCoefficients& /*c*/, double /*t_s*/, const double* /*p*/) const {}
  virtual bool has_forcing() const { return false; }

  /// Start values for a fit, written into p[0..params().size()); the default
  /// is each ParamInfo's typical value.
  virtual void start(const DataSummary& /*d*/, double* p) const {
    const auto ps = params();
    for (size_t i = 0; i < ps.size(); ++i) p[i] = ps[i].typical;
  }
  /// The fit's scale of each parameter (the size of a change that matters);
  /// the default is ParamInfo::scale, or max(1, |typical|) where that is 0.
  virtual void fit_scales(const DataSummary& /*d*/, double* s) const {
    const auto ps = params();
    for (size_t i = 0; i < ps.size(); ++i)
      s[i] = ps[i].scale > 0.0 ? ps[i].scale : (std::abs(ps[i].typical) > 1.0 ? std::abs(ps[i].typical) : 1.0);
  }
  /// Start values of the base model's K and T (nomoto2: T1) that this effect
  /// implies, overriding the linear regression's; left unchanged: none. The
  /// cubic takes them from the Norrbin regression, whose sign of the linear
  /// term is the data's (a course-unstable ship starts unstable). The
  /// diagnosis fits such a candidate from these too, beside the smaller
  /// model's estimate.
  virtual void base_start(const DataSummary& /*d*/, double* /*K*/, double* /*T*/) const {}
  /// Further start values where one start is known to stick (a rate limit, a
  /// delay): the diagnosis fits from each and keeps the best.
  virtual std::vector<std::vector<double>> more_starts(const DataSummary& /*d*/) const { return {}; }
  /// Why the data cannot test this effect (empty: they can).
  virtual std::string untestable(const DataSummary& /*d*/) const { return {}; }
  /// How many free parameters the effect adds to a model (parsimony).
  virtual size_t added_parameters() const { return params().size(); }
  /// Effects whose fits these data may not tell from this one, with why.
  virtual std::vector<std::pair<std::string, std::string>> look_alikes() const { return {}; }
  /// Effects this one holds as a special case (at its parameters' null
  /// values: the propeller race at a = 0 is speed_dependence). A model holds
  /// one or the other; the diagnosis's candidate with this effect replaces
  /// them, and does not offer them once this one is in the model.
  virtual std::vector<std::string> generalises() const { return {}; }
  /// Whether the model it is added to is its special case (at its
  /// parameters' null values, or a rate limit at infinity): then a fit that
  /// is worse than the smaller model's is a failed fit. Indices rescaled by
  /// the measured speed are another model, not an extension: no value of
  /// their parameters gives the constant indices back, and worse is a result.
  virtual bool extends_parent() const { return !needs_speed(); }
};

/// Whether `e` holds the effect named `other` as a special case (Effect::generalises).
inline bool holds_special_case(const Effect& e, const std::string& other) {
  for (const auto& g : e.generalises())
    if (g == other) return true;
  return false;
}

using EffectFactory = std::unique_ptr<Effect> (*)();

/// The version of this interface a plugin was compiled against
/// (plugin.hpp); bumped whenever Effect, ParamInfo, DataSummary,
/// YawCoefficients or Signals change layout.
constexpr int kEffectAbiVersion = 7;  // 7: ParamInfo::role

/// Registers a factory under its effect's name(); returns true.
bool register_effect(EffectFactory factory);
/// Creates a registered effect; throws std::invalid_argument listing the
/// known names when `name` is unknown.
std::unique_ptr<Effect> make_effect(const std::string& name);
/// The registered effect names, sorted.
std::vector<std::string> effect_names();
/// The built-in effects (the default catalog of the diagnosis): those
/// registered by nomoto itself, not by a plugin.
std::vector<std::string> builtin_effect_names();
/// Where an effect came from: "built-in" or the plugin's path.
std::string effect_origin(const std::string& name);

}  // namespace nomoto

#define NOMOTO_REGISTER_EFFECT(Class)                                  \
  namespace {                                                          \
  const bool kRegistered##Class = ::nomoto::register_effect(           \
      []() -> std::unique_ptr<::nomoto::Effect> {                      \
        return std::make_unique<Class>();                              \
      });                                                              \
  }
