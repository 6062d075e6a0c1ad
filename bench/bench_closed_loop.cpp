// The closed loop's speed on equations compiled at run time against the compiled-in headers: the
// free copter's 60 s level-square (--reference full, thesis-ch3/cad controller, exact/cad plant,
// RK4 10 kHz, controller 1 kHz) on the committed headers linked into this program and on the same
// model's equations compiled from models/twist_tilt.yaml into the cache (compiled_equations.hpp).
// Prints one JSON line: the best of --repetitions wall times of each and their ratio.
//
//   build/bench_closed_loop [repetitions]      (scripts/bench-run-time runs it)
#include "attitude.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace at = ttgen::experiments::attitude;
namespace rt = ttgen::runtime;
constexpr int kN = at::kNFull;

template <class Plant, class Gen>
double seconds(const Plant& plant, const Gen& model, const at::Copter& c, double& position_error) {
  const at::Experiment e = at::make_experiment("level-square", false, true);
  at::Options o;
  o.reference = rt::AttitudeReference::Full;
  at::Controller<Gen> controller(model);
  controller.configure(at::controller_config<Gen>(c, o.reference));
  const auto t0 = std::chrono::steady_clock::now();
  const at::ResultN<kN> r = at::simulate(plant, controller, e, c, o);
  position_error = r.metrics.max_position_error;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const ttgen::Model model = ttgen::load_model(TTGEN_SOURCE_DIR "/models/twist_tilt.yaml", "full", "cad");
  const at::Copter c = at::copter_from_model(model);
  const auto eqs = ttgen::experiments::load_compiled_equations({{&model, "thesis-ch3", false}, {&model, "exact", false}});
  at::LoadedModel<kN> control, exact;
  control.eq = eqs[0];
  exact.eq = eqs[1];
  double compiled_in = 1e300, run_time = 1e300, e1 = 0, e2 = 0;
  for (int k = 0; k < repetitions; ++k) {  // alternated, so that a slower spell of the machine hits both
    compiled_in = std::min(compiled_in, seconds(at::FullExactPlant{}, at::FullThesisCh3CadModel{}, c, e1));
    run_time = std::min(run_time, seconds(at::RigidPlant<at::LoadedModel<kN>>{exact}, control, c, e2));
  }
  std::printf("{\"experiment\": \"level-square\", \"repetitions\": %d, \"compiled_in_s\": %.3f, \"run_time_s\": %.3f, "
              "\"ratio\": %.3f, \"same_result\": %s}\n",
              repetitions, compiled_in, run_time, run_time / compiled_in, e1 == e2 ? "true" : "false");
  return e1 == e2 ? 0 : 1;
}
