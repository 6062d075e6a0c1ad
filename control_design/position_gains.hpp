// Gains of the full copter's LQI position law (thesis 5.21-5.23): LQR on 5.22 per axis, with the
// state [p - p_d, pd - pd_d, e_i], e_i = int (p_d - p) dt, and the thesis's weights
// Q_p = diag(1, 20, 5) per axis (5.3: diag(1, 1, 1, 20, 20, 20, 5, 5, 5)), R_p = 0.1.
//
// The input is the force Xi through m pdd = Xi - W (5.16), so B = [0; 1/m; 0]: 5.19 and 5.22 print
// E3 for 1/m, which 5.16 contradicts (their Xi would be an acceleration); we follow 5.16. The axes
// are decoupled and alike, so the 9-state design is three copies of this one.
// Host side (Eigen); the controller takes the resulting gains divided by m (an acceleration law).
#pragma once

#include "lqr.hpp"

#include <Eigen/Dense>

namespace ttgen::runtime {

struct PositionWeights {
  double Q[3] = {1.0, 20.0, 5.0};  // position, speed, integrated error
  double R = 0.1;
};

// Xi = W + m pdd_d - K1 (p - p_d) - K2 (pd - pd_d) + K3 e_i per axis (N/m, N s/m, N/(m s)).
struct PositionGains {
  double K1 = 0, K2 = 0, K3 = 0;
};

inline PositionGains design_position_gains(double mass, const PositionWeights& w = {}) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = 1.0;
  A(2, 0) = -1.0;  // e_i' = p_d - p
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 1);
  B(1, 0) = 1.0 / mass;
  const Eigen::Vector3d q(w.Q[0], w.Q[1], w.Q[2]);
  const Eigen::MatrixXd K = lqr(A, B, q.asDiagonal(), Eigen::MatrixXd::Constant(1, 1, w.R)).K;
  return {K(0, 0), K(0, 1), -K(0, 2)};
}

}  // namespace ttgen::runtime
