// Inverse kinematics of one twist-tilt arm (thesis 4.297-4.298, Fig. 4.4; the thesis defers it to
// its reference [17], so it is derived here from the arm chain of the model).
//
// In the arm's mount frame (columns: twist axis e1, tilt axis at alpha = 0 e2, e3 = e1 x e2, all
// from ArmGeometry) the chain twist-about-e1, tilt-about-the-twisted-e2 points the propeller axis at
//
//   p3 = R_x(alpha) R_y(beta) e3 = [s_beta, -s_alpha c_beta, c_alpha c_beta],
//
// and the arm's thrust vector is t = gd^2 p3 (allocation.hpp). So for a desired t (in B):
//   |gd| = sqrt(|t|), gd = spin |gd| (the propeller keeps its nominal direction; the thrust
//   c_p gd^2 does not depend on the sign);
//   n = t / |t| in the mount frame; two branches give the same p3:
//     (alpha, beta) with beta in [-90, 90] deg:  alpha = atan2(-n2, n3), beta = atan2(n1, rho),
//     (alpha + pi, pi - beta),                    rho = sqrt(n2^2 + n3^2);
//   each modulo 2 pi. The branch and the multiple of 2 pi nearest the current angles are taken, so
//   the set-points are continuous (no jump of 2 pi in alpha, no flip to the other branch).
// Degenerate cases, without dividing by zero:
//   - |t| <= thrust_eps: no direction; the angles stay where they are and gd = 0;
//   - rho <= axis_eps (beta near +-90 deg, p3 along the twist axis): alpha does not affect p3 and
//     is held at its current value; beta = atan2(n1, c_alpha n3 - s_alpha n2) is then the tilt that
//     points p3 as close to n as that alpha allows (exact whenever alpha is on a branch).
//
// Heap-free, exception-free, templated on the scalar.
#pragma once

#include "allocation.hpp"

#include <cmath>

namespace ttgen::runtime {

template <typename T>
struct ArmSetpoint {
  T alpha, beta, gamma_dot;  // rad, rad, rad/s
};

template <typename T>
struct IkTolerances {
  T thrust_eps = T(1e-6);  // |t| (rad^2/s^2) below which the thrust has no direction (gd < 1e-3 rad/s)
  T axis_eps = T(1e-4);    // rho below which p3 counts as along the twist axis (|beta| > 89.994 deg)
};

namespace ik_detail {
template <typename T>
inline T pi() {
  return T(3.14159265358979323846);
}
// x + 2 pi k nearest `near`.
template <typename T>
inline T nearest_turn(T x, T near) {
  const T two_pi = T(2) * pi<T>();
  return x + two_pi * std::round((near - x) / two_pi);
}
}  // namespace ik_detail

// A vector of B in the arm's mount frame (e1 twist axis, e2 tilt axis at alpha = 0, e3 = e1 x e2).
template <typename T>
inline void in_mount_frame(const ArmGeometry<T>& g, const T* x_B, T* x) {
  T e3[3];
  linalg::cross(g.twist_axis, g.tilt_axis, e3);
  x[0] = linalg::dot3(g.twist_axis, x_B);
  x[1] = linalg::dot3(g.tilt_axis, x_B);
  x[2] = linalg::dot3(e3, x_B);
}

// A vector of the arm's mount frame in B (the inverse of in_mount_frame).
template <typename T>
inline void from_mount_frame(const ArmGeometry<T>& g, const T* x, T* x_B) {
  T e3[3];
  linalg::cross(g.twist_axis, g.tilt_axis, e3);
  for (int r = 0; r < 3; ++r) x_B[r] = x[0] * g.twist_axis[r] + x[1] * g.tilt_axis[r] + x[2] * e3[r];
}

// The arm's propeller axis p3 in B for given angles (the forward kinematics the IK inverts).
template <typename T>
inline void arm_thrust_direction(const ArmGeometry<T>& g, T alpha, T beta, T* p3_B) {
  const T n[3] = {std::sin(beta), -std::sin(alpha) * std::cos(beta), std::cos(alpha) * std::cos(beta)};
  from_mount_frame(g, n, p3_B);
}

// t_B: the desired thrust vector gd^2 p3 in B; alpha_now, beta_now: the angles the branch is
// chosen nearest to (the arm's current angles).
template <typename T>
inline ArmSetpoint<T> arm_inverse_kinematics(const ArmGeometry<T>& g, const T* t_B, T alpha_now, T beta_now,
                                             const IkTolerances<T>& tol = {}) {
  using ik_detail::nearest_turn;
  using ik_detail::pi;
  T v[3];
  in_mount_frame(g, t_B, v);
  const T mag = std::sqrt(linalg::dot3(v, v));
  ArmSetpoint<T> s{alpha_now, beta_now, T(0)};
  if (!(mag > tol.thrust_eps)) return s;
  s.gamma_dot = g.spin * std::sqrt(mag);
  const T n[3] = {v[0] / mag, v[1] / mag, v[2] / mag};
  const T rho = std::sqrt(n[1] * n[1] + n[2] * n[2]);
  if (!(rho > tol.axis_eps)) {
    s.alpha = alpha_now;
    const T b = std::atan2(n[0], std::cos(alpha_now) * n[2] - std::sin(alpha_now) * n[1]);
    s.beta = nearest_turn(b, beta_now);
    return s;
  }
  const T a1 = std::atan2(-n[1], n[2]), b1 = std::atan2(n[0], rho);
  const T cand[2][2] = {{nearest_turn(a1, alpha_now), nearest_turn(b1, beta_now)},
                        {nearest_turn(a1 + pi<T>(), alpha_now), nearest_turn(pi<T>() - b1, beta_now)}};
  T best = T(0);
  for (int k = 0; k < 2; ++k) {
    const T da = cand[k][0] - alpha_now, db = cand[k][1] - beta_now, d = da * da + db * db;
    if (k == 0 || d < best) {
      best = d;
      s.alpha = cand[k][0];
      s.beta = cand[k][1];
    }
  }
  return s;
}

}  // namespace ttgen::runtime
