// The gains of the thesis's ch. 3 controllers (3.6-3.8, 3.62-3.64), designed on the host: the error
// system is a double integrator per coordinate, e_dot = [0 E; 0 0] e + [0; E] u, u = -K e, and K is
// the LQR with the thesis's weights. lqr() allocates and throws, so this is not firmware code; the
// firmware gets the resulting PdGains (runtime/controllers.hpp).
#pragma once

#include "controllers.hpp"
#include "lqr.hpp"

#include <Eigen/Dense>

namespace ttgen::runtime {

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

}  // namespace ttgen::runtime
