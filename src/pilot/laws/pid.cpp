// PID course keeping with the derivative on the measured yaw rate and
// ArduPilot-style anti-windup.
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nomoto/core/units.hpp"
#include "nomoto/pilot/law_registry.hpp"
#include "nomoto/pilot/laws.hpp"

namespace nomoto {
namespace {
}

Pid::Pid(double kp, double ki, double kd) : kp_(kp), ki_(ki), kd_(kd) {
  if (!(kp >= 0.0 && ki >= 0.0 && kd >= 0.0)) throw std::invalid_argument("pid: gains must be >= 0");
}

double Pid::update(const LawInput& in) {
  const double step = in.error * in.dt;
  const bool shrinks = (integral_ > 0.0 && step < 0.0) || (integral_ < 0.0 && step > 0.0);
  if (!in.gear_at_limit || shrinks) integral_ += step;
  return -(kp_ * in.error + ki_ * integral_ + kd_ * in.yaw_rate);
}

NOMOTO_REGISTER_LAW(pid, {
    "pid", "PID on the heading error, derivative on the yaw rate, anti-windup at the gear's limit",
    {{"kp", 1.0, "pid: proportional gain [deg/deg]"},
     {"ki", 0.0, "pid: integral gain [1/s]"},
     {"kd", 10.0, "pid: yaw-rate gain [s]"}},
    [](const LawParams& p) -> std::unique_ptr<Law> {
      return std::make_unique<Pid>(p.get("kp"), p.get("ki"), p.get("kd"));
    },
    [](const LawParams& p) {
      std::ostringstream o;
      o << "pid: kp = " << p.get("kp") << ", ki = " << p.get("ki") << " 1/s, kd = " << p.get("kd") << " s";
      return o.str();
    }});

}  // namespace nomoto
