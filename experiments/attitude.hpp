// Closed-loop attitude control of the spherical copter (thesis 4.9, Figs. 4.5-4.8): the
// hierarchical controller (runtime/attitude_controller.hpp) on the 15-DOF exact/cad plant (the
// committed generated header, RK4) or on MuJoCo stepping the MJCF of the same model, the
// yaw-pitch and yaw-roll experiments, and their metrics.
//
// Host-side (std::vector logs, MuJoCo): the heap-free rule is for the controller it drives.
//
// The 15-DOF models are the committed headers generated/twist_tilt_spherical_exact_cad.hpp
// (plant) and generated/twist_tilt_spherical_thesis_ideal.hpp (controller): the interpreted
// derivation (derive/evaluator.hpp) is too slow for RK4 at 10 kHz over a minute (docs/CONTROL.md).
// The arm geometry, masses, coefficients and torque limits come from the model file at run time.
#pragma once

#include "attitude_controller.hpp"
#include "attitude_gains.hpp"
#include "attitude_plant.hpp"
#include "model.hpp"
#include "simulation.hpp"
#include "twist_tilt_spherical_thesis_cad.hpp"
#include "twist_tilt_spherical_thesis_ideal.hpp"

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace ttgen::experiments::attitude {

namespace rt = ttgen::runtime;
namespace sim = ttgen::runtime::sim;

using ControlModel = ttgen_generated::twist_tilt_spherical_thesis_ideal::Equations;
// --controller-params cad: the same rules with Appendix A's parameters (the arms' CoM offsets).
using ControlModelCad = ttgen_generated::twist_tilt_spherical_thesis_cad::Equations;
static_assert(ControlModel::kSize == kN && ControlModelCad::kSize == kN, "the spherical copter: 15 coordinates");
template <class Gen = ControlModel>
using Controller = rt::HierarchicalAttitudeController<Gen, kArms, double>;

// What the host reads from the model file for the mapper, the IK and the limits.
struct Copter {
  std::vector<rt::ArmGeometry<double>> arms;  // in model order of the propellers
  double c_p = 0, c_t = 0;
  double mass = 0, g0 = 0;       // whole copter (kg), gravity (m/s^2)
  std::vector<double> torque_limit;  // per coordinate (N m); infinity where the file gives none
  std::vector<std::string> coordinates;
};

// Arm geometry at the zero pose from the model's own kinematics (MuJoCo on its MJCF, with the base
// at rest): the twist and tilt joints' axes, the tilt joint's anchor, the propeller's spin. Any arm
// count; each propeller's parent must be the tilt joint's body and its parent the twist joint's.
Copter copter_from_model(const Model& model);

// MuJoCo 2.2.2 on to_mjcf(model): its RK4 at the step h, the joint torques as qfrc_applied and the
// thrust c_p gd^2 and drag -c_t gd |gd| about the propeller axis at the hub site by mj_applyFT,
// re-evaluated at every RK4 stage (mjcb_control) like the exact plant's.
class MujocoPlant {
 public:
  MujocoPlant(const Model& model, double h);
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;
  void step(Vec& q, Vec& qd, const Vec& tau, double h) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- Experiments (Figs. 4.5-4.8) ------------------------------------------------------------

struct Experiment {
  std::string name;
  double duration = 0;
  sim::CycloidPath path[3];  // psi, theta, phi
  rt::HierarchicalAttitudeController<ControlModel, kArms, double>::BaseReference at(double t) const;
};

// yaw-pitch: yaw 0 -> 180 deg, pitch 0 -> 30, yaw 180 -> 360, pitch 30 -> 0 (zero roll);
// yaw-roll: the same with roll. Each move an 8 s cycloid (3.13), 4 s holds, first move at 2 s,
// 60 s in all. `shortened`: the first two moves only, 26 s (the tests).
Experiment make_experiment(const std::string& name, bool shortened = false);
const std::vector<std::string>& experiment_names();

struct Options {
  double plant_hz = 10000.0, controller_hz = 1000.0;
  rt::AttitudeReference reference = rt::AttitudeReference::Thesis;
  bool saturate = true;
};

struct Sample {
  double t;
  double ref[3];
  double q[kN], qd[kN];
  double q_d[kN], qd_d[kN];
  double tau_cmd[kN];  // the law in every row (base rows: tau_B, not applied)
  double tau[kN];      // applied (arm rows, clipped; base rows 0)
  double wrench[6];
};

struct Metrics {
  double max_attitude_error = 0;  // rad: max over time of max(|psi err|, |theta err|, |phi err|)
  double rms_attitude_error = 0;  // rad: RMS over time and the three angles
  double max_arm_error = 0;       // rad: max over time and arms of |alpha - alpha_d|, |beta - beta_d|
  double peak_torque[kN] = {}, peak_torque_applied[kN] = {}, saturated_s[kN] = {};
  double setpoint_roughness = 0;  // rad/s^2: RMS of the set-points' second difference / dt^2
  bool finite = true, in_envelope = true;
  bool bounded() const { return finite && in_envelope; }
};

struct Result {
  std::vector<Sample> log;
  Metrics metrics;
  double simulated_s = 0;
};

// The controller for this copter (gains from the thesis's weights, design_attitude_gains).
template <class Gen = ControlModel>
typename Controller<Gen>::Config controller_config(const Copter& c, rt::AttitudeReference reference,
                                                   double controller_hz = 1000.0, rt::ArmIk ik = rt::ArmIk::Atan) {
  typename Controller<Gen>::Config cfg;
  for (int i = 0; i < kArms; ++i) cfg.arms[i] = c.arms[static_cast<size_t>(i)];
  cfg.c_p = c.c_p;
  cfg.c_t = c.c_t;
  cfg.weight = c.mass * c.g0;
  const rt::AttitudeGains g = rt::design_attitude_gains(kArms);
  for (int k = 0; k < kN; ++k) {
    cfg.kp[k] = g.Kp(k, k);
    cfg.kd[k] = g.Kd(k, k);
  }
  cfg.reference = reference;
  // `full`: 0.2 s lag on the base's acceleration feedforward, so that the twist set-points' rate
  // does not step where a cycloid starts or ends (docs/CONTROL.md). Measured on yaw-pitch: 0.05 s
  // asks the twists for more than their limit and diverges, 0.1-0.3 s give the same errors.
  cfg.feedforward_lag = 0.2;
  // Damped least squares: damped where a singular value w |c_beta| or w falls below a fifth of
  // the hover thrust (a tilt beyond 78 deg, a thrust below 20 % of hover), at most a tenth of it.
  cfg.ik_method = ik;
  const double w_hover = c.mass * c.g0 / (static_cast<double>(c.arms.size()) * c.c_p);
  cfg.dls.sigma_eps = 0.2 * w_hover;
  cfg.dls.lambda = 0.1 * w_hover;
  cfg.dls.max_step = 0.02;  // 20 rad/s at 1 kHz: never binds in the experiments' smooth motions
  cfg.dt = 1.0 / controller_hz;
  return cfg;
}

// Hover: every propeller at spin sqrt(m g0 / (N c_p)), arms at zero, base level.
void initial_state(const Copter& c, Vec& q, Vec& qd);

// Envelope of `bounded`: attitude and arm errors below 30 deg.
constexpr double kEnvelope = 30.0 * sim::kDeg;

Metrics compute_metrics(const std::vector<Sample>& log, const Copter& c, double controller_hz);

template <class Plant, class Gen>
Result simulate(const Plant& plant, Controller<Gen>& controller, const Experiment& e, const Copter& c,
                const Options& o) {
  const int substeps = static_cast<int>(std::lround(o.plant_hz / o.controller_hz));
  const double h = 1.0 / o.plant_hz;
  const long samples = std::lround(e.duration * o.controller_hz);
  Result res;
  res.log.reserve(static_cast<size_t>(samples + 1));
  Vec q, qd;
  initial_state(c, q, qd);
  typename Controller<Gen>::Output out{};
  for (long k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) / o.controller_hz;
    const auto at_t = e.at(t);
    typename Controller<Gen>::BaseReference ref;
    for (int i = 0; i < 3; ++i) {
      ref.q[i] = at_t.q[i], ref.qd[i] = at_t.qd[i], ref.qdd[i] = at_t.qdd[i];
      ref.qddd[i] = at_t.qddd[i], ref.qdddd[i] = at_t.qdddd[i];
    }
    controller.compute(ref, q.data(), qd.data(), out);
    Sample s{};
    s.t = t;
    Vec tau = Vec::Zero();
    bool inside = true;
    for (int i = 0; i < 3; ++i) {
      s.ref[i] = ref.q[i];
      inside = inside && std::abs(q(i) - ref.q[i]) < kEnvelope;
    }
    for (int i = 0; i < kN; ++i) {
      s.q[i] = q(i);
      s.qd[i] = qd(i);
      s.q_d[i] = out.q_d[i];
      s.qd_d[i] = out.qd_d[i];
      s.tau_cmd[i] = out.tau[i];
      if (i >= 3) {
        const double lim = c.torque_limit[static_cast<size_t>(i)];
        tau(i) = o.saturate ? std::clamp(out.tau[i], -lim, lim) : out.tau[i];
        if (i % 3 != 2) inside = inside && std::abs(q(i) - out.q_d[i]) < kEnvelope;
      }
      s.tau[i] = tau(i);
    }
    for (int i = 0; i < 6; ++i) s.wrench[i] = out.wrench[i];
    res.log.push_back(s);
    res.simulated_s = t;
    const bool finite = q.allFinite() && qd.allFinite() && tau.allFinite();
    res.metrics.finite = finite;
    res.metrics.in_envelope = finite && inside;
    if (!res.metrics.in_envelope || k == samples) break;
    for (int j = 0; j < substeps; ++j) plant.step(q, qd, tau, h);
  }
  const bool finite = res.metrics.finite, inside = res.metrics.in_envelope;
  res.metrics = compute_metrics(res.log, c, o.controller_hz);
  res.metrics.finite = finite;
  res.metrics.in_envelope = inside;
  return res;
}

}  // namespace ttgen::experiments::attitude

#include "attitude_cli.hpp"
