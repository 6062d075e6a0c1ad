// The copter's motors as hardware has them (the realistic profile): a commanded torque reaches its
// joint through a first-order lag (the drive's current loop and update rate), limited by the
// motor's torque-speed line, after one control period of computation delay (closed_loop's caller
// holds the command back). The rotor's own inertia and drag are in the plant already, so the
// propeller's speed responds with the time constant they give; what is added here is the drive.
//
// Defaults (docs/CONTROL.md, "The realistic profile"): the thesis gives only the stall torques
// (Appendix A: 2.352 N m twist and tilt, 0.5968 N m propeller, the model file's limits); the rest is
// from comparable hardware:
//  - twist and tilt: a digital servo of 24 kg cm stall torque (the limit) has a no-load speed of
//    about 0.13 s per 60 deg (8 rad/s) and updates its drive at ~300 Hz: a 5 ms lag;
//  - propeller: a brushless motor on a current-controlled ESC: a 2 ms torque lag; its no-load speed
//    is far above hover and is not modelled.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace ttgen::experiments {

struct ActuatorSpec {
  double servo_time_constant_s = 0.005;      // twist and tilt: the torque's first-order lag
  double servo_no_load_speed = 8.0;          // rad/s: where the servo's available torque reaches 0
  double propeller_time_constant_s = 0.002;  // the ESC's torque (current) lag
  int delay_periods = 1;                     // control periods between a measurement and its torque
};

// Wraps a plant (anything with step(q, qd, tau, h)): step() takes the commanded torques, moves the
// drives' torques toward them over h and steps the plant with what the motors can give at the
// joints' speeds. `servo[i]`: coordinate i is a twist or tilt servo; `motor[i]`: it has a motor at
// all (the base's coordinates have none); `limit[i]`: its stall torque.
template <class Plant>
class ActuatedPlant {
 public:
  ActuatedPlant(const Plant& plant, const ActuatorSpec& spec, std::vector<bool> servo, std::vector<bool> motor,
                std::vector<double> limit)
      : plant_(plant), spec_(spec), servo_(std::move(servo)), motor_(std::move(motor)), limit_(std::move(limit)),
        drive_(limit_.size(), 0.0) {}

  // The torques the drives apply now (N m), per coordinate.
  const std::vector<double>& applied() const { return drive_; }

  template <class V>
  void step(V& q, V& qd, const V& command, double h) const {
    V tau = command;
    for (int i = 0; i < static_cast<int>(drive_.size()); ++i) {
      if (!motor_[i]) {
        tau(i) = 0.0;
        continue;
      }
      const double T = servo_[i] ? spec_.servo_time_constant_s : spec_.propeller_time_constant_s;
      double& d = drive_[i];
      d += (command(i) - d) * (T > 0 ? -std::expm1(-h / T) : 1.0);
      tau(i) = available(i, d, qd(i));
    }
    plant_.step(q, qd, tau, h);
  }

 private:
  // The drive's torque within what the motor gives at speed w: the stall torque falls linearly to 0
  // at the no-load speed when the torque drives the motion, and stays the stall torque when it brakes.
  double available(int i, double tau, double w) const {
    const double stall = limit_[i];
    if (!std::isfinite(stall)) return tau;
    double up = stall, down = stall;  // the bounds on +tau and -tau
    if (servo_[i] && spec_.servo_no_load_speed > 0) {
      const double fall = std::clamp(1.0 - std::abs(w) / spec_.servo_no_load_speed, 0.0, 1.0);
      (w > 0 ? up : down) = stall * fall;
    }
    return std::clamp(tau, -down, up);
  }

  const Plant& plant_;
  ActuatorSpec spec_;
  std::vector<bool> servo_, motor_;
  std::vector<double> limit_;
  mutable std::vector<double> drive_;
};

}  // namespace ttgen::experiments
