// Gains of the spherical copter's attitude law (thesis 4.9): LQR on the feedback-linearized double
// integrator e_dot = [0 E; 0 0] e + [0; E] u over all 3 + 3N coordinates, with the thesis's weights
// Q_B = diag(10, 10, 10, 5, 5, 5), R_B = E3 for the base and ch. 3's Q_arm = diag(10, 10, 1e-6,
// 0.1, 0.1, 1), R_arm = diag(0.1, 1e-3, 1e-3) for each arm. The propeller's position gain is dropped
// (as in 3.3). Host side (Eigen, allocates); the controller takes the resulting per-coordinate gains.
#pragma once

#include "gains.hpp"
#include "lqr.hpp"

#include <Eigen/Dense>

namespace ttgen::runtime {

struct AttitudeWeights {
  double Q_B[6] = {10.0, 10.0, 10.0, 5.0, 5.0, 5.0};  // [psi theta phi] positions, then speeds
  double R_B[3] = {1.0, 1.0, 1.0};
  MimoWeights arm{};  // per arm: [alpha beta gamma] positions, then speeds; R per motor
};

struct AttitudeGains {
  Eigen::MatrixXd Kp, Kd;  // n x n (u = -Kp e_pos - Kd e_vel)
};

// The design on the whole 2n-state system (n = 3 + 3 arms), gamma columns of Kp zeroed.
inline AttitudeGains design_attitude_gains(int arms, const AttitudeWeights& w = {}) {
  const int n = 3 + 3 * arms;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n), B = Eigen::MatrixXd::Zero(2 * n, n);
  A.topRightCorner(n, n).setIdentity();
  B.bottomRows(n).setIdentity();
  Eigen::VectorXd q(2 * n), r(n);
  for (int k = 0; k < 3; ++k) {
    q(k) = w.Q_B[k];
    q(n + k) = w.Q_B[3 + k];
    r(k) = w.R_B[k];
  }
  for (int i = 0; i < arms; ++i)
    for (int j = 0; j < 3; ++j) {
      q(3 + 3 * i + j) = w.arm.Q[j];
      q(n + 3 + 3 * i + j) = w.arm.Q[3 + j];
      r(3 + 3 * i + j) = w.arm.R[j];
    }
  const Eigen::MatrixXd K = lqr(A, B, q.asDiagonal(), r.asDiagonal()).K;
  AttitudeGains g{K.leftCols(n), K.rightCols(n)};
  for (int i = 0; i < arms; ++i) g.Kp.col(5 + 3 * i).setZero();
  return g;
}

}  // namespace ttgen::runtime
