// Closed-loop control of the twist-tilt copter by the hierarchical controller
// (runtime/hierarchical_controller.hpp): the spherical copter's attitude (thesis 4.9, Figs. 4.5-4.8)
// and the free copter's 6-DOF flight (5.3, Figs. 5.3-5.11), on the exact plant (compiled
// generated header, RK4) or on MuJoCo stepping the MJCF of the same model; the experiments and their
// metrics. N is the model's size and Arms its arm count: 3 + 3 Arms (spherical) or 6 + 3 Arms
// (free); the committed copter's are kN and kNFull with kArms arms.
//
// Host-side (std::vector logs, MuJoCo): the heap-free rule is for the controller it drives.
//
// The models are compiled code (attitude_plant.hpp): the interpreted derivation
// (derive/evaluator.hpp) is too slow for RK4 at 10 kHz over a minute (docs/CONTROL.md); `ttgen
// simulate` compiles the model file's equations when it runs, the tests also fly the committed
// headers. The arm geometry, masses, coefficients and torque limits come from the model file.
#pragma once

#include "hierarchical_controller.hpp"
#include "attitude_gains.hpp"
#include "attitude_plant.hpp"
#include "closed_loop.hpp"
#include "model.hpp"
#include "position_gains.hpp"
#include "payload.hpp"
#include "sensors.hpp"
#include "actuators.hpp"
#include "experiment.hpp"
#include "twist_tilt_full_thesis_cad.hpp"
#include "twist_tilt_full_thesis_ideal.hpp"
#include "twist_tilt_spherical_thesis_cad.hpp"
#include "twist_tilt_spherical_thesis_ideal.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace ttgen::experiments::attitude {

namespace rt = ttgen::runtime;

// The committed copter's controller models, the tests' defaults (the product compiles the file's):
// the thesis's rules with the ideal parameters.
using ControlModel = ttgen_generated::twist_tilt_spherical_thesis_ideal::Equations;
// --controller-params cad: the same rules with Appendix A's parameters (the arms' CoM offsets).
using ControlModelCad = ttgen_generated::twist_tilt_spherical_thesis_cad::Equations;
static_assert(ControlModel::kSize == kN && ControlModelCad::kSize == kN, "the spherical copter: 15 coordinates");
// The free copter's (--variant full).
using FullControlModel = ttgen_generated::twist_tilt_full_thesis_ideal::Equations;
using FullControlModelCad = ttgen_generated::twist_tilt_full_thesis_cad::Equations;
static_assert(FullControlModel::kSize == kNFull && FullControlModelCad::kSize == kNFull, "the free copter: 18 coordinates");
template <class Gen = ControlModel, int Arms = kArms>
using Controller = rt::HierarchicalController<Gen, Arms, double>;

// Where the base's coordinates end (3 spherical, 6 free) and its angles start in a model of size N
// with Arms arms.
template <int N, int Arms = kArms>
struct Layout {
  static constexpr int kBase = N - 3 * Arms;
  static constexpr int kRot = kBase - 3;
  static constexpr bool arm_angle(int i) { return i >= kBase && (i - kBase) % 3 != 2; }  // alpha_i, beta_i
};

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
// count; each propeller's parent must be the tilt joint's body and its parent the twist joint's,
// and the coordinates q = [(x, y, z,) psi, theta, phi, then alpha_i, beta_i, gamma_i per arm] (an
// InputError naming the file says which of these a model breaks).
Copter copter_from_model(const Model& model);
// The base's coordinates of a copter of n coordinates: 3 (spherical) or 6 (free).
inline int base_size(const Copter& c) { return static_cast<int>(c.coordinates.size() - 3 * c.arms.size()); }

// MuJoCo 2.2.2 on to_mjcf(model): its RK4 at the step h, the joint torques as qfrc_applied and the
// thrust c_p gd^2 and drag -c_t gd |gd| about the propeller axis at the hub site by mj_applyFT,
// re-evaluated at every RK4 stage (mjcb_control) like the exact plant's.
class MujocoPlant {
 public:
  MujocoPlant(const Model& model, double h);
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;
  template <int N>
  void step(VecN<N>& q, VecN<N>& qd, const VecN<N>& tau, double h) const {
    step(q.data(), qd.data(), tau.data(), N, h);
  }

 private:
  void step(double* q, double* qd, const double* tau, int n, double h) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- Experiments (Figs. 4.5-4.8, 5.3-5.11) --------------------------------------------------

using Experiment = experiments::Experiment;  // one path per base coordinate: (x, y, z,) psi, theta, phi

// yaw-pitch: yaw 0 -> 180 deg, pitch 0 -> 30, yaw 180 -> 360, pitch 30 -> 0 (zero roll);
// yaw-roll: the same with roll. Each move a 10 s cycloid (3.13), 2.5 s holds, first move at 2.5 s
// (the pitch moves at 15 s and 40 s, as 5.3.1 says), 60 s in all; the free copter holds its
// position. `shortened`: the first two moves only, 27.5 s (the tests). roll-90: roll 0 -> 90 deg
// -> 0, 8 s moves and 4 s holds. level-square (free copter only): a 5 m square in the horizontal
// plane at zero attitude (Fig. 5.9), x then y then back, the same timing as yaw-pitch.
Experiment make_experiment(const std::string& name, bool shortened = false, bool free_base = false);
const std::vector<std::string>& experiment_names(bool free_base = false);

// White Gaussian noise on what the controller measures (--noise), standard deviations of sensors
// a copter of this size would carry: motion capture for the position, an IMU's attitude estimate
// and gyro, the joints' encoders and the ESCs' speed estimates.
struct SensorNoise {
  double position = 1e-3;           // m
  double velocity = 1e-2;           // m/s
  double angle = 0.1 * kDeg;   // rad (base attitude)
  double rate = 1e-2;               // rad/s (base rates, arm rates)
  double arm_angle = 0.05 * kDeg;  // rad (alpha, beta)
  double propeller_speed = 1.0;     // rad/s
};

struct Options {
  double plant_hz = 10000.0, controller_hz = 1000.0;
  rt::AttitudeReference reference = rt::AttitudeReference::Thesis;
  bool saturate = true;
  bool noise = false;  // SensorNoise on the controller's q and qd
  SensorNoise sensor{};
  unsigned noise_seed = 1;
  // A hover at the reference's start before t = 0, not logged (s): the Monte Carlo runs' copters,
  // whose weight and thrust differ from the controller's model, start trimmed by the integrators.
  double settle_s = 0;
  // The realistic profile: the controller reads the state estimator's q and qd, fed by the
  // sensors (sensors.hpp; seeded by noise_seed), instead of the true state; its torques reach the
  // joints one period late through the motors' drives (actuators.hpp).
  bool realistic = false;
  SensorSpec sensors{};
  ActuatorSpec actuators{};
};

template <int N>
struct SampleN {
  double t;
  double ref[6];  // the base's reference (x, y, z,) psi, theta, phi: base_size() of them
  double q[N], qd[N];
  double q_d[N], qd_d[N];
  double tau_cmd[N];  // the law in every row (base rows: Xi, tau_B, not applied)
  double tau[N];      // applied (arm rows, clipped; base rows 0)
  double wrench[6];
};

constexpr double kChatterHz = 50.0;
constexpr double kRecoveredM = 0.01;
constexpr double kReallocationS = 2.0;
// The RMS of x's content above fc (Hz), x sampled at fs (Hz): x less its zero-phase low-pass.
double rms_above(const std::vector<double>& x, double fs, double fc);

template <int N>
struct MetricsN {
  double max_attitude_error = 0;  // rad: max over time of max(|psi err|, |theta err|, |phi err|)
  double rms_attitude_error = 0;  // rad: RMS over time and the three angles
  double max_arm_error = 0;       // rad: max over time and arms of |alpha - alpha_d|, |beta - beta_d|
  double max_position_error = 0;  // m: max over time of |p - p_d| (free copter)
  double rms_position_error = 0;  // m: RMS over time of |p - p_d| (free copter)
  double max_z_error = 0;         // m: max over time of |z - z_d| (free copter)
  double peak_torque[N] = {}, peak_torque_applied[N] = {}, saturated_s[N] = {};
  double setpoint_roughness = 0;  // rad/s^2: RMS of the set-points' second difference / dt^2
  // An experiment with an event: from it until the position error stays within kRecoveredM (s;
  // NaN if it never does before the end).
  double recovery_s = NAN;
  // Per motor: the RMS of its commanded torque's content above kChatterHz, over its limit (NaN
  // where it has none): what a drive would have to follow beyond any servo's bandwidth.
  double torque_chatter[N] = {};
  bool finite = true, in_envelope = true;
  bool bounded() const { return finite && in_envelope; }
};

template <int N>
struct ResultN {
  std::vector<SampleN<N>> log;
  MetricsN<N> metrics;
  double simulated_s = 0;
};
using Sample = SampleN<kN>;
using Metrics = MetricsN<kN>;
using Result = ResultN<kN>;

// The controller for this copter: the attitude gains from the thesis's weights
// (design_attitude_gains; the free copter's twists critically damped under `full`, below), for the
// free copter the LQI's from 5.3's (design_position_gains).
template <class Gen = ControlModel, int Arms = kArms>
typename Controller<Gen, Arms>::Config controller_config(const Copter& c, rt::AttitudeReference reference,
                                                         double controller_hz = 1000.0, rt::ArmIk ik = rt::ArmIk::Atan) {
  using L = Layout<Gen::kSize, Arms>;
  typename Controller<Gen, Arms>::Config cfg;
  for (int i = 0; i < Arms; ++i) cfg.arms[i] = c.arms[static_cast<size_t>(i)];
  cfg.c_p = c.c_p;
  cfg.c_t = c.c_t;
  cfg.mass = c.mass;
  cfg.weight = c.mass * c.g0;
  rt::AttitudeWeights w;
  // The free copter under `full`: the twists and tilts critically damped (docs/CONTROL.md,
  // "Tuning decisions": the base-twist mode and the tilts inside the attitude loop when rolled far).
  if (L::kRot > 0 && reference == rt::AttitudeReference::Full) {
    w.arm.Q[3] = 2.0;
    w.arm.R[1] = 2.5e-4;
  }
  const rt::AttitudeGains g = rt::design_attitude_gains(Arms, w);
  for (int k = 0; k < 3 + 3 * Arms; ++k) {
    cfg.kp[L::kRot + k] = g.Kp(k, k);
    cfg.kd[L::kRot + k] = g.Kd(k, k);
  }
  const rt::PositionGains pg = rt::design_position_gains(c.mass);
  for (int k = 0; k < L::kRot; ++k) {
    cfg.kp[k] = pg.K1 / c.mass;
    cfg.kd[k] = pg.K2 / c.mass;
    cfg.ki[k] = pg.K3 / c.mass;
  }
  cfg.reference = reference;
  // `full`: lags on the acceleration feedforward, so that the set-points' rates do not step where
  // a cycloid starts or ends (docs/CONTROL.md, "Tuning decisions").
  cfg.feedforward_lag = 0.2;
  cfg.position_feedforward_lag = 0.1;
  // The robust allocation (--allocation robust): a change of w by the hover w weighs like a radian;
  // an arm's angle columns never weaker than at a tenth of it (robust_allocation.hpp).
  cfg.ik_method = ik;
  const double w_hover = c.mass * c.g0 / (static_cast<double>(c.arms.size()) * c.c_p);
  cfg.robust.w_scale = w_hover;
  cfg.robust.w_floor = 0.1 * w_hover;
  cfg.dt = 1.0 / controller_hz;
  return cfg;
}

// The Monte Carlo runs first hover this long, unlogged (Options::settle_s), so that each copter
// starts the experiment trimmed to its own weight and thrust coefficient (docs/CONTROL.md: without
// it the worst error is the mistrimmed start's fall, not the maneuver's).
constexpr double kMonteCarloSettleS = 10.0;
// The realistic profile's hover before t = 0 (unlogged): the estimator's biases settle from their
// priors (the gyro's within ~1 s, docs/ESTIMATION.md).
constexpr double kRealisticSettleS = 3.0;
// The realistic profile's controller observes the force its model does not explain (an unknown
// payload, its parameters' errors; HierarchicalController::Config) at this bandwidth (rad/s; the
// choice in docs/CONTROL.md, "Tuning decisions").
constexpr double kObserverBandwidth = 20.0;

// Monte Carlo run `seed`'s plant (--monte-carlo, --seed): each of `values` whose `scaled` is true
// multiplied by its own factor from U[1 - perturb, 1 + perturb], drawn in order from
// std::mt19937(seed). Returns the factors of the scaled ones.
inline std::vector<double> perturb_values(std::vector<double>& values, const std::vector<bool>& scaled, unsigned seed,
                                          double perturb) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> factor(1.0 - perturb, 1.0 + perturb);
  std::vector<double> factors;
  for (size_t k = 0; k < values.size(); ++k) {
    if (!scaled[k]) continue;
    factors.push_back(factor(rng));
    values[k] *= factors.back();
  }
  return factors;
}
// The committed run-time header's plant: every parameter of parameter_names() scaled.
inline std::vector<double> perturb_plant(ScaledFullPlant& plant, unsigned seed, double perturb) {
  return perturb_values(plant.model.values, std::vector<bool>(plant.model.values.size(), true), seed, perturb);
}

// Hover: every propeller at spin sqrt(m g0 / (N c_p)), arms at zero, base level at the origin.
template <int N>
void initial_state(const Copter& c, VecN<N>& q, VecN<N>& qd) {
  q.setZero();
  qd.setZero();
  const double n = static_cast<double>(c.arms.size());
  const double hover = std::sqrt(c.mass * c.g0 / (n * c.c_p));
  for (size_t i = 0; i < c.arms.size(); ++i) qd(base_size(c) + 2 + 3 * static_cast<int>(i)) = c.arms[i].spin * hover;
}

// Envelope of `bounded`: attitude and arm errors below 30 deg, position error below 1 m.
constexpr double kEnvelope = 30.0 * kDeg;
constexpr double kPositionEnvelope = 1.0;

template <int N>
MetricsN<N> compute_metrics(const std::vector<SampleN<N>>& log, const Copter& c, double controller_hz);

// What the controller reads each period: the true state (perfect sensing), the true state with
// SensorNoise added (--noise), or the state estimator's estimate from the sensors (realistic).
template <int N, int Arms>
class Measurement {
 public:
  using L = Layout<N, Arms>;
  using V = VecN<N>;
  Measurement(const Options& o, const V& q0, const V& qd0) : o_(o), sensors_(o.sensors, o.noise_seed), rng_(o.noise_seed) {
    if (!o.realistic) return;
    if (std::abs(o.sensors.rate_hz - o.controller_hz) > 1e-9)
      throw std::invalid_argument("the realistic profile samples its sensors at the controller's rate");
    estimator_.configure(estimator_config(o.sensors));
    // The copter starts at rest on its stand, at a surveyed pose: the estimator's first fix.
    const double zero[3] = {};
    auto r = sensors_.measure(0.0, q0.data(), qd0.data(), zero);
    r.fix = true;
    r.fix_age = 0;
    for (int k = 0; k < L::kRot; ++k) r.fix_p_N[k] = q0(k);
    runtime::rotation::from_euler(q0(L::kRot), q0(L::kRot + 1), q0(L::kRot + 2), r.fix_q_NB);
    estimator_.initialize(r);
    qd_last_ = qd0;
  }

  // Period `tick` (0, 1, ...: the sensors' clock, settling included) of the true state.
  void read(long tick, const V& q, const V& qd) {
    q_ = q;
    qd_ = qd;
    if (o_.realistic) {
      // The accelerometer's truth: the base's acceleration over the last period.
      double qdd_base[6] = {};
      for (int k = 0; k < L::kRot; ++k) qdd_base[k] = (qd(k) - qd_last_(k)) * o_.controller_hz;
      qd_last_ = qd;
      estimator_.step(sensors_.measure(static_cast<double>(tick + 1) / o_.controller_hz, q.data(), qd.data(), qdd_base));
      estimator_.estimate(q_.data(), qd_.data());
      return;
    }
    if (!o_.noise) return;
    for (int i = 0; i < N; ++i) {
      const bool position = i < L::kRot, base = i < L::kBase, arm = L::arm_angle(i);
      const SensorNoise& n = o_.sensor;
      if (position || base || arm) q_(i) += unit_(rng_) * (position ? n.position : base ? n.angle : n.arm_angle);
      qd_(i) += unit_(rng_) * (position ? n.velocity : base || arm ? n.rate : n.propeller_speed);
    }
  }
  const V& q() const { return q_; }
  const V& qd() const { return qd_; }

 private:
  const Options& o_;
  Sensors<L::kBase, Arms> sensors_;
  runtime::StateEstimator<L::kBase, Arms> estimator_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  V q_, qd_, qd_last_;
};

// Switches the plant at the experiment's event; only the exact plant's Disturbed model can be.
template <class Model>
bool apply_event(const RigidPlant<Disturbed<Model>>& plant, const Event& event, const Copter& c, int base) {
  if (event.payload_fraction > 0) {
    plant.model.payload = {event.payload_fraction * c.mass, {}, c.g0};
    for (int k = 0; k < 3; ++k) plant.model.payload.r_B[k] = event.payload_r_B[k];
    plant.model.base_size = base;
    plant.model.attached = true;
  }
  if (event.failed_arm >= 0) plant.model.failed_propeller = base + 3 * event.failed_arm + 2;
  return true;
}
template <class Plant>
bool apply_event(const Plant&, const Event&, const Copter&, int) {
  return false;
}

template <class Plant, class Gen, int Arms>
ResultN<Gen::kSize> simulate(const Plant& plant, Controller<Gen, Arms>& controller, const Experiment& e, const Copter& c,
                             const Options& o) {
  constexpr int N = Gen::kSize;
  using L = Layout<N, Arms>;
  using V = VecN<N>;
  const LoopRates rates{o.plant_hz, o.controller_hz};
  const long samples = std::lround(e.duration * o.controller_hz);
  const long first = -std::lround(o.settle_s * o.controller_hz);
  ResultN<N> res;
  res.log.reserve(static_cast<size_t>(samples + 1));
  V q, qd;
  initial_state<N>(c, q, qd);
  typename Controller<Gen, Arms>::Output out{};
  Measurement<N, Arms> measured(o, q, qd);
  // The torques held over the coming period: this period's command, or (realistic) the last one's.
  const int delay = o.realistic ? std::max(0, o.actuators.delay_periods) : 0;
  std::vector<V> pending(static_cast<size_t>(delay), V::Zero());
  std::vector<bool> servo(N), motor(N);
  for (int i = 0; i < N; ++i) servo[i] = L::arm_angle(i), motor[i] = i >= L::kBase;
  const ActuatedPlant<Plant> drives(plant, o.actuators, servo, motor, c.torque_limit);
  bool event_done = !std::isfinite(e.event.t_s);
  const int failed_propeller = e.event.failed_arm >= 0 ? L::kBase + 3 * e.event.failed_arm + 2 : -1;
  // The envelope: attitude and arm errors below kEnvelope, position error below kPositionEnvelope.
  const auto sample = [&](long k, double t, const V& q, const V& qd, V& tau) {
    const auto ref = e.at<typename Controller<Gen, Arms>::BaseReference>(t);
    if (!event_done && k >= 0 && t >= e.event.t_s) {
      if (!apply_event(plant, e.event, c, L::kBase))
        throw std::invalid_argument("experiment " + e.name + ": its event needs the exact plant (not MuJoCo's)");
      if (e.event.failed_arm >= 0 && !controller.set_arm_failed(e.event.failed_arm, true))
        throw std::invalid_argument("experiment " + e.name + ": without arm " + std::to_string(e.event.failed_arm + 1) +
                                    " the copter is not fully actuated");
      event_done = true;
    }
    measured.read(k - first, q, qd);
    controller.compute(ref, measured.q().data(), measured.qd().data(), out);
    tau.setZero();  // the motors' torques (arm rows); the base has no actuator
    for (int i = L::kBase; i < N; ++i) tau(i) = clip(out.tau[i], c.torque_limit[static_cast<size_t>(i)], o.saturate);
    if (delay > 0) {
      pending.push_back(tau);
      tau = pending.front();
      pending.erase(pending.begin());
    }
    if (event_done && failed_propeller >= 0) tau(failed_propeller) = 0.0;  // its motor is dead
    if (k < 0) return true;  // settling: applied, not logged
    SampleN<N> s{};
    s.t = t;
    bool inside = true;
    // The arms' set-points jump where the allocation drops a failed arm: the arms get kReallocationS
    // to reach them before their errors count against the envelope (the base's still do).
    const bool reallocating = e.event.failed_arm >= 0 && t >= e.event.t_s && t < e.event.t_s + kReallocationS;
    double position_error = 0;
    for (int i = 0; i < L::kBase; ++i) {
      s.ref[i] = ref.q[i];
      if (i < L::kRot) position_error += (q(i) - ref.q[i]) * (q(i) - ref.q[i]);
      else inside = inside && std::abs(q(i) - ref.q[i]) < kEnvelope;
    }
    inside = inside && std::sqrt(position_error) < kPositionEnvelope;
    for (int i = 0; i < N; ++i) {
      s.q[i] = q(i);
      s.qd[i] = qd(i);
      s.q_d[i] = out.q_d[i];
      s.qd_d[i] = out.qd_d[i];
      s.tau_cmd[i] = out.tau[i];
      if (L::arm_angle(i) && !reallocating) inside = inside && std::abs(q(i) - out.q_d[i]) < kEnvelope;
      s.tau[i] = o.realistic ? drives.applied()[static_cast<size_t>(i)] : tau(i);
    }
    for (int i = 0; i < 6; ++i) s.wrench[i] = out.wrench[i];
    res.log.push_back(s);
    res.simulated_s = t;
    res.metrics.finite = q.allFinite() && qd.allFinite() && tau.allFinite();
    res.metrics.in_envelope = res.metrics.finite && inside;
    return res.metrics.in_envelope;
  };
  if (o.realistic) run_closed_loop(drives, q, qd, rates, first, samples, sample);
  else run_closed_loop(plant, q, qd, rates, first, samples, sample);
  const bool finite = res.metrics.finite, inside = res.metrics.in_envelope;
  res.metrics = compute_metrics<N>(res.log, c, o.controller_hz);
  res.metrics.finite = finite;
  res.metrics.in_envelope = inside;
  if (std::isfinite(e.event.t_s) && inside) {
    double last_out = e.event.t_s;
    for (const SampleN<N>& s : res.log) {
      double p = 0;
      for (int i = 0; i < L::kRot; ++i) p += (s.q[i] - s.ref[i]) * (s.q[i] - s.ref[i]);
      if (s.t >= e.event.t_s && std::sqrt(p) > kRecoveredM) last_out = s.t;
    }
    res.metrics.recovery_s = last_out < res.log.back().t ? last_out - e.event.t_s : NAN;
  }
  return res;
}

}  // namespace ttgen::experiments::attitude

