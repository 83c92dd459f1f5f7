#pragma once
/// A Nomoto model built from a spec string such as `nomoto1+rudder_bias+cubic_yaw`.
///
/// Base models (Nomoto 1957 sec 1.1-1.3):
///   nomoto1: T r' + r = K delta                                   K [1/s], T [s]
///   nomoto2: T1 T2 r'' + (T1 + T2) r' + r = K delta + K T3 delta' T1, T2, T3 [s]
/// Effects (effect.hpp) add terms; `nomoto1+second_order` is nomoto2 and its
/// parameters are keyed under `nomoto2`.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nomoto/model/effect.hpp"

namespace nomoto {

enum class BaseModel { kNomoto1, kNomoto2 };

/// A block of parameters: the base model or one effect.
struct ParamBlock {
  std::string name;              ///< "nomoto1", "nomoto2" or the effect name
  std::vector<ParamInfo> params;
  const Effect* effect = nullptr;  ///< null for the base block
  size_t offset = 0;             ///< index of the first value in the flat vector
};

class Model {
 public:
  /// Parses a spec; throws std::invalid_argument naming the bad part and the
  /// known names.
  static Model parse(const std::string& spec);

  Model(Model&&) noexcept = default;
  Model& operator=(Model&&) noexcept = default;
  Model(const Model& other);
  Model& operator=(const Model& other);

  const std::string& spec() const { return spec_; }
  BaseModel base() const { return base_; }
  bool second_order() const { return base_ == BaseModel::kNomoto2; }
  const std::vector<ParamBlock>& blocks() const { return blocks_; }
  bool has_effect(const std::string& name) const;
  const std::vector<std::unique_ptr<Effect>>& effects() const { return effects_; }

  /// Number of parameters, and their full names "block.param" in vector order.
  size_t num_params() const { return num_params_; }
  std::vector<std::string> param_names() const;
  /// Index of "block.param" or of a bare base-model name such as "K"; nullopt if absent.
  std::optional<size_t> find_param(const std::string& name) const;
  const ParamInfo& param_info(size_t index) const;
  /// Index of the first parameter with `role` (ParamInfo::role); nullopt if
  /// none has it. The fit and the diagnosis find K, T, p, the bias, the
  /// gear's rate and the delay this way, never by position or by name.
  std::optional<size_t> find_role(ParamRole role) const;
  /// The full name of that parameter ("" if none).
  std::string role_name(ParamRole role) const;

  /// Coefficients of the yaw equation for parameters `p` and signals `s`.
  YawCoefficients coefficients(const std::vector<double>& p, const Signals& s,
                               const ModelContext& ctx) const {
    return coefficients(p.data(), s, ctx);
  }
  YawCoefficients coefficients(const double* p, const Signals& s, const ModelContext& ctx) const;
  /// Sum of the effects' extra yaw terms n(r).
  double yaw_terms(double r, const YawCoefficients& c, const std::vector<double>& p) const {
    return yaw_terms(r, c, p.data());
  }
  double yaw_terms(double r, const YawCoefficients& c, const double* p) const;
  bool has_yaw_terms() const { return has_yaw_terms_; }
  /// The rudder angle the hull responds to (the effects' rudder_map()s in
  /// turn; delta itself where there is none).
  double effective_rudder(double delta, const double* p) const {
    return has_rudder_map_ ? apply_rudder_maps(delta, p) : delta;
  }
  bool has_rudder_map() const { return has_rudder_map_; }
  /// Whether some effect adds a time-dependent forcing (Effect::force).
  bool has_forcing() const { return has_forcing_; }

  /// The yaw equation in state form, so that delta' is never differentiated:
  ///   y = [psi, r] (nomoto1) or [psi, r, z] (nomoto2), z = r' - K T3 (delta + b)/(T1 T2);
  ///   delta here is the effective rudder (effective_rudder()) of the rudder angle passed;
  ///   psi' = r;  nomoto1: T r' = K (delta + b) - r - p r^3 - n(r)
  ///   nomoto2: r' = z + K T3 (delta + b)/(T1 T2),  T1 T2 z' = K (delta + b) - r - p r^3 - n(r) - (T1 + T2) r'
  /// Writes ydot[0..num_states()).
  void yaw_rhs(const YawCoefficients& c, const double* p, double delta, const double* y, double* ydot) const;
  /// z of a nomoto2 state with yaw acceleration rdot under rudder delta.
  double z_of(const YawCoefficients& c, const double* p, double delta, double rdot) const {
    return rdot - c.K * c.T3 * (effective_rudder(delta, p) + c.bias_rad) / (c.T1 * c.T2);
  }
  int num_states() const { return second_order() ? 3 : 2; }
  double sensor_delay_s(const std::vector<double>& p) const;
  double rudder_rate_limit_radps(const std::vector<double>& p) const;
  bool needs_speed() const;

  /// Checks every parameter against its range and the model's structural
  /// rules (abs(T1) >= abs(T2); K > 0, T > 0 unless allow_unstable). Returns
  /// an empty string when valid, else a message naming the field, the value
  /// and the allowed range.
  std::string check(const std::vector<double>& p, bool allow_unstable) const;

 private:
  Model() = default;
  void build_blocks();

  std::string spec_;
  BaseModel base_ = BaseModel::kNomoto1;
  std::vector<std::unique_ptr<Effect>> effects_;
  std::vector<ParamBlock> blocks_;
  size_t num_params_ = 0;
  bool has_yaw_terms_ = false;
  bool has_forcing_ = false;
  bool has_rudder_map_ = false;
  double apply_rudder_maps(double delta, const double* p) const;
};

}  // namespace nomoto
