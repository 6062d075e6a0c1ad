// The quarter copter's closed loops (thesis 3.1.2 and 3.3): its plants, the experiments of Figs.
// 3.4-3.7 and 3.10 and their metrics, run by the one closed loop of closed_loop.hpp (RK4 plant,
// controller sampled with zero-order hold, motor torques clipped at Appendix A's limits).
//
// Host-side code (std::vector logs, std::vector paths), so it lives with the experiments:
// the heap-free rule is for the controllers (runtime/controllers.hpp), which this drives.
//
// A plant is any object with acceleration(q, qd, tau): a generated header (GeneratedPlant), the
// model file's equations evaluated at run time (ttgen simulate), or SimplifiedPlant, the thesis's
// own plant for Figs. 3.4-3.6 (eq. 3.1-3.3).
#pragma once

#include "closed_loop.hpp"
#include "controllers.hpp"
#include "gains.hpp"
#include "experiment.hpp"
#include "equations_of_motion.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ttgen::experiments::quarter {

namespace rt = ttgen::runtime;

constexpr double kHoverRpm = 2600.0;          // 3.1.2, footnote: steady level flight

using Vec3 = Eigen::Vector3d;
using Reference = rt::JointReference<double>;

// The thesis's controllers of ch. 3 run on the thesis-ch3 model with the ideal parameters: the
// MIMO law on its equations, the SISO laws on its simplified models, both within its limits.
using ThesisCh3Ideal = ttgen_generated::twist_tilt_quarter_thesis_ch3_ideal::Equations;
template <typename T = double>
using MimoController = rt::ComputedTorqueController<ThesisCh3Ideal, T>;
template <typename T = double>
MimoController<T> thesis_mimo_controller() {
  return MimoController<T>(rt::design_mimo_gains().template cast<T>());
}
template <typename T = double>
rt::SisoController<T> thesis_siso_controller() {
  return rt::SisoController<T>(rt::design_siso_gains().template cast<T>(), rt::simplified_model_of<ThesisCh3Ideal, T>());
}

// ---- Plants: qdd = plant(q, qd, tau) ------------------------------------------------------

// A generated model as the plant: M(q) qdd = tau - (C qd + f + d + g).
template <class Gen>
struct GeneratedPlant {
  static Vec3 acceleration(const Vec3& q, const Vec3& qd, const Vec3& tau) {
    return rt::EquationsOfMotion<Gen>::forward_dynamics(q, qd, tau);
  }
};

// Eq. 3.1-3.3: three uncoupled axes, I_i qdd_i = tau_i - n_i (what Figs. 3.4-3.6 simulated).
struct SimplifiedPlant {
  rt::SimplifiedModel<double> m = rt::simplified_model_of<ThesisCh3Ideal>();
  Vec3 acceleration(const Vec3&, const Vec3& qd, const Vec3& tau) const {
    return {tau(0) / m.inertia[0], tau(1) / m.inertia[1],
            (tau(2) - m.c_t * qd(2) * std::abs(qd(2))) / m.inertia[2]};
  }
};

// ---- Experiments --------------------------------------------------------------------------

struct Window {
  double t0, t1;  // [t0, t1)
  bool contains(double t) const { return t >= t0 && t < t1; }
};

// The shared description (one path each for alpha, beta and the propeller's gamma) and what the
// quarter copter's metrics need.
struct Experiment : experiments::Experiment {
  Vec3 q0 = Vec3::Zero(), qd0 = Vec3::Zero();  // initial state
  // Stages in which the twist (the tilt) is being moved: each lasts from the start of a move to
  // the start of the next move of the other axis, so the lagging response is included.
  std::vector<Window> alpha_stages, beta_stages;
  int step_coordinate = -1;  // step experiments: 0 alpha, 1 beta, 2 gamma_dot
  // Envelope for `bounded`: alpha and beta within their reference range widened by
  // kAngleMargin, the propeller speed within its reference range widened by kSpeedMargin.
  double alpha_range[2] = {0, 0}, beta_range[2] = {0, 0}, speed_range[2] = {0, 0};
  static constexpr double kAngleMargin = 30.0 * kDeg;
  static constexpr double kSpeedMargin = 1000.0 * kRpm;
  Reference reference(double t) const { return at<Reference>(t); }  // the full reference
};

// The square of Figs. 3.7/3.10 (our choice of amplitudes and timing; the thesis does not state
// them): alpha and beta moved in turn 0 -> 30 deg -> 0 by 2 s cycloids with 2 s holds (long enough
// for the lagging twist axis to settle before the tilt moves), so the thrust direction traces a
// square; the propeller speed 2600 +- 400 RPM, period 4 s.
struct SquareSpec {
  double side = 30.0 * kDeg, move_s = 2.0, hold_s = 2.0;
  double speed_amplitude = 400.0 * kRpm, speed_period_s = 4.0;
};

inline Experiment square_experiment(const SquareSpec& s = {}) {
  Experiment e;
  e.name = "square";
  const double stage = s.move_s + s.hold_s;
  const double t1 = s.hold_s;  // first move starts after one hold
  e.path.resize(3);
  e.path[0].moves = {{t1, s.move_s, s.side}, {t1 + 2 * stage, s.move_s, 0.0}};
  e.path[1].moves = {{t1 + stage, s.move_s, s.side}, {t1 + 3 * stage, s.move_s, 0.0}};
  e.duration = t1 + 4 * stage;
  e.alpha_stages = {{t1, t1 + stage}, {t1 + 2 * stage, t1 + 3 * stage}};
  e.beta_stages = {{t1 + stage, t1 + 2 * stage}, {t1 + 3 * stage, e.duration + 1.0}};
  const double w0 = kHoverRpm * kRpm, A = s.speed_amplitude;
  e.path[2].spin = w0;
  e.path[2].wobble = A;
  e.path[2].wobble_period_s = s.speed_period_s;
  e.qd0 = {0.0, 0.0, w0};
  e.alpha_range[1] = e.beta_range[1] = s.side;
  e.speed_range[0] = w0 - A;
  e.speed_range[1] = w0 + A;
  return e;
}

// Figs. 3.4-3.6: a step at t = 0 from rest at hover speed (2600 RPM) to 3100 RPM (propeller) or
// to 30 deg (tilt, twist). The propeller spins at hover in the tilt and twist steps too, so its
// gyroscopic coupling is present (the thesis's simplified plant had none).
inline Experiment step_experiment(int coordinate, double duration) {
  Experiment e;
  static const char* names[3] = {"step-twist", "step-tilt", "step-propeller"};
  e.name = names[coordinate];
  e.duration = duration;
  e.step_coordinate = coordinate;
  const double w0 = kHoverRpm * kRpm;
  e.qd0 = {0.0, 0.0, w0};
  e.path.resize(3);
  e.path[2].spin = coordinate == 2 ? 3100.0 * kRpm : w0;
  if (coordinate != 2) e.path[static_cast<size_t>(coordinate)].initial = 30.0 * kDeg;
  const Reference r = e.reference(0.0);
  const Window all{0.0, duration + 1.0};
  if (coordinate == 0) e.alpha_stages = {all};
  if (coordinate == 1) e.beta_stages = {all};
  e.alpha_range[1] = r.q[0];
  e.beta_range[1] = r.q[1];
  e.speed_range[0] = w0;
  e.speed_range[1] = r.qd[2];
  return e;
}

inline const std::vector<std::string>& experiment_names() {
  static const std::vector<std::string> names = {"square", "step-propeller", "step-tilt", "step-twist"};
  return names;
}

// Durations: long enough for each response to settle, including the slow twist axis's sag under
// the unmodelled gravity torque (which the tilt step disturbs).
inline Experiment make_experiment(const std::string& name) {
  if (name == "square") return square_experiment();
  if (name == "step-propeller") return step_experiment(2, 1.0);
  if (name == "step-tilt") return step_experiment(1, 3.0);
  if (name == "step-twist") return step_experiment(0, 6.0);
  throw std::invalid_argument("unknown experiment '" + name + "'");
}

// What the thesis gives its controllers: alpha_d, beta_d and gamma_dot_d; every other reference
// (gamma_d, alpha_dot_d, beta_dot_d, qdd_d) is zero (3.1.2, 3.3).
inline Reference thesis_reference(const Reference& full) {
  Reference r;
  r.q[0] = full.q[0];
  r.q[1] = full.q[1];
  r.qd[2] = full.qd[2];
  return r;
}

// ---- Simulation ---------------------------------------------------------------------------

struct Options {
  double plant_hz = 10000.0;      // RK4 step 0.1 ms: the propeller turns 0.03 rad per step
  double controller_hz = 1000.0;  // zero-order hold between samples; must divide plant_hz
  bool saturate = true;           // clip torques at Appendix A's limits
  bool full_reference = false;    // give the controller the full reference instead of the thesis's
  rt::TorqueLimits<double> limits = rt::torque_limits_of<ThesisCh3Ideal>();  // motor torque limits (N m)
};

struct Sample {
  double t;
  Reference ref;  // the full reference
  double q[3], qd[3];
  double tau_cmd[3];   // commanded by the controller
  double tau[3];       // applied (after saturation)
  double feedback[3];  // the state-feedback term alone (v in Fig. 3.4)
};

struct StepMetrics {
  double initial, target, final_value;  // of the stepped quantity (rad or rad/s)
  double final_error;                   // target - mean over the last 10% of the run
  double rise_time_s;                   // 10% -> 90% of the step; NaN if never reached
  double overshoot;                     // fraction of the step (>= 0)
  double settling_time_s;               // last exit from +-2% of the step around the final value
};

struct Metrics {
  std::optional<double> max_beta_dev_during_alpha;  // rad; empty if alpha never moves
  std::optional<double> max_alpha_dev_during_beta;  // rad; empty if beta never moves
  double rms_error[3];                              // alpha, beta (rad), gamma_dot (rad/s)
  double peak_torque_cmd[3], peak_torque[3];        // N m, commanded and applied
  double saturated_s[3];                            // time with |commanded| > limit
  bool finite = true, in_envelope = true;
  bool bounded() const { return finite && in_envelope; }
  std::optional<StepMetrics> step;
};

struct Result {
  std::vector<Sample> log;  // one row per controller sample
  Metrics metrics;
  double simulated_s = 0.0;  // < duration if the run was stopped (not finite or out of envelope)
};

namespace detail {

inline bool in_envelope(const Experiment& e, const Vec3& q, const Vec3& qd) {
  const double m = Experiment::kAngleMargin, s = Experiment::kSpeedMargin;
  return q(0) >= e.alpha_range[0] - m && q(0) <= e.alpha_range[1] + m && q(1) >= e.beta_range[0] - m &&
         q(1) <= e.beta_range[1] + m && qd(2) >= e.speed_range[0] - s && qd(2) <= e.speed_range[1] + s;
}

inline double stepped_value(const Sample& s, int c) { return c == 2 ? s.qd[2] : s.q[c]; }
inline double stepped_target(const Sample& s, int c) { return c == 2 ? s.ref.qd[2] : s.ref.q[c]; }

inline StepMetrics step_metrics(const std::vector<Sample>& log, int c) {
  StepMetrics m{};
  m.initial = stepped_value(log.front(), c);
  m.target = stepped_target(log.back(), c);
  const size_t tail = std::max<size_t>(1, log.size() / 10);
  double sum = 0.0;
  for (size_t k = log.size() - tail; k < log.size(); ++k) sum += stepped_value(log[k], c);
  m.final_value = sum / static_cast<double>(tail);
  m.final_error = m.target - m.final_value;
  const double step = m.target - m.initial;
  double t10 = NAN, t90 = NAN, peak = 0.0;
  m.settling_time_s = 0.0;
  for (const Sample& s : log) {
    const double x = (stepped_value(s, c) - m.initial) / step;  // normalized: 0 -> 1
    if (std::isnan(t10) && x >= 0.1) t10 = s.t;
    if (std::isnan(t90) && x >= 0.9) t90 = s.t;
    peak = std::max(peak, x - 1.0);
    if (std::abs(stepped_value(s, c) - m.final_value) > 0.02 * std::abs(step)) m.settling_time_s = s.t;
  }
  m.rise_time_s = t90 - t10;
  m.overshoot = peak;
  return m;
}

}  // namespace detail

inline Metrics compute_metrics(const Experiment& e, const std::vector<Sample>& log, double controller_hz,
                               const rt::TorqueLimits<double>& limits) {
  Metrics m{};
  double sq[3] = {0, 0, 0};
  for (size_t k = 0; k < log.size(); ++k) {
    const Sample& s = log[k];
    const double err[3] = {s.ref.q[0] - s.q[0], s.ref.q[1] - s.q[1], s.ref.qd[2] - s.qd[2]};
    for (int i = 0; i < 3; ++i) {
      sq[i] += err[i] * err[i];
      m.peak_torque_cmd[i] = std::max(m.peak_torque_cmd[i], std::abs(s.tau_cmd[i]));
      m.peak_torque[i] = std::max(m.peak_torque[i], std::abs(s.tau[i]));
      // Each sample's torque is held for one controller period (the last sample is not applied).
      if (k + 1 < log.size() && std::abs(s.tau_cmd[i]) > limits.max[i]) m.saturated_s[i] += 1.0 / controller_hz;
    }
    for (const Window& w : e.alpha_stages)
      if (w.contains(s.t)) m.max_beta_dev_during_alpha = std::max(m.max_beta_dev_during_alpha.value_or(0.0), std::abs(err[1]));
    for (const Window& w : e.beta_stages)
      if (w.contains(s.t)) m.max_alpha_dev_during_beta = std::max(m.max_alpha_dev_during_beta.value_or(0.0), std::abs(err[0]));
  }
  for (int i = 0; i < 3; ++i) m.rms_error[i] = std::sqrt(sq[i] / static_cast<double>(log.size()));
  if (e.step_coordinate >= 0) m.step = detail::step_metrics(log, e.step_coordinate);
  return m;
}

// Runs `controller` (anything with compute(Reference, q, qd, ControlOutput<double>&)) on `plant`
// (anything with acceleration(q, qd, tau)), stepped by RK4.
template <class Plant, class Controller>
Result simulate(const Plant& plant, const Controller& controller, const Experiment& e, const Options& opt = {}) {
  const LoopRates rates{opt.plant_hz, opt.controller_hz};
  const long samples = std::lround(e.duration * opt.controller_hz);
  const rt::TorqueLimits<double>& limits = opt.limits;
  Result res;
  res.log.reserve(static_cast<size_t>(samples + 1));
  Vec3 q = e.q0, qd = e.qd0;
  bool finite = true, inside = true;
  const auto sample = [&](long, double t, const Vec3& q, const Vec3& qd, Vec3& tau) {
    Sample s{};
    s.t = t;
    s.ref = e.reference(t);
    const Reference given = opt.full_reference ? s.ref : thesis_reference(s.ref);
    rt::ControlOutput<double> out{};
    controller.compute(given, q.data(), qd.data(), out);
    for (int i = 0; i < 3; ++i) {
      s.q[i] = q(i);
      s.qd[i] = qd(i);
      s.tau_cmd[i] = out.tau[i];
      s.feedback[i] = out.feedback[i];
      tau(i) = clip(out.tau[i], limits.max[i], opt.saturate);
      s.tau[i] = tau(i);
    }
    res.log.push_back(s);
    res.simulated_s = t;
    finite = q.allFinite() && qd.allFinite() && tau.allFinite();
    inside = finite && detail::in_envelope(e, q, qd);
    return inside;  // the run stops at the first state outside the envelope
  };
  run_closed_loop(Rk4<Plant>{plant}, q, qd, rates, 0, samples, sample);
  res.metrics = compute_metrics(e, res.log, opt.controller_hz, limits);
  res.metrics.finite = finite;
  res.metrics.in_envelope = inside;
  return res;
}

// The same on a default-constructed plant (a generated header, the simplified plant).
template <class Plant, class Controller>
Result simulate(const Controller& controller, const Experiment& e, const Options& opt = {}) {
  return simulate(Plant{}, controller, e, opt);
}

}  // namespace ttgen::experiments::quarter
