// Cost of the state estimator's step on a Cortex-M (free base, 4 arms, float).
#include "state_estimator.hpp"
#include "fw_io.h"

#include <cmath>

#ifndef BASE
#define BASE 6
#endif
using E = ttgen::runtime::StateEstimator<BASE, 4, float>;
static E est;
static E::Readings r;
static float q[E::kSize], qd[E::kSize];
static int tick = 0;

static void readings_at(int k) {
  const float t = 0.001f * static_cast<float>(k);
  r.gyro_B[0] = 0.3f * std::sin(t);
  r.gyro_B[1] = 0.2f;
  r.gyro_B[2] = 0.5f * std::cos(2.0f * t);
  r.specific_force_B[0] = 0.4f;
  r.specific_force_B[1] = -0.2f * std::sin(t);
  r.specific_force_B[2] = 9.8f;
  r.fix = k % 10 == 0;
  r.fix_age = 0.01f;
  r.fix_p_N[0] = 0.1f * t;
  r.fix_p_N[2] = 1.0f;
  ttgen::runtime::rotation::from_euler(0.5f * t, 0.2f * t, 0.1f, r.fix_q_NB);
  for (int i = 0; i < 4; ++i) {
    r.joint_angle[i][0] = 0.1f * std::sin(t + static_cast<float>(i));
    r.joint_angle[i][1] = 0.2f * std::cos(t);
    r.propeller_speed[i] = i % 2 == 0 ? 270.0f : -270.0f;
  }
}

extern "C" {
__attribute__((noinline)) void fw_empty() { __asm__ volatile(""); }
__attribute__((noinline)) void fw_estimator_step() { est.step(r); }
__attribute__((noinline)) void fw_estimate() { est.estimate(q, qd); }
}

static uint32_t measure(void (*f)()) {
  fw_insn_begin();
  f();
  return fw_insn_end();
}

int main() {
  est.configure(ttgen::runtime::EstimatorConfig<float>{});
  readings_at(0);
  if (!est.initialize(r)) return 1;
  for (tick = 1; tick < 201; ++tick) {
    readings_at(tick);
    est.step(r);
  }
  const uint32_t n_empty = measure(fw_empty);
  readings_at(201);  // no fix
  const uint32_t n_step = measure(fw_estimator_step);
  readings_at(210);  // a fix
  const uint32_t n_fix = measure(fw_estimator_step);
  const uint32_t n_estimate = measure(fw_estimate);
  char label[16] = "est.q[00]";
  for (int k = 0; k < E::kSize; ++k) {
    label[6] = char('0' + k / 10);
    label[7] = char('0' + k % 10);
    label[4] = 'q';
    fw_print_f32(label, q[k]);
    fw_print_f32(label, qd[k]);
  }
  fw_print_u32("# empty", n_empty);
  fw_print_u32("# step", n_step);
  fw_print_u32("# step with fix", n_fix);
  fw_print_u32("# estimate", n_estimate);
  return 0;
}
