// Speed of the generated code (per function, and M + C qd + g together) against MuJoCo's own
// computation of the same quantities, of the derivation itself (derive + check + emit), and of one
// step of the free copter's hierarchical controller.
//   build/bench_dynamics                      (Google Benchmark; --benchmark_filter=... to select)
#include "attitude.hpp"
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

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>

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

// The fused functions against MuJoCo on 256 random states, cycled (one state per iteration, so
// neither side sees one fixed state). Ratios: scripts/bench-ratios.
constexpr int kStates = 256;

struct Sample {
  double q[N], qd[N], qdd[N], tau[N];
};

const std::vector<Sample>& samples() {
  static const std::vector<Sample> s = [] {
    std::mt19937 rng(20261216);
    std::uniform_real_distribution<double> u(-1, 1), spin(200, 400);
    std::vector<Sample> v(kStates);
    for (Sample& x : v)
      for (int k = 0; k < N; ++k) {
        const bool propeller = k >= 6 && (k - 6) % 3 == 2;
        x.q[k] = u(rng);
        x.qd[k] = propeller ? spin(rng) * (((k - 6) / 3) % 2 ? -1 : 1) : u(rng);
        x.qdd[k] = 5 * u(rng);
        x.tau[k] = u(rng);
      }
    return v;
  }();
  return s;
}

template <class G>
void BM_dynamics(benchmark::State& st) {
  const auto& s = samples();
  double M[N * N], bias[N];
  size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ % kStates];
    G::dynamics(x.q, x.qd, M, bias);
    benchmark::DoNotOptimize(M);
    benchmark::DoNotOptimize(bias);
    benchmark::ClobberMemory();
  }
}

// The 15 angles' sin and cos of an 18-DOF header, one at a time and as the generated functions
// take them, over an array (the loop the compiler vectorizes).
void BM_sin_cos_one_at_a_time(benchmark::State& st) {
  const auto& s = samples();
  double sine[N], cosine[N];
  size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ % kStates];
    for (int k = 3; k < N; ++k) gen::twist_tilt_full_exact_cad::sin_cos(x.q[k], sine[k], cosine[k]);
    benchmark::DoNotOptimize(sine);
    benchmark::DoNotOptimize(cosine);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_sin_cos_one_at_a_time)->Name("sin_cos/15_angles_one_at_a_time(256)");

void BM_sin_cos_array(benchmark::State& st) {
  const auto& s = samples();
  double angles[N - 3], sine[N - 3], cosine[N - 3];
  size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ % kStates];
    for (int k = 3; k < N; ++k) angles[k - 3] = x.q[k];
    gen::twist_tilt_full_exact_cad::sin_cos(angles, sine, cosine);
    benchmark::DoNotOptimize(sine);
    benchmark::DoNotOptimize(cosine);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_sin_cos_array)->Name("sin_cos/15_angles_array(256)");

template <class G>
void BM_inverse_dynamics(benchmark::State& st) {
  const auto& s = samples();
  double tau[N];
  size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ % kStates];
    G::inverse_dynamics(x.q, x.qd, x.qdd, tau);
    benchmark::DoNotOptimize(tau);
    benchmark::ClobberMemory();
  }
}

template <class G>
void BM_forward_dynamics(benchmark::State& st) {
  const auto& s = samples();
  double qdd[N];
  size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ % kStates];
    G::forward_dynamics(x.q, x.qd, x.tau, qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
  }
}

#define FUSED(NS)                                                                                       \
  BENCHMARK(BM_dynamics<gen::NS::Equations>)->Name(#NS "/dynamics");                                    \
  BENCHMARK(BM_inverse_dynamics<gen::NS::Equations>)->Name(#NS "/inverse_dynamics");                    \
  BENCHMARK(BM_forward_dynamics<gen::NS::Equations>)->Name(#NS "/forward_dynamics");

FUSED(twist_tilt_full_exact_cad)
FUSED(twist_tilt_full_exact_ideal)
FUSED(twist_tilt_full_thesis_cad)
FUSED(twist_tilt_full_thesis_ideal)

// MuJoCo on the same 256 states: M + bias (as above), mj_inverse (qacc given), mj_forward
// (qfrc_applied given; the propeller wrenches, which our functions include, are not computed
// for MuJoCo, in its favour).
enum class MujocoCall { MBias, Inverse, Forward };
void BM_mujoco_cycled(benchmark::State& st, const char* params, MujocoCall call) {
  const ttgen::Model model = ttgen::load_model(TTGEN_SOURCE_DIR "/models/twist_tilt.yaml", "full", params);
  std::string error;
  mjModel* m = ttgen::experiments::load_mjcf(ttgen::to_mjcf(model), error);
  if (!m) {
    st.SkipWithError(error.c_str());
    return;
  }
  mjData* d = mj_makeData(m);
  const auto& s = samples();
  double M[N * N];
  size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ % kStates];
    for (int k = 0; k < N; ++k) {
      d->qpos[k] = x.q[k];
      d->qvel[k] = x.qd[k];
    }
    switch (call) {
      case MujocoCall::MBias:
        mj_kinematics(m, d);
        mj_comPos(m, d);
        mj_crb(m, d);
        mj_comVel(m, d);
        mj_rne(m, d, 0, d->qfrc_bias);
        mj_fullM(m, M, d->qM);
        benchmark::DoNotOptimize(M);
        break;
      case MujocoCall::Inverse:
        for (int k = 0; k < N; ++k) d->qacc[k] = x.qdd[k];
        mj_inverse(m, d);
        break;
      case MujocoCall::Forward:
        for (int k = 0; k < N; ++k) d->qfrc_applied[k] = x.tau[k];
        mj_forward(m, d);
        break;
    }
    benchmark::DoNotOptimize(d->qfrc_bias);
    benchmark::DoNotOptimize(d->qacc);
    benchmark::DoNotOptimize(d->qfrc_inverse);
    benchmark::ClobberMemory();
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}
BENCHMARK_CAPTURE(BM_mujoco_cycled, cad_M_bias, "cad", MujocoCall::MBias)->Name("mujoco_full_cad/M+bias(256)");
BENCHMARK_CAPTURE(BM_mujoco_cycled, ideal_M_bias, "ideal", MujocoCall::MBias)->Name("mujoco_full_ideal/M+bias(256)");
BENCHMARK_CAPTURE(BM_mujoco_cycled, cad_inverse, "cad", MujocoCall::Inverse)->Name("mujoco_full_cad/mj_inverse(256)");
BENCHMARK_CAPTURE(BM_mujoco_cycled, ideal_inverse, "ideal", MujocoCall::Inverse)->Name("mujoco_full_ideal/mj_inverse(256)");
BENCHMARK_CAPTURE(BM_mujoco_cycled, cad_forward, "cad", MujocoCall::Forward)->Name("mujoco_full_cad/mj_forward(256)");
BENCHMARK_CAPTURE(BM_mujoco_cycled, ideal_forward, "ideal", MujocoCall::Forward)->Name("mujoco_full_ideal/mj_forward(256)");

// One controller step: compute() of the free copter's HierarchicalController in double on the
// thesis/ideal model, configured as the experiments do (controller_config, `thesis` reference,
// atan IK, 1 kHz), cycling over 64 states near hover around the reference. The states come in
// pairs of opposite position errors, so the LQI integral returns to zero every cycle instead of
// winding up over millions of calls.
void BM_controller_step(benchmark::State& st, ttgen::runtime::ArmIk ik) {
  namespace at = ttgen::experiments::attitude;
  using C = at::Controller<at::FullControlModel>;
  const ttgen::Model model = ttgen::load_model(TTGEN_SOURCE_DIR "/models/twist_tilt.yaml", "full", "ideal");
  const at::Copter copter = at::copter_from_model(model);
  C controller;
  if (!controller.configure(
          at::controller_config<at::FullControlModel>(copter, ttgen::runtime::AttitudeReference::Thesis, 1000.0, ik))) {
    st.SkipWithError("allocation matrix without rank 6");
    return;
  }
  C::BaseReference r;
  const double ref_q[6] = {1.0, 0.5, 1.5, 0.5, 0.1, 0.0}, ref_qd[6] = {0.1, 0.05, 0.0, 0.2, -0.1, 0.0};
  for (int k = 0; k < 6; ++k) r.q[k] = ref_q[k], r.qd[k] = ref_qd[k];
  constexpr int kSteps = 64;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const double hover = std::sqrt(copter.mass * copter.g0 / (4 * copter.c_p));
  std::vector<State> states(kSteps);
  for (int i = 0; i < kSteps / 2; ++i) {
    State& s = states[static_cast<size_t>(i)];
    for (int k = 0; k < N; ++k) {
      const bool propeller = k >= 6 && (k - 6) % 3 == 2;
      s.q[k] = k < 6 ? r.q[k] + u(rng) : u(rng);
      s.qd[k] = propeller ? copter.arms[static_cast<size_t>((k - 6) / 3)].spin * (hover + 50 * u(rng)) : u(rng);
    }
    State& mirror = states[static_cast<size_t>(i + kSteps / 2)];
    mirror = s;
    for (int k = 0; k < 3; ++k) mirror.q[k] = 2 * r.q[k] - s.q[k];  // the opposite position error
  }
  C::Output out;
  size_t i = 0;
  for (auto _ : st) {
    const State& s = states[i++ % kSteps];
    controller.compute(r, s.q, s.qd, out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
}
BENCHMARK_CAPTURE(BM_controller_step, atan, ttgen::runtime::ArmIk::Atan)->Name("controller_step/hierarchical/thesis_ideal(64)");
BENCHMARK_CAPTURE(BM_controller_step, robust, ttgen::runtime::ArmIk::Robust)
    ->Name("controller_step/hierarchical/thesis_ideal/robust(64)");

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
