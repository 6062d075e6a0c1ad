// Controllers of the quarter copter (thesis ch. 3, one arm, base fixed, q = [alpha, beta, gamma]):
//
//   SisoController            the three decoupled laws 3.10-3.12, designed on the simplified
//                             models 3.1-3.3 (each axis a double integrator, gravity and coupling
//                             ignored; the propeller's drag compensated);
//   ComputedTorqueController  the centralized MIMO law 3.61-3.65 over any generated model,
//                             tau = M(q) [qdd_d + Kp (q_d - q) + Kd (qd_d - qd)] + N(q, qd),
//                             N = C qd + f + d + g. MimoController is it over the thesis-ch3 model
//                             with the ideal parameters, as in the thesis.
//
// Both take the same error-state LQR design (3.6-3.8, 3.62-3.64): the error system is a double
// integrator per coordinate, e_dot = [0 E; 0 0] e + [0; E] u, u = -K e, with the thesis's weights.
// Gains are designed once at construction by lqr() (host side, allocates); the control law itself
// (compute) uses fixed-size storage only and is templated on the scalar, so it runs in firmware.
//
// Two details the thesis states in words:
//  - the propeller's position gain is dropped (3.10, and "makes the corresponding column in K_p
//    negligible" in 3.3): gamma grows without bound at ~300 rad/s, so even the LQR's 0.03 s^-2
//    would wind up; only its speed is controlled;
//  - the thesis feeds only alpha_d, beta_d and gamma_dot_d (the other references zero); compute()
//    takes the full reference and the caller decides what to give it (see simulation.hpp).
#pragma once

#include "lqr.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <utility>

namespace ttgen::runtime {

// Desired position, speed and acceleration of every coordinate (model order alpha, beta, gamma).
template <typename T>
struct JointReference {
  T q[3] = {T(0), T(0), T(0)};
  T qd[3] = {T(0), T(0), T(0)};
  T qdd[3] = {T(0), T(0), T(0)};
};

// What a control law returns: the motor torques it commands and, for plots like Fig. 3.4, the
// torque of the state-feedback term alone (v = I (kp e + kd e_dot), without the feedforward of
// qdd_d and without the nonlinear compensation n or N).
template <typename T>
struct ControlOutput {
  T tau[3];
  T feedback[3];
};

// LQR weights of one axis's error system [q_d - q; qd_d - qd]: Q = diag(q_pos, q_vel), R = r.
struct AxisWeights {
  double q_pos, q_vel, r;
};

// Section 3.1.2: Q_alpha = Q_beta = diag(10, 0.1), R_alpha = 0.1, R_beta = 1e-3,
// Q_gamma = diag(1e-6, 1), R_gamma = 1e-3.
struct SisoWeights {
  AxisWeights alpha{10.0, 0.1, 0.1};
  AxisWeights beta{10.0, 0.1, 1e-3};
  AxisWeights gamma{1e-6, 1.0, 1e-3};
};

// Section 3.3: the same weights rearranged, Q = diag(10, 10, 1e-6, 0.1, 0.1, 1),
// R = diag(0.1, 1e-3, 1e-3), over e = [q_d - q; qd_d - qd].
struct MimoWeights {
  double Q[6] = {10.0, 10.0, 1e-6, 0.1, 0.1, 1.0};
  double R[3] = {0.1, 1e-3, 1e-3};
};

// PD gains in acceleration units (u = -kp e_pos - kd e_vel; 1/s^2 and 1/s), per coordinate.
template <typename T>
struct PdGains {
  Eigen::Matrix<T, 3, 3> Kp = Eigen::Matrix<T, 3, 3>::Zero();
  Eigen::Matrix<T, 3, 3> Kd = Eigen::Matrix<T, 3, 3>::Zero();
  template <typename U>
  PdGains<U> cast() const {
    PdGains<U> g;
    g.Kp = Kp.template cast<U>();
    g.Kd = Kd.template cast<U>();
    return g;
  }
};

// LQR of one axis's double-integrator error system (3.7): returns {kp, kd}.
inline Eigen::RowVector2d design_axis(const AxisWeights& w) {
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << w.q_pos, 0, 0, w.q_vel;
  R << w.r;
  return lqr(A, B, Q, R).K;
}

// The three SISO designs of 3.1.2; the propeller's position gain dropped (3.10).
inline PdGains<double> design_siso_gains(const SisoWeights& w = {}) {
  PdGains<double> g;
  const AxisWeights axes[3] = {w.alpha, w.beta, w.gamma};
  for (int i = 0; i < 3; ++i) {
    const Eigen::RowVector2d k = design_axis(axes[i]);
    g.Kp(i, i) = k(0);
    g.Kd(i, i) = k(1);
  }
  g.Kp(2, 2) = 0.0;
  return g;
}

// The MIMO design of 3.3 on the 6-state error system 3.63; the gamma column of Kp dropped.
// (The error system and the weights are block-diagonal, so this equals the SISO gains; the
// design is still done on the full system, as the thesis did.)
inline PdGains<double> design_mimo_gains(const MimoWeights& w = {}) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6), B = Eigen::MatrixXd::Zero(6, 3);
  A.topRightCorner(3, 3).setIdentity();
  B.bottomRows(3).setIdentity();
  Eigen::MatrixXd Q = Eigen::Map<const Eigen::VectorXd>(w.Q, 6).asDiagonal();
  Eigen::MatrixXd R = Eigen::Map<const Eigen::VectorXd>(w.R, 3).asDiagonal();
  const Eigen::MatrixXd K = lqr(A, B, Q, R).K;
  PdGains<double> g;
  g.Kp = K.leftCols(3);
  g.Kd = K.rightCols(3);
  g.Kp.col(2).setZero();
  return g;
}

// The ideal parameter set, as compiled into the runtime-parameter header.
template <typename T>
constexpr ttgen_generated::twist_tilt_quarter_thesis_ch3_ideal_runtime::Params<T> ideal_params() {
  return ttgen_generated::twist_tilt_quarter_thesis_ch3_ideal_runtime::default_params<T>();
}

// Appendix A's motor torque limits (N m): twist, tilt, propeller.
template <typename T>
struct TorqueLimits {
  T max[3];
};
template <typename T>
constexpr TorqueLimits<T> appendix_a_torque_limits() {
  constexpr auto p = ideal_params<T>();
  return TorqueLimits<T>{{p.tau_alpha_max, p.tau_beta_max, p.tau_gamma_max}};
}

// Effective inertias and drag coefficient of the simplified models 3.1-3.3.
template <typename T>
struct SimplifiedModel {
  T inertia[3];  // I_A^x + I_S^x, I_S^y + m_P l_P^2, I_P^z
  T c_t;         // drag coefficient: n_gamma = c_t gamma_dot |gamma_dot|
};
template <typename T>
constexpr SimplifiedModel<T> thesis_simplified_model() {
  constexpr auto p = ideal_params<T>();
  return SimplifiedModel<T>{{p.I_A_xx + p.I_S_xx, p.I_S_yy + p.m_P * p.l_P * p.l_P, p.I_P_zz}, p.c_t};
}

// Eq. 3.9 per axis, which is 3.12 (alpha), 3.11 (beta) and 3.10 (gamma) for the thesis's
// references: tau_i = I_i [qdd_d + kp (q_d - q) + kd (qd_d - qd)] + n_i, with n = 0 for the twist
// and tilt axes and n = c_t gamma_dot |gamma_dot| for the propeller (= c_t gamma_dot^2 at the
// nominal positive spin of arm 1).
template <typename T = double>
class SisoController {
 public:
  explicit SisoController(const PdGains<T>& gains = design_siso_gains().template cast<T>(),
                          const SimplifiedModel<T>& model = thesis_simplified_model<T>())
      : model_(model) {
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

// Eq. 3.65 over a model Gen: the Equations struct of a header of generated/ with baked parameters,
// or any object with the same functions (mass_matrix, coriolis_times_qd, thrust, drag, gravity)
// and kSize, such as a host tool's evaluator of the model file's equations.
template <class Gen, typename T = double>
class ComputedTorqueController {
 public:
  static_assert(Gen::kSize == 3, "the quarter copter's controller: q = [alpha, beta, gamma]");
  static_assert(!Gen::kRuntimeParams, "use a header generated without --runtime-params");
  using Vec = Eigen::Matrix<T, 3, 1>;
  using Mat = Eigen::Matrix<T, 3, 3, Eigen::RowMajor>;  // the generated arrays are row-major

  explicit ComputedTorqueController(const PdGains<T>& gains = design_mimo_gains().template cast<T>(), Gen model = Gen())
      : Kp_(gains.Kp), Kd_(gains.Kd), model_(std::move(model)) {}

  void compute(const JointReference<T>& r, const T* q, const T* qd, ControlOutput<T>& out) const {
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
    for (int i = 0; i < 3; ++i) {
      out.feedback[i] = v(i);
      out.tau[i] = tau(i);
    }
  }

  const Eigen::Matrix<T, 3, 3>& Kp() const { return Kp_; }
  const Eigen::Matrix<T, 3, 3>& Kd() const { return Kd_; }

 private:
  Eigen::Matrix<T, 3, 3> Kp_, Kd_;
  Gen model_;
};

// The thesis's MIMO controller: model thesis-ch3 (spin-dominant-propeller, symmetric-shaft) with
// the ideal parameters.
template <typename T = double>
using MimoController = ComputedTorqueController<ttgen_generated::twist_tilt_quarter_thesis_ch3_ideal::Equations, T>;

}  // namespace ttgen::runtime
