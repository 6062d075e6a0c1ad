// Built with -fno-exceptions -fno-rtti -Wdouble-promotion -Wfloat-conversion -Werror: the
// generated code and the runtime's controllers must compile as firmware would use them, in float,
// and produce finite numbers.
#include "flight_controller.hpp"
#include "hierarchical_controller.hpp"
#include "controllers.hpp"
#include "state_estimator.hpp"
#include "twist_tilt_full_thesis_ideal.hpp"
#include "twist_tilt_spherical_thesis_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.hpp"

#include <cmath>
#include <cstdio>

namespace gen = ttgen_generated;

template <class G, typename... P>
static bool finite_outputs(const P&... p) {
  float q[G::kSize], qd[G::kSize], M[G::kSize * G::kSize], h[G::kSize], tau[G::kSize], qdd[G::kSize];
  for (int k = 0; k < G::kSize; ++k) {
    q[k] = 0.1f * static_cast<float>(k + 1);
    qd[k] = 0.5f;
  }
  G::mass_matrix(q, qd, p..., M);
  G::coriolis_times_qd(q, qd, p..., h);
  bool ok = true;
  for (float v : M) ok = ok && std::isfinite(v);
  for (float v : h) ok = ok && std::isfinite(v);
  // The fused functions: M and bias in one pass, tau = M qdd + h, and back to qdd.
  G::dynamics(q, qd, p..., M, h);
  G::inverse_dynamics(q, qd, qd, p..., tau);
  G::forward_dynamics(q, qd, tau, p..., qdd);
  for (float v : tau) ok = ok && std::isfinite(v);
  for (float v : qdd) ok = ok && std::isfinite(v);
  for (float v : M) ok = ok && std::isfinite(v);
  for (float v : h) ok = ok && std::isfinite(v);
  return ok;
}

// The ch. 3 controllers in float, with gains as firmware would hold them (designed on the host):
// one step from a small error must give finite torques within the header's limits' order.
static bool controllers_run() {
  namespace rt = ttgen::runtime;
  using Model = gen::twist_tilt_quarter_thesis_ch3_ideal::Equations;
  rt::PdGains<float> gains;
  gains.Kp.diagonal() << 10.0f, 100.0f, 0.0f;
  gains.Kd.diagonal() << 4.6f, 14.0f, 31.6f;
  const rt::SisoController<float> siso(gains, rt::simplified_model_of<Model, float>());
  const rt::ComputedTorqueController<Model, float> mimo(gains);
  rt::JointReference<float> r;
  r.q[0] = 0.1f;
  r.qd[2] = 270.0f;
  const float q[3] = {0.0f, 0.05f, 1.0f}, qd[3] = {0.0f, 0.0f, 272.0f};
  rt::ControlOutput<float> a{}, b{};
  siso.compute(r, q, qd, a);
  mimo.compute(r, q, qd, b);
  constexpr auto limits = rt::torque_limits_of<Model, float>();
  bool ok = true;
  for (int i = 0; i < 3; ++i)
    ok = ok && std::isfinite(a.tau[i]) && std::isfinite(b.tau[i]) && std::abs(b.tau[i]) < 10.0f * limits.max[i];
  return ok;
}

// The spherical copter's attitude controller in float: one call at a tilted, spinning state.
static bool attitude_controller_runs() {
  using C = ttgen::runtime::HierarchicalController<gen::twist_tilt_spherical_thesis_ideal::Equations, 4, float>;
  C::Config cfg;
  ttgen::firmware::set_thesis_arms(cfg);
  cfg.weight = 27.0f;
  for (int k = 0; k < 15; ++k) {
    cfg.kp[k] = k % 3 == 2 && k > 2 ? 0.0f : 10.0f;
    cfg.kd[k] = 5.0f;
  }
  C c;
  if (!c.configure(cfg)) return false;
  float q[15], qd[15];
  for (int k = 0; k < 15; ++k) {
    q[k] = 0.05f * static_cast<float>(k % 4);
    qd[k] = k % 3 == 2 && k > 2 ? (k % 2 == 0 ? 272.0f : -272.0f) : 0.1f;
  }
  C::BaseReference r;
  r.q[1] = 0.2f;
  C::Output out;
  c.compute(r, q, qd, out);
  c.compute(r, q, qd, out);
  bool ok = true;
  for (float v : out.tau) ok = ok && std::isfinite(v);
  for (float v : out.q_d) ok = ok && std::isfinite(v);
  return ok;
}

// Every number a flight-controller step outputs is finite.
static bool finite_output(const ttgen::firmware::FlightController::Output& out) {
  bool ok = true;
  for (float v : out.tau) ok = ok && std::isfinite(v);
  for (float v : out.wrench) ok = ok && std::isfinite(v);
  for (float v : out.thrust) ok = ok && std::isfinite(v);
  for (int k = 0; k < 18; ++k)
    ok = ok && std::isfinite(out.q_d[k]) && std::isfinite(out.qd_d[k]) && std::isfinite(out.qdd_d[k]);
  return ok;
}

// The free copter's whole controller step in float (firmware/flight_controller.hpp: the 18-DOF
// thesis/ideal model, host-designed gains): two calls at a tilted, spinning, displaced state with a
// position reference away from it (the first call initialises the set-points and the integral).
static bool flight_controller_runs() {
  namespace fw = ttgen::firmware;
  fw::FlightController c;
  if (!c.configure(fw::flight_controller_config())) return false;
  fw::FlightController::BaseReference r;
  float q[18], qd[18];
  fw::flight_test_state(r, q, qd);
  fw::FlightController::Output out;
  c.compute(r, q, qd, out);
  c.compute(r, q, qd, out);
  return finite_output(out);
}

// The same with arm 2's propeller failed: the remaining three arms are fully actuated, the failed
// propeller's torque and thrust are 0 and everything else is finite; without arm 0 too (opposite
// to arm 2) the rank loss is seen in float.
static bool flight_controller_runs_without_an_arm() {
  namespace fw = ttgen::firmware;
  fw::FlightController c;
  if (!c.configure(fw::flight_controller_config()) || !c.set_arm_failed(2, true) || !c.arm_failed(2)) return false;
  fw::FlightController::BaseReference r;
  float q[18], qd[18];
  fw::flight_test_state(r, q, qd);
  fw::FlightController::Output out;
  c.compute(r, q, qd, out);
  c.compute(r, q, qd, out);
  bool ok = out.tau[6 + 3 * 2 + 2] == 0.0f && out.qd_d[6 + 3 * 2 + 2] == 0.0f;
  for (int j = 0; j < 3; ++j) ok = ok && out.thrust[3 * 2 + j] == 0.0f;
  return ok && finite_output(out) && !c.set_arm_failed(0, true);
}

// The state estimator in float, both bases: 100 IMU periods of a copter at rest, tilted, with its
// propellers spinning and a fix every 10 periods, 10 ms old; the estimate must be finite and at
// the pose.
template <int Base>
static bool estimator_runs() {
  using E = ttgen::runtime::StateEstimator<Base, 4, float>;
  E est;
  est.configure(ttgen::runtime::EstimatorConfig<float>{});
  const float theta = 0.2f, g0 = 9.80665f;
  typename E::Readings r;
  r.specific_force_B[0] = -g0 * std::sin(theta);
  r.specific_force_B[2] = g0 * std::cos(theta);
  r.fix_p_N[2] = 1.0f;
  ttgen::runtime::rotation::from_euler(0.0f, theta, 0.0f, r.fix_q_NB);
  for (int i = 0; i < 4; ++i) {
    r.joint_angle[i][1] = 0.1f;
    r.propeller_speed[i] = i % 2 == 0 ? 270.0f : -270.0f;
  }
  r.fix = true;
  r.fix_age = 0.01f;
  if (!est.initialize(r)) return false;
  for (int k = 1; k <= 100; ++k) {
    r.fix = k % 10 == 0;
    est.step(r);
  }
  float q[E::kSize], qd[E::kSize];
  est.estimate(q, qd);
  bool ok = std::abs(q[E::kRot + 1] - theta) < 1e-3f;
  for (int k = 0; k < E::kSize; ++k) ok = ok && std::isfinite(q[k]) && std::isfinite(qd[k]);
  return ok;
}

int main() {
  const bool ok = controllers_run() && finite_outputs<gen::twist_tilt_quarter_thesis_ch3_ideal::Equations>() &&
                  finite_outputs<gen::twist_tilt_full_thesis_ideal::Equations>() &&
                  finite_outputs<gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::Equations>(
                      gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::default_params<float>()) &&
                  attitude_controller_runs() && flight_controller_runs() && flight_controller_runs_without_an_arm() &&
                  estimator_runs<3>() && estimator_runs<6>();
  std::printf(ok ? "1 passed, 0 failed\n" : "0 passed, 1 failed\n");
  return ok ? 0 : 1;
}
