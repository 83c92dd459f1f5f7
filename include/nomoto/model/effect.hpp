#pragma once
/// The effect interface: one physical effect composable onto a base Nomoto model.
///
/// A new effect is one class in one file: derive from Effect, override the
/// hooks it needs, and register it with NOMOTO_REGISTER_EFFECT(ClassName) in
/// that file. The spec parser, the ship files, the CLI (`--param name.p=v`) and
/// the fit then know it by name().

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace nomoto {

/// One named parameter of a base model or an effect, in the unit of its name
/// (a `_deg` suffix means degrees; otherwise SI).
struct ParamInfo {
  std::string name;
  std::string unit;
  double lower = -std::numeric_limits<double>::infinity();  ///< allowed range,
  double upper = std::numeric_limits<double>::infinity();   ///< inclusive
  double typical = 0.0;  ///< a sensible starting value for a fit
  std::string doc;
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

/// Measured signals an effect may depend on.
struct Signals {
  double speed_mps = std::numeric_limits<double>::quiet_NaN();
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
  /// True for `second_order`, which turns nomoto1 into nomoto2.
  virtual bool makes_second_order() const { return false; }
  /// True when the effect needs the measured speed (`speed_mps`).
  virtual bool needs_speed() const { return false; }
};

using EffectFactory = std::unique_ptr<Effect> (*)();

/// Registers a factory under its effect's name(); returns true.
bool register_effect(EffectFactory factory);
/// Creates a registered effect; throws std::invalid_argument listing the
/// known names when `name` is unknown.
std::unique_ptr<Effect> make_effect(const std::string& name);
/// The registered effect names, sorted.
std::vector<std::string> effect_names();

}  // namespace nomoto

#define NOMOTO_REGISTER_EFFECT(Class)                                  \
  namespace {                                                          \
  const bool kRegistered##Class = ::nomoto::register_effect(           \
      []() -> std::unique_ptr<::nomoto::Effect> {                      \
        return std::make_unique<Class>();                              \
      });                                                              \
  }
