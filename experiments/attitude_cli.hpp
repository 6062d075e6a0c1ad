// The attitude experiments' command (attitude_simulate.cpp), for simulate.cpp's dispatch.
#pragma once

#include <string>

namespace ttgen::experiments::attitude {

// `ttgen simulate --variant spherical ... --controller hierarchical` (simulate.cpp dispatches here).
struct CliFlags {
  std::string model, variant, experiment, controller, out, plant, reference, params, controller_params;
  std::string controller_rules = "thesis", allocation = "thesis";
  double plant_hz = 10000.0, controller_hz = 1000.0;
};
int run_cli(const CliFlags& f);

}  // namespace ttgen::experiments::attitude
