// The realistic profile's hardware from a file (simulate --hardware FILE): any of the sensors'
// and the drives' figures, the rest at their defaults (sensors.hpp, actuators.hpp).
//
//   sensors:   {gyro_noise_density: 4.9e-5, fix_latency: 0.02, encoder_counts: 16384, ...}
//   actuators: {servo_time_constant_s: 0.01, delay_periods: 2, ...}
#pragma once

#include "actuators.hpp"
#include "sensors.hpp"

#include <string>

namespace ttgen::experiments {

// Overwrites the figures the file gives; an InputError naming the file and the key for an unknown
// key, a value that is not a number, or one out of its range.
void read_hardware_file(const std::string& path, SensorSpec& sensors, ActuatorSpec& actuators);

}  // namespace ttgen::experiments
