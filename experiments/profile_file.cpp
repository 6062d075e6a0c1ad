#include "profile_file.hpp"

#include "model.hpp"  // InputError

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>

namespace ttgen::experiments {

namespace {

// One figure: where it goes, and the smallest value it may take (inclusive or not).
struct Figure {
  std::function<void(double)> set;
  double min;
  bool min_allowed;
  bool integer = false;
};

std::string names(const std::map<std::string, Figure>& figures) {
  std::string s;
  for (const auto& [name, f] : figures) s += (s.empty() ? "" : ", ") + name;
  return s;
}

void read_section(const YAML::Node& node, const std::string& where, const std::map<std::string, Figure>& figures) {
  if (!node) return;
  if (!node.IsMap()) throw InputError(where + ": expected a map of " + names(figures));
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    const auto it = figures.find(key);
    if (it == figures.end()) throw InputError(where + "." + key + ": unknown; expected one of " + names(figures));
    double v = NAN;
    try {
      v = item.second.as<double>();
    } catch (const YAML::Exception&) {
    }
    const Figure& f = it->second;
    const bool in_range = std::isfinite(v) && (f.min_allowed ? v >= f.min : v > f.min) &&
                          (!f.integer || v == std::floor(v));
    if (!in_range)
      throw InputError(where + "." + key + ": expected " + (f.integer ? "an integer" : "a number") +
                       (f.min_allowed ? " >= " : " > ") + std::to_string(static_cast<int>(f.min)));
    f.set(v);
  }
}

}  // namespace

void read_hardware_file(const std::string& path, SensorSpec& s, ActuatorSpec& a) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot read the file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path + ": expected a map with the keys sensors, actuators");
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (key != "sensors" && key != "actuators")
      throw InputError(path + ": " + key + ": unknown; expected sensors or actuators");
  }
  const auto nonneg = [](double& x) { return Figure{[&x](double v) { x = v; }, 0.0, true}; };
  const auto positive = [](double& x) { return Figure{[&x](double v) { x = v; }, 0.0, false}; };
  read_section(root["sensors"], path + ": sensors",
               {{"gyro_noise_density", nonneg(s.gyro_noise_density)},
                {"gyro_bias_walk", nonneg(s.gyro_bias_walk)},
                {"gyro_initial_bias", nonneg(s.gyro_initial_bias)},
                {"accel_noise_density", nonneg(s.accel_noise_density)},
                {"accel_bias_walk", nonneg(s.accel_bias_walk)},
                {"accel_initial_bias", nonneg(s.accel_initial_bias)},
                {"fix_hz", positive(s.fix_hz)},
                {"fix_latency", nonneg(s.fix_latency)},
                {"fix_position_sigma", nonneg(s.fix_position_sigma)},
                {"fix_angle_sigma", nonneg(s.fix_angle_sigma)},
                {"encoder_counts", Figure{[&s](double v) { s.encoder_counts = static_cast<int>(v); }, 1.0, true, true}},
                {"propeller_speed_sigma", nonneg(s.propeller_speed_sigma)},
                {"propeller_speed_step", nonneg(s.propeller_speed_step)}});
  read_section(root["actuators"], path + ": actuators",
               {{"servo_time_constant_s", nonneg(a.servo_time_constant_s)},
                {"servo_no_load_speed", positive(a.servo_no_load_speed)},
                {"propeller_time_constant_s", nonneg(a.propeller_time_constant_s)},
                {"delay_periods", Figure{[&a](double v) { a.delay_periods = static_cast<int>(v); }, 0.0, true, true}}});
  const double ratio = s.rate_hz / s.fix_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1)
    throw InputError(path + ": sensors.fix_hz: expected a divisor of the sensors' " + std::to_string(static_cast<int>(s.rate_hz)) +
                     " Hz");
}

}  // namespace ttgen::experiments
