// `ttgen simulate`'s flags, one set for every experiment (simulate.cpp registers them and runs the
// quarter copter's; attitude_simulate.cpp runs the spherical and free copters'), and the checks
// both make of them.
#pragma once

#include "closed_loop.hpp"

#include <string>
#include <vector>

namespace ttgen::experiments {

struct SimulateFlags {
  std::string model = "models/twist_tilt.yaml", variant, experiment, controller, out;
  std::string params = "cad", controller_params = "ideal", controller_rules = "thesis";
  std::string allocation = "thesis";
  std::string plant = "exact", reference = "thesis";
  double plant_hz = 10000.0, controller_hz = 1000.0;
  int monte_carlo = 0;   // the hierarchical controller: runs with the plant's parameters scaled
  double perturb = 0.2;  // their relative spread
  unsigned seed = 1;     // run i's seed is seed + i
  bool noise = false;    // sensor noise (attitude.hpp's SensorNoise)
  std::string profile = "ideal";  // ideal | realistic (attitude.hpp's Options::realistic)
  std::string hardware;           // the realistic profile's sensors and drives (profile_file.hpp)
};

// An InputError naming the flag unless value is one of allowed.
void require_member(const std::string& flag, const std::string& value, const std::vector<std::string>& allowed);
// --plant exact-cad is the exact plant with --params cad (an InputError for another set).
void require_plant_params(const SimulateFlags& f);
// --plant-hz and --controller-hz as LoopRates: positive, the plant's an integer multiple of the
// controller's (an InputError naming the flag otherwise).
LoopRates loop_rates(const SimulateFlags& f);

namespace attitude {
// `ttgen simulate --variant spherical|full --controller hierarchical` (simulate.cpp dispatches here).
int run_cli(const SimulateFlags& f);
}  // namespace attitude

}  // namespace ttgen::experiments
