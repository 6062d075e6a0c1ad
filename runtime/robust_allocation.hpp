// The singularity-robust allocation (--allocation robust; thesis ch. 6's future work): the wrench
// mapper and the arms' inverse kinematics solved together, by damped least squares on the arms'
// set-points (alpha_i, beta_i, w_i = gd_i^2) instead of thrust vectors first (A^+) and angles after
// (atan2).
//
// Why together: A^+ gives each arm the least-norm thrust vector whatever the arm's pose, so near an
// arm's singularity (a tilt near 90 deg, where the twist no longer moves p3; a thrust near zero) it
// asks that arm for a thrust change it can only make by swinging its twist, and per-arm damping
// then leaves the difference undelivered: the wrench is wrong and the attitude loop pays. Solved
// together, the same wrench comes from the arms that can deliver it.
//
// One damped Gauss-Newton step from the previous set-points x, per iteration. In the base frame the
// arm's thrust vector t_i = w_i p3_i(alpha_i, beta_i) changes as
//   dt_i = w_i c_beta a_i dalpha + w_i b_i dbeta + p3_i dw,   (a, b, p3 orthonormal;
// arm_inverse_kinematics.hpp), so with x scaled by w_s (the hover w: a change of w_s weighs like one
// radian) the thrust Jacobian J (12 x 12, block diagonal) has the columns
//   (w_i / w_s) c_beta a_i,  (w_i / w_s) b_i,  p3_i,
// and the wrench's is B = A J / (c_p w_s). The step minimizes
//   |dx|^2 + rho |B dx - e|^2 + mu |J dx - r|^2,   e = (u - A t) / (c_p w_s),  r = (t* - t) / w_s:
// the wrench error e weighted by rho (large: the wrench is met), a pull mu towards the thesis's
// least-norm thrusts t* = A^+ u (which away from singularities makes the fixed point t = A^+ u, the
// thesis's allocation), and the step's own size (the damping: a direction no arm can move in costs a
// step and earns nothing, so it is not taken). A 12 x 12 Cholesky solve.
//   - an arm's w_i in its angle columns never drops below w_floor, so an arm at zero thrust can
//     still turn (a thrust reversing through zero shrinks w and turns the arm, instead of flipping
//     it by 180 deg in one step as atan2 does); w stays >= 0;
//   - each angle step is clamped to max_step per call (a trust region: damping bounds a step only
//     by |e| / (2 sqrt(rho)), and a reversed thrust makes e large).
// The set-points are continuous by construction: every call starts from the previous ones.
// A failed arm (Allocation::failed) has w = 0 and its angles are not stepped: it makes no thrust
// and its twist and tilt stay where they were (A's zero columns leave them out of the wrench).
//
// Heap-free, exception-free, no Eigen: plain arrays, templated on the scalar.
#pragma once

#include "allocation.hpp"
#include "arm_inverse_kinematics.hpp"

#include <cmath>

namespace ttgen::runtime {

template <typename T>
struct RobustAllocationParameters {
  T w_scale = T(0);          // w_s (rad^2/s^2): a change of w that weighs like one radian; the hover w
  T w_floor = T(0);          // the angle columns' smallest w (rad^2/s^2), e.g. 0.1 w_s
  T wrench_weight = T(1e4);  // rho
  T pull = T(0.1);           // mu
  int iterations = 2;        // Gauss-Newton steps per call
  T max_step = T(0.02);      // the largest change of alpha or beta per call (rad)
};

// from / to: the arms' set-points (alpha, beta, gd) before and after; u: the wrench [F_B; tau_B].
// Writes t, the thrust vectors (gd_i^2 p3_i in B) the new set-points make.
template <typename T, int NArms>
inline void robust_allocation(const Allocation<T, NArms>& alloc, const ArmGeometry<T> (&arms)[NArms], const T* u,
                              const ArmSetpoint<T> (&from)[NArms], const RobustAllocationParameters<T>& p,
                              ArmSetpoint<T> (&to)[NArms], T* t) {
  constexpr int n = 3 * NArms;
  const T c_p = alloc.c_p();
  T t_star[n];
  alloc.thrust_vectors(u, t_star);
  T x[NArms][3];
  for (int i = 0; i < NArms; ++i) {
    x[i][0] = from[i].alpha;
    x[i][1] = from[i].beta;
    x[i][2] = alloc.failed(i) ? T(0) : from[i].gamma_dot * from[i].gamma_dot;
  }
  const T ws = p.w_scale;
  const T step_limit = p.max_step / T(p.iterations > 0 ? p.iterations : 1);
  const auto clamp = [&](T v) { return v > step_limit ? step_limit : (v < -step_limit ? -step_limit : v); };
  for (int it = 0; it < p.iterations; ++it) {
    T J[n][3];  // column k of the thrust Jacobian (its arm's 3 rows only: J is block diagonal)
    for (int i = 0; i < NArms; ++i) {
      const T sa = std::sin(x[i][0]), ca = std::cos(x[i][0]), sb = std::sin(x[i][1]), cb = std::cos(x[i][1]);
      const T p3[3] = {sb, -sa * cb, ca * cb}, a[3] = {T(0), -ca, -sa}, b[3] = {cb, sa * sb, -ca * sb};
      const T w_eff = (x[i][2] > p.w_floor ? x[i][2] : p.w_floor) / ws;
      const T col_alpha[3] = {w_eff * cb * a[0], w_eff * cb * a[1], w_eff * cb * a[2]};
      const T col_beta[3] = {w_eff * b[0], w_eff * b[1], w_eff * b[2]};
      from_mount_frame(arms[i], col_alpha, J[3 * i]);
      from_mount_frame(arms[i], col_beta, J[3 * i + 1]);
      from_mount_frame(arms[i], p3, J[3 * i + 2]);  // p3 in B
      for (int r = 0; r < 3; ++r) t[3 * i + r] = x[i][2] * J[3 * i + 2][r];
    }
    T At[6];
    alloc.wrench(t, At);
    T e[6];
    for (int r = 0; r < 6; ++r) e[r] = (u[r] - At[r]) / (c_p * ws);
    // B = A J / c_p (the 1 / w_s is in J's scaling of x and e's).
    T B[6][n];
    for (int k = 0; k < n; ++k) {
      const int arm = k / 3;
      for (int r = 0; r < 6; ++r) {
        T s = T(0);
        for (int j = 0; j < 3; ++j) s += alloc.A(r, 3 * arm + j) * J[k][j];
        B[r][k] = s / c_p;
      }
    }
    T H[n][n], g[n];
    for (int k = 0; k < n; ++k) {
      const int arm = k / 3;
      T rk = T(0);
      for (int j = 0; j < 3; ++j) rk += J[k][j] * (t_star[3 * arm + j] - t[3 * arm + j]) / ws;
      T gk = p.pull * rk;
      for (int r = 0; r < 6; ++r) gk += p.wrench_weight * B[r][k] * e[r];
      g[k] = gk;
      for (int l = 0; l <= k; ++l) {
        T s = T(0);
        for (int r = 0; r < 6; ++r) s += B[r][k] * B[r][l];
        s *= p.wrench_weight;
        if (l / 3 == arm) s += p.pull * linalg::dot3(J[k], J[l]);
        if (l == k) s += T(1);
        H[k][l] = H[l][k] = s;
      }
    }
    if (!linalg::cholesky<T, n>(H)) break;  // H >= I: only a non-finite input gets here
    linalg::cholesky_solve<T, n>(H, g);
    for (int i = 0; i < NArms; ++i) {
      if (alloc.failed(i)) continue;
      x[i][0] += clamp(g[3 * i]);
      x[i][1] += clamp(g[3 * i + 1]);
      x[i][2] += ws * g[3 * i + 2];
      if (x[i][2] < T(0)) x[i][2] = T(0);
    }
  }
  for (int i = 0; i < NArms; ++i) {
    to[i] = {x[i][0], x[i][1], arms[i].spin * std::sqrt(x[i][2])};
    T p3[3];
    arm_thrust_direction(arms[i], x[i][0], x[i][1], p3);
    for (int r = 0; r < 3; ++r) t[3 * i + r] = x[i][2] * p3[r];
  }
}

}  // namespace ttgen::runtime
