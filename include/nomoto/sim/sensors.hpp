#pragma once
/// The measurement path: what the autopilot, the recording and SHIP_STATE see
/// of the ship. One implementation for the in-process loop and the ship
/// process, so both publish the same numbers.
///
/// Today a pure transport delay on heading and yaw rate (the `sensor_delay`
/// effect): the measurement at t is the true state at t - delay, taken from
/// the tick history by cubic Hermite interpolation in psi (psi' = r) and in r
/// (r' = rdot); before the first tick the ship is at its initial state. A
/// seaway's sensor noise (SeaState) is added to the measurement.

#include <random>
#include <vector>

#include "nomoto/model/time_series.hpp"
#include "nomoto/sim/ship_sim.hpp"

namespace nomoto {

class Sensors {
 public:
  /// `noise`: a seaway whose sensor noise is added to each tick's measurement
  /// (the k-th call gets tick k's draw); null for none.
  explicit Sensors(double delay_s = 0.0, std::shared_ptr<const Disturbance> noise = nullptr);
  /// The measurement at the tick time truth.t of the true state `truth`.
  /// Call once per tick, in time order.
  ShipState measure(const ShipState& truth);
  double delay_s() const { return delay_; }
  /// A new delay from the next measurement on (a sensor fault appearing:
  /// LoopOptions::param_changes); the history of the ticks is kept for it.
  void set_delay(double delay_s);

 private:
  ShipState at(double t) const;
  double delay_;
  std::shared_ptr<const Disturbance> noise_;
  long tick_ = 0;
  std::vector<ShipState> history_;
};

/// White instrument noise on a recording, and a compass's wrap.
struct InstrumentNoise {
  double heading_deg = 0.0;     ///< standard deviation added to the heading [deg]
  double yaw_rate_degps = 0.0;  ///< ... to the yaw rate, where recorded [deg/s]
  bool compass = false;         ///< the heading written as a compass reads it, wrapped to [0, 360)
};

/// Adds `n` to the recording `ts` (the loop steered on the true state):
/// N(0, sd) per sample from `gen`, heading before yaw rate, a zero sd drawing
/// nothing, so a seeded generator gives the same recording every time.
void add_instrument_noise(TimeSeries& ts, const InstrumentNoise& n, std::mt19937& gen);

}  // namespace nomoto
