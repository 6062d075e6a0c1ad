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

// The arm's propeller axis p3 in B for given angles (the forward kinematics the IK inverts).
template <typename T>
inline void arm_thrust_direction(const ArmGeometry<T>& g, T alpha, T beta, T* p3_B) {
  T e3[3];
  linalg::cross(g.twist_axis, g.tilt_axis, e3);
  const T n[3] = {std::sin(beta), -std::sin(alpha) * std::cos(beta), std::cos(alpha) * std::cos(beta)};
  for (int r = 0; r < 3; ++r) p3_B[r] = n[0] * g.twist_axis[r] + n[1] * g.tilt_axis[r] + n[2] * e3[r];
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

// The singularity-robust alternative (thesis ch. 6's future work: damped least squares, after
// Kajita et al.): instead of inverting p3 by atan2, move the previous set-point (alpha, beta,
// w = gd^2) towards t_B by damped Gauss-Newton steps on the forward map f = w p3(alpha, beta).
// In the mount frame f's Jacobian has orthogonal columns,
//   df/dalpha = w c_beta a,  df/dbeta = w b,  df/dw = p3   (a, b, p3 orthonormal),
// so its singular values are w |c_beta|, w and 1, and the damped step is per column:
//   delta_k = sigma_k (u_k . e) / (sigma_k^2 + lambda_k^2),  e = t - f,
// with lambda_k^2 = lambda^2 (1 - (sigma_k / sigma_eps)^2) below sigma_eps and 0 above
// (Chiaverini's damping): away from the singularities it is the exact inverse (Newton steps),
// near them (a vanishing thrust w -> 0, a tilt near 90 deg c_beta -> 0) the angles move no faster
// than sigma / lambda^2 allows and the error is carried by w. The set-points stay continuous by
// construction (every call starts from the previous one) and w stays >= 0 (a thrust reversing
// through zero shrinks w and turns the arm, instead of flipping it by 180 deg in one step). w itself
// is never damped: it is the direction along the thrust, always well conditioned.
template <typename T>
struct DlsParameters {
  T sigma_eps = T(0);  // below this singular value (rad^2/s^2) the step is damped; e.g. 0.2 w_hover
  T lambda = T(0);     // the largest damping (rad^2/s^2), e.g. 0.1 w_hover
  int iterations = 3;  // Gauss-Newton steps per call
  T max_step = T(0.02);  // the largest change of alpha or beta per call (rad)
};

template <typename T>
inline ArmSetpoint<T> arm_inverse_kinematics_dls(const ArmGeometry<T>& g, const T* t_B, const ArmSetpoint<T>& from,
                                                 const DlsParameters<T>& p) {
  T v[3];
  in_mount_frame(g, t_B, v);
  T alpha = from.alpha, beta = from.beta, w = from.gamma_dot * from.gamma_dot;
  const auto damped = [&](T sigma, T projection) {
    const T l2 = sigma < p.sigma_eps ? p.lambda * p.lambda * (T(1) - (sigma / p.sigma_eps) * (sigma / p.sigma_eps)) : T(0);
    const T d = sigma * sigma + l2;
    return d > T(0) ? sigma * projection / d : T(0);
  };
  // Damping bounds a step by |e| / (2 lambda), which a large error (a reversed thrust) still makes
  // large; so each step is also clamped, to max_step per call in all (a trust region).
  const T step = p.max_step / T(p.iterations > 0 ? p.iterations : 1);
  const auto clamp = [&](T x) { return x > step ? step : (x < -step ? -step : x); };
  for (int it = 0; it < p.iterations; ++it) {
    const T sa = std::sin(alpha), ca = std::cos(alpha), sb = std::sin(beta), cb = std::cos(beta);
    const T p3[3] = {sb, -sa * cb, ca * cb};
    const T a[3] = {T(0), -ca, -sa};          // df/dalpha / (w c_beta)
    const T b[3] = {cb, sa * sb, -ca * sb};   // df/dbeta / w
    const T e[3] = {v[0] - w * p3[0], v[1] - w * p3[1], v[2] - w * p3[2]};
    // The angle columns' scale never drops below sigma_eps / 2: at w = 0 they would vanish and the arm
    // could not turn towards a reversed thrust; so it turns at a bounded rate while w is small.
    const T w_eff = w > T(0.5) * p.sigma_eps ? w : T(0.5) * p.sigma_eps;
    const T sigma_a = w_eff * std::abs(cb), sign_a = cb < T(0) ? T(-1) : T(1);
    alpha += clamp(sign_a * damped(sigma_a, linalg::dot3(a, e)));
    beta += clamp(damped(w_eff, linalg::dot3(b, e)));
    w += linalg::dot3(p3, e);
    if (w < T(0)) w = T(0);
  }
  return {alpha, beta, g.spin * std::sqrt(w)};
}

}  // namespace ttgen::runtime
