// Controllers of the quarter copter (thesis ch. 3, one arm, base fixed, q = [alpha, beta, gamma]):
//
//   SisoController            the three decoupled laws 3.10-3.12, designed on the simplified
//                             models 3.1-3.3 (each axis a double integrator, gravity and coupling
//                             ignored; the propeller's drag compensated);
//   ComputedTorqueController  the centralized MIMO law 3.61-3.65 over any generated model,
//                             tau = M(q) [qdd_d + Kp (q_d - q) + Kd (qd_d - qd)] + N(q, qd),
//                             N = C qd + f + d + g.
//
// Nothing here names a particular header: a controller takes a generated model's Equations type
// (or any type with the same functions), and the parameter values it needs (the simplified models,
// the torque limits) come from that header's ParameterSet and kTorqueLimit, emitted from the model
// file. Which model the thesis's controllers run on is the experiments' choice (experiments/quarter.hpp).
//
// Both take PD gains designed on the host (control_design/gains.hpp: the thesis's LQR, which
// allocates and throws). The control laws here use fixed-size storage only, no exceptions, and are
// templated on the scalar, so they compile for firmware (tests/firmware_float.cpp).
//
// Two details the thesis states in words:
//  - the propeller's position gain is dropped (3.10, and "makes the corresponding column in K_p
//    negligible" in 3.3): gamma grows without bound at ~300 rad/s, so even the LQR's 0.03 s^-2
//    would wind up; only its speed is controlled;
//  - the thesis feeds only alpha_d, beta_d and gamma_dot_d (the other references zero); compute()
//    takes the full reference and the caller decides what to give it (see experiments/quarter.hpp).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <utility>

namespace ttgen::runtime {

// Desired position, speed and acceleration of every coordinate (model order; the quarter copter's
// alpha, beta, gamma by default).
template <typename T, int N = 3>
struct JointReference {
  T q[N] = {};
  T qd[N] = {};
  T qdd[N] = {};
};

// What a control law returns: the motor torques it commands and, for plots like Fig. 3.4, the
// torque of the state-feedback term alone (v = I (kp e + kd e_dot), without the feedforward of
// qdd_d and without the nonlinear compensation n or N).
template <typename T, int N = 3>
struct ControlOutput {
  T tau[N];
  T feedback[N];
};

// PD gains in acceleration units (u = -kp e_pos - kd e_vel; 1/s^2 and 1/s), per coordinate.
template <typename T, int N = 3>
struct PdGains {
  Eigen::Matrix<T, N, N> Kp = Eigen::Matrix<T, N, N>::Zero();
  Eigen::Matrix<T, N, N> Kd = Eigen::Matrix<T, N, N>::Zero();
  template <typename U>
  PdGains<U, N> cast() const {
    PdGains<U, N> g;
    g.Kp = Kp.template cast<U>();
    g.Kd = Kd.template cast<U>();
    return g;
  }
};

// Motor torque limits (N m) per coordinate; Appendix A's for the copter's model files.
template <typename T, int N = 3>
struct TorqueLimits {
  T max[N];
};
// A generated model's limits, as its header emits them from the model file (kNoLimit = inf).
template <class Gen, typename T = double>
constexpr TorqueLimits<T, Gen::kSize> torque_limits_of() {
  TorqueLimits<T, Gen::kSize> lim{};
  for (int i = 0; i < Gen::kSize; ++i) lim.max[i] = T(Gen::torque_limit(i));
  return lim;
}

// Effective inertias and drag coefficient of the simplified models 3.1-3.3.
template <typename T>
struct SimplifiedModel {
  T inertia[3];  // I_A^x + I_S^x, I_S^y + m_P l_P^2, I_P^z
  T c_t;         // drag coefficient: n_gamma = c_t gamma_dot |gamma_dot|
};
// From a generated model's parameter values (Gen::Parameters, emitted from the model file).
template <class Gen, typename T = double>
constexpr SimplifiedModel<T> simplified_model_of() {
  using P = typename Gen::Parameters;
  return SimplifiedModel<T>{{T(P::I_A_xx + P::I_S_xx), T(P::I_S_yy + P::m_P * P::l_P * P::l_P), T(P::I_P_zz)}, T(P::c_t)};
}

// Eq. 3.9 per axis, which is 3.12 (alpha), 3.11 (beta) and 3.10 (gamma) for the thesis's
// references: tau_i = I_i [qdd_d + kp (q_d - q) + kd (qd_d - qd)] + n_i, with n = 0 for the twist
// and tilt axes and n = c_t gamma_dot |gamma_dot| for the propeller (= c_t gamma_dot^2 at the
// nominal positive spin of arm 1).
template <typename T = double>
class SisoController {
 public:
  SisoController(const PdGains<T>& gains, const SimplifiedModel<T>& model) : model_(model) {
    for (int i = 0; i < 3; ++i) {
      kp_[i] = gains.Kp(i, i);
      kd_[i] = gains.Kd(i, i);
    }
  }

  void compute(const JointReference<T>& r, const T* q, const T* qd, ControlOutput<T>& out) const {
    for (int i = 0; i < 3; ++i) {
      const T fb = kp_[i] * (r.q[i] - q[i]) + kd_[i] * (r.qd[i] - qd[i]);
      out.feedback[i] = model_.inertia[i] * fb;
      out.tau[i] = model_.inertia[i] * (r.qdd[i] + fb);
    }
    out.tau[2] += model_.c_t * qd[2] * std::abs(qd[2]);
  }

  T kp(int i) const { return kp_[i]; }
  T kd(int i) const { return kd_[i]; }

 private:
  T kp_[3], kd_[3];
  SimplifiedModel<T> model_;
};

// Eq. 3.65 over a model Gen of any size: the Equations struct of a header of generated/ with baked
// parameters, or any object with the same functions (mass_matrix, coriolis_times_qd, thrust, drag,
// gravity) and kSize, such as a host tool's evaluator of the model file's equations.
template <class Gen, typename T = double>
class ComputedTorqueController {
 public:
  static constexpr int N = Gen::kSize;
  static_assert(!Gen::kRuntimeParams, "use a header generated without --runtime-params");
  using Vec = Eigen::Matrix<T, N, 1>;
  using Mat = Eigen::Matrix<T, N, N, Eigen::RowMajor>;  // the generated arrays are row-major

  explicit ComputedTorqueController(const PdGains<T, N>& gains, Gen model = Gen())
      : Kp_(gains.Kp), Kd_(gains.Kd), model_(std::move(model)) {}

  void compute(const JointReference<T, N>& r, const T* q, const T* qd, ControlOutput<T, N>& out) const {
    Mat M;
    Vec cqd, f, d, g;
    model_.mass_matrix(q, qd, M.data());
    model_.coriolis_times_qd(q, qd, cqd.data());
    model_.thrust(q, qd, f.data());
    model_.drag(q, qd, d.data());
    model_.gravity(q, qd, g.data());
    const Eigen::Map<const Vec> qv(q), qdv(qd), q_d(r.q), qd_d(r.qd), qdd_d(r.qdd);
    const Vec fb = Kp_ * (q_d - qv) + Kd_ * (qd_d - qdv);  // = -u (3.64)
    const Vec v = M * fb;
    const Vec tau = M * (qdd_d + fb) + cqd + f + d + g;
    for (int i = 0; i < N; ++i) {
      out.feedback[i] = v(i);
      out.tau[i] = tau(i);
    }
  }

  const Eigen::Matrix<T, N, N>& Kp() const { return Kp_; }
  const Eigen::Matrix<T, N, N>& Kd() const { return Kd_; }

 private:
  Eigen::Matrix<T, N, N> Kp_, Kd_;
  Gen model_;
};

}  // namespace ttgen::runtime
