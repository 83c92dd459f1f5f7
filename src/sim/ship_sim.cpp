#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "nomoto/core/units.hpp"
#include "nomoto/sim/ship_sim.hpp"

namespace nomoto {
namespace {
/// Times closer than this are one time to the integrator (CVODE needs
/// |tout - t| above 2 units in the last place of t; this is some 20 times that).
double time_eps(double t) { return 1e-14 * std::max(1.0, std::abs(t)); }
}  // namespace

ShipSimulator::ShipSimulator(const Ship& ship, const IntegratorOptions& options,
                             const ContinuousRelay* relay)
    : ship_(ship),
      nship_(ship.model.second_order() ? 3 : 2),
      relay_(relay != nullptr),
      relay_state_(relay ? *relay : ContinuousRelay{}) {
  const_coeffs_ = !ship_.model.needs_speed() && !ship_.model.has_forcing();
  c0_ = ship_.model.coefficients(ship_.params, Signals{ship_.speed_mps}, ship_.context());
  const int n = nship_ + ((relay_ && relay_state_.surface.filter) ? 1 : 0);
  y_.assign(n, 0.0);
  ydot_.assign(n, 0.0);
  // the ship's own seaway's higher frequencies: the explicit method of order 5
  // (IntegratorOptions::erk_order); calm, order 3
  IntegratorOptions io = options;
  if (io.method == IntegratorOptions::Method::kErk) io.erk_order = ship.sea.moves() ? 5 : 3;
  integrator_ = make_stepper(*this, n, io);
}

YawCoefficients ShipSimulator::coeffs(double t) const {
  if (const_coeffs_) return c0_;
  // The simulated ship keeps its approach speed; speed_dependence is then the
  // identity. A forcing effect (Effect::force) depends on the time.
  return ship_.model.coefficients(ship_.params, Signals{ship_.speed_mps, t}, ship_.context());
}

int ShipSimulator::rhs(double t, const double* y, double* ydot) {
  ship_.model.yaw_rhs(coeffs(t), ship_.params.data(), delta(t), y, ydot);
  if (relay_ && relay_state_.surface.filter) {
    const double e = y[0] - relay_state_.psi_ref;
    ydot[nship_] = (e - y[nship_]) / (relay_state_.surface.gamma * relay_state_.surface.T_D);
  }
  for (size_t i = 0; i < y_.size(); ++i)
    if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODE retries with a smaller step
  return 0;
}

void ShipSimulator::roots(double /*t*/, const double* y, double* g) {
  double e = y[0] - relay_state_.psi_ref;
  if (relay_state_.surface.filter) e += (relay_state_.surface.gamma - 1.0) * y[nship_];
  g[0] = relay_state_.sign > 0 ? e - relay_state_.surface.psi_star : e + relay_state_.surface.psi_star;
}

void ShipSimulator::start(double t, double psi0, double r0, double rdot0,
                          std::shared_ptr<const RudderSource> rudder) {
  rudder_ = std::move(rudder);
  y_[0] = psi0;
  y_[1] = r0;
  if (nship_ == 3) {
    y_[2] = ship_.model.z_of(coeffs(t), ship_.params.data(), delta(t), rdot0);
  }
  if (relay_ && relay_state_.surface.filter) y_[nship_] = psi0 - relay_state_.psi_ref;  // filter at rest
  state_.t = t;
  exact_ = false;  // (a new state: the integrator restarts from it)
  reinit_here();
  update_state();
}

void ShipSimulator::reinit_here() {
  // A one-step method stopped exactly here goes on from here: the input's
  // kink or new source needs no restart (delta is continuous, so the
  // right-hand side is). A multistep method restarts at each.
  const bool one_step = integrator_->one_step();
  if (!(one_step && exact_)) {
    if (integrator_->num_reinits() > 0 && !one_step) {  // (CVodeReInit zeroes its counters; ERKStepReset does not)
      steps_ += integrator_->num_steps();
      rhs_ += integrator_->num_rhs_evals();
    }
    integrator_->reinit(state_.t, y_.data());
    exact_ = true;
  }
  // A kink within roundoff of now is reached (CVODE refuses a stop time or an
  // output time that close: "tout too close to t0"): the next one counts.
  stop_set_ = rudder_->next_breakpoint(state_.t);
  while (stop_set_ != kNoBreakpoint && stop_set_ - state_.t <= time_eps(state_.t))
    stop_set_ = rudder_->next_breakpoint(stop_set_);
  if (one_step) return;  // (advance_to stops it at each output time and kink)
  if (stop_set_ == kNoBreakpoint) integrator_->clear_stop_time();
  else integrator_->set_stop_time(stop_set_);
}

void ShipSimulator::set_rudder(std::shared_ptr<const RudderSource> rudder) {
  // The state at the current time was reached under the old rudder; the new
  // one acts from now: a discontinuity of the input, so re-initialise here.
  // z is continuous across it; r' jumps by K T3 (delta jump) / (T1 T2).
  rudder_ = std::move(rudder);
  reinit_here();
}

void ShipSimulator::set_params(const std::vector<double>& params) {
  if (params.size() != ship_.params.size())
    throw std::invalid_argument("set_params: " + std::to_string(params.size()) + " values for a model of " +
                                std::to_string(ship_.params.size()));
  ship_.params = params;
  c0_ = ship_.model.coefficients(ship_.params, Signals{ship_.speed_mps}, ship_.context());
  exact_ = false;  // (a new right-hand side: every method restarts here)
  reinit_here();
  update_state();
}

void ShipSimulator::update_state() {
  state_.psi = y_[0];
  state_.r = y_[1];
  rhs(state_.t, y_.data(), ydot_.data());
  state_.rdot = ydot_[1];
}

void ShipSimulator::advance_to(double t) {
  while (state_.t < t) {
    if (t - state_.t <= time_eps(t)) {  // there, to roundoff: CVODE cannot step that far
      state_.t = t;
      break;
    }
    const double tb = stop_set_;
    const bool kink = tb <= t;
    const double tout = kink ? tb : t;
    double tret = state_.t;
    // a one-step method lands on each output time and kink exactly (no
    // interpolation), so that a new rudder there goes on without a restart
    if (integrator_->one_step()) integrator_->set_stop_time(tout);
    const auto res = integrator_->advance(tout, y_.data(), &tret);
    exact_ = integrator_->one_step() && res != Stepper::Result::kRoot;
    state_.t = tret;
    update_state();
    if (!std::isfinite(state_.psi) || std::abs(state_.r) > max_yaw_rate_radps) {
      std::ostringstream o;
      o << "the ship diverged at t = " << tret << " s: yaw rate " << rad_to_deg(state_.r)
        << " deg/s exceeds " << rad_to_deg(max_yaw_rate_radps)
        << " deg/s (a course-unstable ship left uncontrolled?)";
      throw SolverError(o.str(), tret);
    }
    if (res == Stepper::Result::kRoot) {
      if (!on_switch_) throw SolverError("relay switch without a handler", tret);
      relay_state_.sign = -relay_state_.sign;
      on_switch_(tret);  // calls set_rudder(), which re-initialises
      continue;
    }
    if (kink && tret >= tb) reinit_here();  // restart past the rudder's kink
  }
}

}  // namespace nomoto
