#include "nomoto/core/units.hpp"
#include "nomoto/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nomoto/gear/steering_gear.hpp"
#include "nomoto/pilot/autopilot.hpp"
#include "nomoto/sim/sensors.hpp"
#include "nomoto/sim/ship_sim.hpp"

namespace nomoto {
namespace {

/// Applies the changes due by tick time t (ParamChange), from `next` on.
void apply_changes(const LoopOptions& o, const Ship& ship, double t, size_t& next, ShipSimulator& sim,
                   Sensors& sensors) {
  for (; next < o.param_changes.size() && o.param_changes[next].t_s <= t + 1e-9 * std::max(1.0, t); ++next) {
    const auto& p = o.param_changes[next].params;
    sim.set_params(p);
    sensors.set_delay(ship.model.sensor_delay_s(p));
  }
}

}  // namespace

void validate_loop_options(const LoopOptions& o) {
  auto bad = [](const std::string& what, double v, const std::string& rule) {
    std::ostringstream m;
    m << what << " = " << v << ": must be " << rule;
    throw std::invalid_argument(m.str());
  };
  if (!(o.dt > 0.0 && std::isfinite(o.dt))) bad("control period dt (--dt)", o.dt, "> 0 s");
  if (!(o.duration_s >= 0.0 && std::isfinite(o.duration_s))) bad("duration (--duration)", o.duration_s, ">= 0 s");
  if (o.duration_s / o.dt > 1e8) bad("duration / dt", o.duration_s / o.dt, "at most 1e8 ticks");
  if (!std::isfinite(o.heading0_deg)) bad("initial heading (--heading0)", o.heading0_deg, "finite");
  if (!std::isnan(o.setpoint_deg) && !std::isfinite(o.setpoint_deg)) bad("setpoint (--setpoint)", o.setpoint_deg, "finite");
  if (!std::isnan(o.setpoint_deg) && std::abs(o.setpoint_deg) > 1e6) bad("setpoint (--setpoint)", o.setpoint_deg, "within +-1e6 deg");
  for (size_t i = 0; i < o.param_changes.size(); ++i) {
    const double t = o.param_changes[i].t_s;
    if (!(t >= 0.0 && std::isfinite(t))) bad("a parameter change's time (--param-at)", t, ">= 0 s");
    if (i > 0 && t < o.param_changes[i - 1].t_s) bad("a parameter change's time (--param-at)", t, "in time order");
  }
  if (!o.param_changes.empty() && o.switching == Switching::kContinuous)
    throw std::invalid_argument("a parameter change mid-run (--param-at) needs sampled switching");
}

namespace {

long num_ticks(const LoopOptions& o) { return std::lround(std::floor(o.duration_s / o.dt + 1e-9)) + 1; }

TimeSeries make_series(const Ship& ship, long n) {
  TimeSeries ts;
  ts.t_s.reserve(n);
  ts.rudder_cmd_deg.reserve(n);
  ts.rudder_deg.reserve(n);
  ts.heading_deg.reserve(n);
  ts.yaw_rate_degps.reserve(n);
  if (std::isfinite(ship.speed_mps)) ts.speed_mps.reserve(n);
  return ts;
}

void push_row(TimeSeries& ts, const Ship& ship, double t, double cmd, double rudder, const ShipState& meas,
              const Disturbance* sea) {
  if (sea) {
    ts.disturbance_deg.push_back(sea->total(t) * kDeg);
    ts.disturbance_wave_deg.push_back(sea->wave(t) * kDeg);
    ts.disturbance_wind_deg.push_back(sea->wind(t) * kDeg);
  }
  ts.t_s.push_back(t);
  ts.rudder_cmd_deg.push_back(cmd * kDeg);
  ts.rudder_deg.push_back(rudder * kDeg);
  ts.heading_deg.push_back(meas.psi * kDeg);
  ts.yaw_rate_degps.push_back(meas.r * kDeg);
  if (std::isfinite(ship.speed_mps)) ts.speed_mps.push_back(ship.speed_mps);
}

void collect(LoopStats& st, const ShipSimulator& sim, long ticks) {
  st.ticks = ticks;
  st.steps = sim.num_steps();
  st.rhs_evals = sim.num_rhs_evals();
  st.reinits = sim.num_reinits();
  st.integrator = sim.integrator_name();
}

/// The options with the integrator resolved: `if_auto` where kAuto was asked.
IntegratorOptions resolved(IntegratorOptions io, IntegratorOptions::Method if_auto) {
  if (io.method == IntegratorOptions::Method::kAuto) io.method = if_auto;
  return io;
}

}  // namespace

LoopOptions loop_options(double dt, double duration_s, double heading0_deg, double setpoint_deg) {
  LoopOptions o;
  o.dt = dt;
  o.duration_s = duration_s;
  o.heading0_deg = heading0_deg;
  o.setpoint_deg = setpoint_deg;
  validate_loop_options(o);
  return o;
}

IntegratorOptions::Method closed_loop_method(const Law& law) {
  return law.relay_surface() ? IntegratorOptions::Method::kAdams : IntegratorOptions::Method::kErk;
}

std::shared_ptr<const Disturbance> seaway(const Ship& ship) {
  return ship.sea.any() ? std::make_shared<const Disturbance>(ship.sea) : nullptr;
}

GearParams effective_gear(const Ship& ship) {
  GearParams g = ship.gear;
  const double rate = ship.model.rudder_rate_limit_radps(ship.params);
  if (std::isfinite(rate)) g.rate_degps = rate * kDeg;
  return g;
}

LoopResult run_law(const Ship& ship, Law& law, const LoopOptions& o) {
  validate_loop_options(o);
  const long n = num_ticks(o);
  const double delay = ship.model.sensor_delay_s(ship.params);
  const double psi0 = o.heading0_deg * kRad;
  const double setpoint = std::isfinite(o.setpoint_deg) ? o.setpoint_deg * kRad : psi0;
  SteeringGear gear(effective_gear(ship));
  LoopResult res;
  res.series = make_series(ship, n);
  const auto sea = seaway(ship);

  if (o.switching == Switching::kContinuous) {
    // the law's own switching surface (Law::relay_surface), switched at the
    // exact crossing by CVODE's root finding instead of at the ticks
    const auto surface = law.relay_surface();
    if (!surface)
      throw std::invalid_argument("continuous switching applies to a relay law (hysteresis), not " + law.name());
    law.reset();
    if (delay > 0.0)
      throw std::invalid_argument("continuous switching cannot see a sensor_delay; use sampled switching");
    ContinuousRelay relay;
    relay.surface = *surface;
    relay.psi_ref = psi0 + wrap_pi(setpoint - psi0);
    relay.sign = +1;
    if (ship.sea.noisy())
      throw std::invalid_argument("continuous switching sees the true heading: sensor noise needs sampled switching");
    // (root finding: CVODES Adams unless another is asked for)
    ShipSimulator sim(ship, resolved(o.integrator, IntegratorOptions::Method::kAdams), &relay);
    sim.set_disturbance(sea);
    sim.max_yaw_rate_radps = o.max_yaw_rate_degps * kRad;
    const double dstar = relay.surface.delta_star;
    sim.on_switch([&](double ts) {
      gear.command(ts, sim.relay()->sign * dstar);
      sim.set_rudder(std::make_shared<SegmentSource>(gear.segment()));
      res.stats.switch_times_s.push_back(ts);
    });
    gear.command(0.0, dstar);
    sim.start(0.0, psi0, o.yaw_rate0_degps * kRad, 0.0, std::make_shared<SegmentSource>(gear.segment()));
    for (long k = 0; k < n; ++k) {
      const double t = k * o.dt;
      if (k > 0) sim.advance_to(t);
      push_row(res.series, ship, t, sim.relay()->sign * dstar, gear.angle(t), sim.state(), sea.get());
      res.true_heading_deg.push_back(sim.state().psi * kDeg);
    }
    collect(res.stats, sim, n);
    return res;
  }

  ShipSimulator sim(ship, resolved(o.integrator, closed_loop_method(law)));
  sim.set_disturbance(sea);
  sim.max_yaw_rate_radps = o.max_yaw_rate_degps * kRad;
  sim.start(0.0, psi0, o.yaw_rate0_degps * kRad, 0.0, std::make_shared<SegmentSource>(gear.segment()));
  Sensors sensors(delay, sea);
  Autopilot pilot(law.clone(), gear.params().max_deg * kRad, setpoint);
  size_t change = 0;
  for (long k = 0; k < n; ++k) {
    const double t = k * o.dt;
    if (k > 0) sim.advance_to(t);
    apply_changes(o, ship, t, change, sim, sensors);
    ShipState truth = sim.state();
    truth.t = t;
    const ShipState meas = sensors.measure(truth);
    const double cmd = pilot.step(t, meas.psi, meas.r, gear.at_limit(t));
    push_row(res.series, ship, t, cmd, gear.angle(t), meas, sea.get());
    res.true_heading_deg.push_back(truth.psi * kDeg);
    if (gear.command(t, cmd)) {
      sim.set_rudder(std::make_shared<SegmentSource>(gear.segment()));
      if (k > 0) res.stats.switch_times_s.push_back(t);
    }
  }
  collect(res.stats, sim, n);
  return res;
}

LoopResult run_programme(const Ship& ship, const Programme& programme, const LoopOptions& o) {
  validate_loop_options(o);
  check_programme(programme, effective_gear(ship));
  const long n = num_ticks(o);
  const double delay = ship.model.sensor_delay_s(ship.params);
  // The programme is the rudder itself: share it without taking ownership.
  std::shared_ptr<const RudderSource> src(std::shared_ptr<const RudderSource>{}, &programme);
  const auto sea = seaway(ship);
  // (a programme's kinks are few: CVODES Adams unless another is asked for)
  ShipSimulator sim(ship, resolved(o.integrator, IntegratorOptions::Method::kAdams));
  sim.set_disturbance(sea);
  sim.max_yaw_rate_radps = o.max_yaw_rate_degps * kRad;
  sim.start(0.0, o.heading0_deg * kRad, o.yaw_rate0_degps * kRad, 0.0, src);
  LoopResult res;
  res.series = make_series(ship, n);
  Sensors sensors(delay, sea);
  size_t change = 0;
  for (long k = 0; k < n; ++k) {
    const double t = k * o.dt;
    if (k > 0) sim.advance_to(t);
    apply_changes(o, ship, t, change, sim, sensors);
    ShipState truth = sim.state();
    truth.t = t;
    const ShipState meas = sensors.measure(truth);
    push_row(res.series, ship, t, programme.command(t), programme.angle(t), meas, sea.get());
    res.true_heading_deg.push_back(truth.psi * kDeg);
  }
  collect(res.stats, sim, n);
  return res;
}

}  // namespace nomoto
