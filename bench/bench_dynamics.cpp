// Speed of the generated code (per function, and M + C qd + g together) against MuJoCo's own
// computation of the same quantities, and of the derivation itself (derive + check + emit).
//   build/bench_dynamics                      (Google Benchmark; --benchmark_filter=... to select)
#include "derivation.hpp"
#include "emit.hpp"
#include "mjcf.hpp"
#include "mujoco_model.hpp"
#include "twist_tilt_full_exact_cad.hpp"
#include "twist_tilt_full_exact_ideal.hpp"
#include "twist_tilt_full_thesis_cad.hpp"
#include "twist_tilt_full_thesis_ideal.hpp"

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <fstream>
#include <random>

namespace {

namespace gen = ttgen_generated;
constexpr int N = 18;

struct State {
  double q[N], qd[N];
};

State random_state() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  State s;
  for (int k = 0; k < N; ++k) {
    s.q[k] = u(rng);
    s.qd[k] = (k >= 6 && (k - 6) % 3 == 2) ? 300 * (((k - 6) / 3) % 2 ? -1 : 1) : u(rng);
  }
  return s;
}

template <class G, void (*F)(const double*, const double*, double*)>
void BM_function(benchmark::State& st) {
  const State s = random_state();
  double out[N * N];
  for (auto _ : st) {
    F(s.q, s.qd, out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
}

// M, C qd and g: what a computed-torque controller needs each step.
template <class G>
void BM_M_Cqd_g(benchmark::State& st) {
  const State s = random_state();
  double M[N * N], h[N], g[N];
  for (auto _ : st) {
    G::mass_matrix(s.q, s.qd, M);
    G::coriolis_times_qd(s.q, s.qd, h);
    G::gravity(s.q, s.qd, g);
    benchmark::DoNotOptimize(M);
    benchmark::DoNotOptimize(h);
    benchmark::DoNotOptimize(g);
    benchmark::ClobberMemory();
  }
}

#define FUNCTIONS(NS)                                                                                   \
  BENCHMARK(BM_M_Cqd_g<gen::NS::Equations>)->Name(#NS "/M+Cqd+g");                                      \
  BENCHMARK(BM_function<gen::NS::Equations, gen::NS::mass_matrix<double>>)->Name(#NS "/mass_matrix");   \
  BENCHMARK(BM_function<gen::NS::Equations, gen::NS::coriolis_matrix<double>>)->Name(#NS "/coriolis_matrix"); \
  BENCHMARK(BM_function<gen::NS::Equations, gen::NS::coriolis_times_qd<double>>)->Name(#NS "/coriolis_times_qd"); \
  BENCHMARK(BM_function<gen::NS::Equations, gen::NS::thrust<double>>)->Name(#NS "/thrust");             \
  BENCHMARK(BM_function<gen::NS::Equations, gen::NS::drag<double>>)->Name(#NS "/drag");                 \
  BENCHMARK(BM_function<gen::NS::Equations, gen::NS::gravity<double>>)->Name(#NS "/gravity");

FUNCTIONS(twist_tilt_full_exact_cad)
FUNCTIONS(twist_tilt_full_exact_ideal)
FUNCTIONS(twist_tilt_full_thesis_cad)
FUNCTIONS(twist_tilt_full_thesis_ideal)

// MuJoCo on the same model (MJCF from the same file): positions -> M (dense) and bias forces.
void BM_mujoco_M_bias(benchmark::State& st, const char* params) {
  const ttgen::Model model = ttgen::load_model(TTGEN_SOURCE_DIR "/models/twist_tilt.yaml", "full", params);
  std::string error;
  mjModel* m = ttgen::experiments::load_mjcf(ttgen::to_mjcf(model), error);  // from memory
  if (!m) {
    st.SkipWithError(error.c_str());
    return;
  }
  mjData* d = mj_makeData(m);
  const State s = random_state();
  for (int k = 0; k < N; ++k) {
    d->qpos[k] = s.q[k];
    d->qvel[k] = s.qd[k];
  }
  double M[N * N];
  for (auto _ : st) {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 0, d->qfrc_bias);
    mj_fullM(m, M, d->qM);
    benchmark::DoNotOptimize(M);
    benchmark::DoNotOptimize(d->qfrc_bias);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}
BENCHMARK_CAPTURE(BM_mujoco_M_bias, cad, "cad")->Name("mujoco_full_cad/M+bias");
BENCHMARK_CAPTURE(BM_mujoco_M_bias, ideal, "ideal")->Name("mujoco_full_ideal/M+bias");

// The derivation: load, derive, compile, check and render (no file written).
void BM_derive(benchmark::State& st, const char* variant, const char* rules, const char* params) {
  for (auto _ : st) {
    const ttgen::Model model = ttgen::load_model(TTGEN_SOURCE_DIR "/models/twist_tilt.yaml", variant, params);
    const ttgen::Derivation d = ttgen::derive(model, ttgen::parse_rule_set(rules));
    const ttgen::EmitResult r = ttgen::render(d, {false, TTGEN_SOURCE_DIR "/templates", ""});
    benchmark::DoNotOptimize(r.text.data());
  }
}
BENCHMARK_CAPTURE(BM_derive, full_exact_cad, "full", "exact", "cad")->Name("derive+check+emit/full/exact/cad")->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_derive, full_thesis_cad, "full", "thesis", "cad")->Name("derive+check+emit/full/thesis/cad")->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_derive, full_exact_ideal, "full", "exact", "ideal")->Name("derive+check+emit/full/exact/ideal")->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_derive, full_thesis_ideal, "full", "thesis", "ideal")->Name("derive+check+emit/full/thesis/ideal")->Unit(benchmark::kSecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
