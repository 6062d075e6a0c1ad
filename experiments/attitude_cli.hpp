// The attitude experiments' command (attitude_simulate.cpp), for simulate.cpp's dispatch.
#pragma once

#include <string>

namespace ttgen::experiments::attitude {

// `ttgen simulate --variant spherical ... --controller hierarchical` (simulate.cpp dispatches here).
struct CliFlags {
  std::string model, variant, experiment, controller, out, plant, reference, params, controller_params;
  std::string controller_rules = "thesis", allocation = "thesis";
  double plant_hz = 10000.0, controller_hz = 1000.0;
  int monte_carlo = 0;   // --variant full: runs with the plant's parameters scaled
  double perturb = 0.2;  // their relative spread
  unsigned seed = 1;     // run i's seed is seed + i
  bool noise = false;    // sensor noise (attitude.hpp's SensorNoise)
};
int run_cli(const CliFlags& f);

}  // namespace ttgen::experiments::attitude
