// Stage 1: kinematics. For every body, its rotation and position in N and the Jacobians of its
// angular velocity and origin velocity, built joint by joint down the tree.
//
// Velocities are in body axes (the base yaw never appears in them). The exception are "inertial"
// coordinates — prismatic joints with no revolute joint above them (the base's x, y, z): their
// axes are constant in N, so their columns are kept apart as N-frame constants instead of being
// rotated into every body (which would drag all three base angles into every velocity).
#pragma once

#include "linalg.hpp"

namespace ttgen {

struct BodyKinematics {
  Mat3 R_PB;          // this body's axes in its parent's axes (mount * joint)
  Mat3 R_joint;       // the joint's own rotation: R_PB = R_parent_mount R_joint
  Mat3 R_NB;          // this body's axes in N
  Vec3 p_NB;          // origin in N
  Jacobian J_omega;   // angular velocity of B in N, in B axes: omega_BN_B = J_omega * qd
  Jacobian J_v;       // origin velocity in N, in B axes, without the inertial columns
};

struct Kinematics {
  std::vector<BodyKinematics> bodies;  // parallel to Model::bodies
  std::vector<Vec3> inertial_axis_N;   // per coordinate: its constant N axis if inertial, else zero
  bool is_inertial(int k) const { return !is_zero(inertial_axis_N[k]); }
};

Kinematics compute_kinematics(const Model& model);

// d e / d q_k with angles entering through s_q, c_q (chain rule: ds/dq = c, dc/dq = -s).
ex d_dq(const ex& e, const Coordinate& k);

// Exact zero test and canonical form for trigonometric polynomials: expands and rewrites
// c_q^2 = 1 - s_q^2 for every angle until nothing changes.
ex trig_canonical(const ex& e, const Model& model);

}  // namespace ttgen
