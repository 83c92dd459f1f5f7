#pragma once
/// The in-process closed loop of Nomoto 1957 Fig. 1: ship + steering gear +
/// autopilot law (or an open-loop helm programme), stepped at a control
/// period. No LCM, no clock: deterministic.
///
/// At each tick k (t = k dt) the loop reads the ship's interpolated state, the
/// law turns the wrapped heading error into a command, the gear takes it, and
/// one CSV row is recorded (rudder_cmd_deg is the law's output; the others are
/// the state at the tick). The integrator re-initialises only where the
/// rudder's motion changes (a new command, arrival at the target).
///
/// Switching::kSampled evaluates the law at the ticks (as the LCM processes
/// do); Switching::kContinuous (hysteresis only) switches the relay at the
/// exact crossing found by CVODE's root-finding.

#include <limits>
#include <memory>
#include <vector>

#include "nomoto/core/units.hpp"
#include "nomoto/model/time_series.hpp"
#include "nomoto/model/limits.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/pilot/programme.hpp"
#include "nomoto/sim/integrator.hpp"

namespace nomoto {

enum class Switching { kSampled, kContinuous };

/// The ship's model parameters changing mid-run (`nomoto run --param-at`): from
/// the first tick at or after t_s the ship sails with `params` (the model's
/// whole vector, in its order), applied at the tick boundary before the
/// tick's measurement, the sensor delay included.
struct ParamChange {
  double t_s = 0.0;
  std::vector<double> params;
};

struct LoopOptions {
  double dt = 0.1;             ///< control period [s]
  double duration_s = 600.0;   ///< rows at 0, dt, ..., duration
  double heading0_deg = 0.0;   ///< initial course
  double yaw_rate0_degps = 0.0;
  double setpoint_deg = std::numeric_limits<double>::quiet_NaN();  ///< default: heading0
  Switching switching = Switching::kSampled;
  IntegratorOptions integrator{IntegratorOptions::Method::kAuto};  ///< kAuto: closed_loop_method
  double max_yaw_rate_degps = rad_to_deg(kDivergedYawRateRadps);  ///< divergence guard
  std::vector<ParamChange> param_changes;  ///< in time order (sampled switching only)
};

struct LoopStats {
  long ticks = 0;
  long steps = 0;
  long rhs_evals = 0;
  long reinits = 0;
  std::string integrator;  ///< the integrator's name ("CVODES Adams", "ARKODE ERK ...")
  std::vector<double> switch_times_s;  ///< rudder command changes (relay switches)
};

struct LoopResult {
  TimeSeries series;  ///< what the instruments recorded (sensor delay and noise included)
  LoopStats stats;
  std::vector<double> true_heading_deg;  ///< the ship's heading at each tick, before the sensors
};

/// The integrator a closed loop under `law` uses when told kAuto: ARKODE's
/// ERK unless the law is a relay (CVODES Adams). The processes' `nomoto run`
/// passes the same choice to nomoto-ship, so that a lockstep run and the
/// in-process run integrate alike.
IntegratorOptions::Method closed_loop_method(const Law& law);

/// The loop's options from the four a run is given (the rest their
/// defaults), checked (validate_loop_options).
LoopOptions loop_options(double dt, double duration_s, double heading0_deg, double setpoint_deg);

/// Throws std::invalid_argument naming the option when the loop's options are
/// out of range (dt <= 0, negative duration, non-finite heading or setpoint).
void validate_loop_options(const LoopOptions& options);

/// Closed loop with a law. Throws std::invalid_argument for bad options and
/// SolverError (naming the time) if the ship diverges or the solver fails.
LoopResult run_law(const Ship& ship, Law& law, const LoopOptions& options);

/// Open loop with a helm programme (checked against the gear's limits).
LoopResult run_programme(const Ship& ship, const Programme& programme, const LoopOptions& options);

/// The ship's seaway as the loop's disturbance and sensor noise (null when calm).
/// The in-process loop and the ship process make it the same way, so both
/// draw the same sea from the same SeaState.
std::shared_ptr<const Disturbance> seaway(const Ship& ship);

/// The gear the ship steers with: the ship's [gear], with the rate of a
/// rudder_rate_limit effect when the model has one.
GearParams effective_gear(const Ship& ship);

}  // namespace nomoto
