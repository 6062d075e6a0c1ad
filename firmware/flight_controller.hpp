// The free copter's controller step as firmware holds it: HierarchicalController in float on the
// thesis/ideal 18-DOF model (atan IK, `thesis` reference), with the numbers a host design would
// hand it. Shared by tests/firmware_float.cpp (CI, host) and firmware/controller_on_target.cpp
// (Cortex-M under QEMU, scripts/firmware), so both run the same configuration and state.
//
// Where the numbers come from (rounded to 4 significant digits, as a firmware table would hold them):
//  - geometry, c_p, c_t: models/twist_tilt.yaml (ideal), the thesis's four arms at 90 deg: twist
//    axes +x, +y, -x, -y, pivots at l_S = 0.41477 m, spins alternating from +1;
//  - mass: m_B + 4 (m_A + m_S + m_P) = 2.75315 kg (ideal set), g0 = 9.80665 m/s^2;
//  - gains: experiments/attitude.hpp controller_config(), printed once on the host from
//    design_attitude_gains(4) (thesis weights; diagonal to 1e-28) and design_position_gains(mass)
//    divided by the mass: x, y, z kp 5.738, kd 6.153, ki 2.568; psi, theta, phi kp 3.162, kd 3.365;
//    per arm alpha kp 10, kd 4.583, beta kp 100, kd 17.32, gamma kp 0, kd 31.62;
//  - lags and DLS as controller_config() (DLS unused with the atan IK): sigma_eps = 0.2 and
//    lambda = 0.1 of the hover w = m g0 / (4 c_p).
#pragma once

#include "hierarchical_controller.hpp"
#include "twist_tilt_full_thesis_ideal.hpp"

namespace ttgen::firmware {

using FlightModel = ttgen_generated::twist_tilt_full_thesis_ideal::Equations;
using FlightController = runtime::HierarchicalController<FlightModel, 4, float>;

// The thesis's four arms and propellers (any Config of the hierarchical controller in float).
template <class Config>
inline void set_thesis_arms(Config& cfg) {
  // Per arm: twist axis, tilt axis at alpha = 0 (B); the pivot is l_S along the twist axis.
  const float axes[4][2][3] = {{{1, 0, 0}, {0, 1, 0}}, {{0, 1, 0}, {-1, 0, 0}},
                               {{-1, 0, 0}, {0, -1, 0}}, {{0, -1, 0}, {1, 0, 0}}};
  for (int i = 0; i < 4; ++i) {
    for (int r = 0; r < 3; ++r) {
      cfg.arms[i].twist_axis[r] = axes[i][0][r];
      cfg.arms[i].tilt_axis[r] = axes[i][1][r];
      cfg.arms[i].pivot[r] = 0.41477f * axes[i][0][r];
    }
    cfg.arms[i].spin = i % 2 == 0 ? 1.0f : -1.0f;
  }
  cfg.c_p = 9.14e-5f;
  cfg.c_t = 4.04e-6f;
}

inline FlightController::Config flight_controller_config() {
  FlightController::Config cfg;
  set_thesis_arms(cfg);
  cfg.mass = 2.753f;
  cfg.weight = 27.00f;  // m g0 = 26.999 N
  for (int k = 0; k < 3; ++k) {
    cfg.kp[k] = 5.738f;
    cfg.kd[k] = 6.153f;
    cfg.ki[k] = 2.568f;
    cfg.kp[3 + k] = 3.162f;
    cfg.kd[3 + k] = 3.365f;
  }
  const float arm_kp[3] = {10.0f, 100.0f, 0.0f}, arm_kd[3] = {4.583f, 17.32f, 31.62f};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      cfg.kp[6 + 3 * i + j] = arm_kp[j];
      cfg.kd[6 + 3 * i + j] = arm_kd[j];
    }
  cfg.reference = runtime::AttitudeReference::Thesis;
  cfg.ik_method = runtime::ArmIk::Atan;
  cfg.dt = 0.001f;
  cfg.feedforward_lag = 0.2f;
  cfg.position_feedforward_lag = 0.1f;
  cfg.robust.w_scale = 7.385e4f;  // w_hover (rad^2/s^2), for --allocation robust
  cfg.robust.w_floor = 7385.0f;
  return cfg;
}

// A tilted, spinning, displaced state and a position reference away from it: every branch of
// compute() (position law, Taylor path, IK, arm loops) sees nonzero numbers.
inline void flight_test_state(FlightController::BaseReference& r, float* q, float* qd) {
  const float base_q[6] = {0.3f, -0.2f, 1.1f, 0.4f, 0.15f, -0.1f};
  const float base_qd[6] = {0.2f, -0.1f, 0.05f, 0.3f, -0.2f, 0.1f};
  for (int k = 0; k < 6; ++k) {
    q[k] = base_q[k];
    qd[k] = base_qd[k];
  }
  for (int i = 0; i < 4; ++i) {
    const int a = 6 + 3 * i;
    const float sign = i % 2 == 0 ? 1.0f : -1.0f;
    q[a] = 0.05f * sign * float(i + 1);   // alpha
    q[a + 1] = 0.1f - 0.04f * float(i);   // beta
    q[a + 2] = 0.7f * float(i);           // gamma (not controlled)
    qd[a] = 0.1f * sign;
    qd[a + 1] = -0.05f;
    qd[a + 2] = 272.0f * sign;            // about hover: sqrt(m g0 / (4 c_p)) = 271.8 rad/s
  }
  const float ref_q[6] = {1.0f, 0.5f, 1.5f, 0.5f, 0.1f, 0.0f};
  const float ref_qd[6] = {0.1f, 0.05f, 0.0f, 0.2f, -0.1f, 0.0f};
  for (int k = 0; k < 6; ++k) {
    r.q[k] = ref_q[k];
    r.qd[k] = ref_qd[k];
    r.qdd[k] = 0.0f;
  }
}

}  // namespace ttgen::firmware
