#pragma once
/// The ship integrated by CVODES, driven by a rudder that is a known,
/// continuous function of time between events (a gear segment under a held
/// command, or a helm programme).
///
/// State (no delta' is ever differentiated):
///   nomoto1: [psi, r]       psi' = r,  T r' = K (delta + b) - r - p r^3 - n(r)
///   nomoto2: [psi, r, z]    z = r' - K T3 (delta + b) / (T1 T2)
///                           psi' = r,  r' = z + K T3 (delta + b) / (T1 T2)
///                           T1 T2 z' = K (delta + b) - r - p r^3 - n(r) - (T1 + T2) r'
/// psi [rad], r [rad/s], delta [rad]. Optionally one more state, the phase-lead
/// filter of a continuous-time relay (Fujino & Motora 1970 eq. 9):
///   x' = (e - x) / (gamma T_D),   e_f = e + (gamma - 1) x  ==  G_D(s) e.
///
/// The integrator runs across control ticks (the tick only reads the
/// interpolated state). It stops at the rudder's kinks and re-initialises
/// there and where the rudder source changes (a new command, a relay switch).

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "nomoto/gear/rudder_source.hpp"
#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/model/disturbance.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/sim/integrator.hpp"

namespace nomoto {

/// A relay switched in continuous time by root-finding on the (filtered)
/// heading error e = psi - psi_ref: with the rudder at +delta* it switches when
/// e_f rises to +psi*, at -delta* when e_f falls to -psi*. Its surface is
/// the law's own (Law::relay_surface).
struct ContinuousRelay {
  RelaySurface surface;
  double psi_ref = 0.0;   ///< [rad]
  int sign = +1;          ///< +1: rudder at +delta*
};

struct ShipState {
  double t = 0.0;
  double psi = 0.0;  ///< heading [rad], continuous (not wrapped)
  double r = 0.0;    ///< yaw rate [rad/s]
  double rdot = 0.0; ///< yaw acceleration [rad/s^2]
};

class ShipSimulator final : public OdeSystem {
 public:
  ShipSimulator(const Ship& ship, const IntegratorOptions& options = {},
                const ContinuousRelay* relay = nullptr);

  /// Starts at time t from heading psi0 [rad], yaw rate r0 [rad/s] and yaw
  /// acceleration rdot0 [rad/s^2] under the given rudder.
  void start(double t, double psi0, double r0, double rdot0, std::shared_ptr<const RudderSource> rudder);
  /// Replaces the rudder from the current time on (re-initialises).
  void set_rudder(std::shared_ptr<const RudderSource> rudder);
  /// The ship's model parameters from the current time on (a change mid-run:
  /// LoopOptions::param_changes), in the model's order; the state (psi, r,
  /// z) is kept and the integrator re-initialised here. Throws
  /// std::invalid_argument for a vector of the wrong size.
  void set_params(const std::vector<double>& params);
  /// Adds a seaway's equivalent rudder angle d(t) to delta in the ship's
  /// equation (null: calm): the ship's own (seaway(ship)), whose motion chose
  /// the explicit method's order at construction. Set before start().
  void set_disturbance(std::shared_ptr<const Disturbance> d) { disturbance_ = std::move(d); }
  /// Called at a relay switch with the switch time; it must call set_rudder().
  using SwitchHandler = std::function<void(double t)>;
  void on_switch(SwitchHandler h) { on_switch_ = std::move(h); }

  /// Integrates to t (> now). Throws SolverError on failure or divergence.
  void advance_to(double t);
  const ShipState& state() const { return state_; }
  ContinuousRelay* relay() { return relay_ ? &relay_state_ : nullptr; }

  long num_steps() const { return steps_ + integrator_->num_steps(); }
  long num_rhs_evals() const { return rhs_ + integrator_->num_rhs_evals(); }
  long num_reinits() const { return integrator_->num_reinits(); }
  /// The integrator's name ("CVODES Adams", "ARKODE ERK ...").
  std::string integrator_name() const { return integrator_->name(); }
  double max_yaw_rate_radps = kDivergedYawRateRadps;  ///< divergence guard

  // OdeSystem
  int rhs(double t, const double* y, double* ydot) override;
  int num_roots() const override { return relay_ ? 1 : 0; }
  void roots(double t, const double* y, double* g) override;

 private:
  void reinit_here();
  void update_state();
  YawCoefficients coeffs(double t) const;

  Ship ship_;
  int nship_;
  bool relay_;
  ContinuousRelay relay_state_;
  YawCoefficients c0_;
  bool const_coeffs_;
  std::shared_ptr<const RudderSource> rudder_;
  std::shared_ptr<const Disturbance> disturbance_;
  double delta(double t) const { return rudder_->angle(t) + (disturbance_ ? disturbance_->total(t) : 0.0); }
  std::unique_ptr<Stepper> integrator_;
  bool exact_ = false;  ///< the one-step integrator holds exactly the state at state_.t (no restart needed there)
  std::vector<double> y_, ydot_;  // (ydot_: update_state's, sized with y_: no allocation a step)
  ShipState state_;
  SwitchHandler on_switch_;
  long steps_ = 0, rhs_ = 0;
  double stop_set_ = -1.0;
};

}  // namespace nomoto
