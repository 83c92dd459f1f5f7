#pragma once
/// The autopilot's step, one implementation for the in-process loop and the
/// autopilot process: the law's input assembled from a measurement (heading
/// error wrapped once to +-pi, yaw rate, time since the previous step, the
/// gear's limit flag), the law evaluated, its output clamped to the gear's
/// +-max. While the output is clamped the law is told the gear is at its limit
/// (anti-windup, ArduPilot AC_PID style). Never reads a clock: the caller
/// passes the ship time of the measurement.

#include <limits>
#include <memory>

#include "nomoto/pilot/laws.hpp"

namespace nomoto {

class Autopilot {
 public:
  /// max_rudder_rad: the gear's saturation; setpoint_rad NaN: the first heading heard.
  Autopilot(std::unique_ptr<Law> law, double max_rudder_rad,
            double setpoint_rad = std::numeric_limits<double>::quiet_NaN());

  /// The rudder command [rad] for a measurement at ship time t [s]: heading
  /// [rad, continuous or wrapped], yaw rate [rad/s], gear limit flag. Throws
  /// std::runtime_error if the law gives a non-finite command.
  double step(double t, double heading, double yaw_rate, bool gear_at_limit);

  void set_setpoint(double setpoint_rad) { setpoint_ = setpoint_rad; }
  double setpoint() const { return setpoint_; }  ///< [rad]; NaN before the first step without one
  double error() const { return error_; }        ///< last wrapped heading error [rad]
  double command() const { return command_; }    ///< last command [rad]
  bool clamped() const { return clamped_; }      ///< the last command hit +-max
  Law& law() { return *law_; }
  void reset();

 private:
  std::unique_ptr<Law> law_;
  double max_rad_, setpoint_;
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
  double error_ = 0.0, command_ = 0.0;
  bool clamped_ = false;
};

}  // namespace nomoto
