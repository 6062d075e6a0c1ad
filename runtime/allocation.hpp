// The wrench mapper of the twist-tilt copter (thesis 2.23-2.27) for any number of arms.
//
// Each arm i puts a thrust c_p gd_i^2 p3_i through its tilt pivot and a drag torque
// -c_t gd_i |gd_i| p3_i = -spin_i c_t gd_i^2 p3_i on the base (spin_i = +-1 is the nominal spin
// direction of its propeller, eq. 2.15's (-1)^i for the thesis's copter). With the thrust vectors
// t_i = gd_i^2 p3_i (in base coordinates B) the base wrench is linear in t (2.25):
//
//   u = [F_B; tau_B] = A t,   A = [c_p E3 ... c_p E3; J_1 ... J_n],
//   J_i = c_p [r_i]x - spin_i c_t E3                                    (2.26)
//
// where r_i is the tilt pivot of arm i in B (the thrust line passes through it for every alpha,
// beta: the hub is on the spin axis, l_P from the pivot). The thesis's r_i = l_S b1^i is this for
// its four arms at 90 deg; here r_i and the mount axes are data (ArmGeometry), filled by the host
// from the model file. The least-norm thrust vectors are t = A^+ u, A^+ = A^T (A A^T)^-1 (2.27).
//
// A failed arm (a stopped propeller: no thrust, no drag) has zero columns in A, so A^+ gives it
// exactly zero thrust and t = A^+ u is the least-norm solution over the remaining arms, which
// must then still span the wrench (rank 6: a hexacopter without any one arm does, hovering with
// every thrust within 6 deg of b3; the thesis's quad without one arm does, but hovers with the
// opposite arm's thrust 78 deg off b3; without two opposite arms it does not).
//
// Heap-free, exception-free, no Eigen: plain arrays, templated on the scalar (firmware).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace ttgen::runtime {

// One arm's geometry in the base frame B at the zero pose (alpha = beta = 0).
template <typename T>
struct ArmGeometry {
  T twist_axis[3];  // unit twist axis in B (b1^i of eq. 2.6)
  T tilt_axis[3];   // unit tilt axis in B at alpha = 0 (b2^i)
  T pivot[3];       // where the twist and tilt axes meet (on the thrust line), in B (m)
  T spin;           // +1 or -1: the nominal spin direction of the propeller about p3
};

namespace linalg {

template <typename T>
inline void cross(const T* a, const T* b, T* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
template <typename T>
inline T dot3(const T* a, const T* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// In-place Cholesky factor (lower) of the symmetric n x n row-major matrix G; false if not
// positive definite.
template <typename T, int N>
inline bool cholesky(T (&G)[N][N]) {
  for (int j = 0; j < N; ++j) {
    T s = G[j][j];
    for (int k = 0; k < j; ++k) s -= G[j][k] * G[j][k];
    if (!(s > T(0))) return false;
    G[j][j] = std::sqrt(s);
    for (int i = j + 1; i < N; ++i) {
      T t = G[i][j];
      for (int k = 0; k < j; ++k) t -= G[i][k] * G[j][k];
      G[i][j] = t / G[j][j];
    }
  }
  return true;
}
// Solves L L^T x = b in place (b becomes x), L from cholesky().
template <typename T, int N>
inline void cholesky_solve(const T (&L)[N][N], T* b) {
  for (int i = 0; i < N; ++i) {
    T s = b[i];
    for (int k = 0; k < i; ++k) s -= L[i][k] * b[k];
    b[i] = s / L[i][i];
  }
  for (int i = N - 1; i >= 0; --i) {
    T s = b[i];
    for (int k = i + 1; k < N; ++k) s -= L[k][i] * b[k];
    b[i] = s / L[i][i];
  }
}

}  // namespace linalg

template <typename T, int NArms>
class Allocation {
 public:
  static constexpr int kArms = NArms;
  static constexpr int kCols = 3 * NArms;
  static_assert(NArms <= 32, "one bit per arm in the failed-arm mask");

  // Builds A and A^+ with the arms whose bits are set in failed_arms (bit i: arm i) left out;
  // false (and A^+ zero: no thrust at all) if A does not have full row rank 6.
  bool configure(const ArmGeometry<T> (&arms)[NArms], T c_p, T c_t, std::uint32_t failed_arms = 0) {
    c_p_ = c_p;
    failed_arms_ = failed_arms;
    for (int i = 0; i < NArms; ++i) {
      const ArmGeometry<T>& g = arms[i];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          const T e = r == c ? T(1) : T(0);
          A_[r][3 * i + c] = c_p * e;
          A_[3 + r][3 * i + c] = -g.spin * c_t * e;
        }
      // c_p [r]x: column c is c_p (r x e_c).
      for (int c = 0; c < 3; ++c) {
        T e[3] = {T(0), T(0), T(0)}, x[3];
        e[c] = T(1);
        linalg::cross(g.pivot, e, x);
        for (int r = 0; r < 3; ++r) A_[3 + r][3 * i + c] += c_p * x[r];
      }
      if (failed(i))
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 3; ++c) A_[r][3 * i + c] = T(0);
    }
    T G[6][6], diagonal[6];
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        T s = T(0);
        for (int k = 0; k < kCols; ++k) s += A_[r][k] * A_[c][k];
        G[r][c] = s;
      }
    for (int r = 0; r < 6; ++r) diagonal[r] = G[r][r];
    ok_ = linalg::cholesky(G);
    // Rank 6 to round-off: pivot j of the Cholesky factor, squared and over G_jj, is sin^2 of the
    // angle between row j of A and the span of rows 0..j-1; it is at round-off level (-2e-16 in
    // double for the quad without two opposite arms) where the rows are dependent, and 0.67 for
    // the quad without one arm.
    const T rank_tolerance = T(1000) * std::numeric_limits<T>::epsilon();
    for (int r = 0; ok_ && r < 6; ++r) ok_ = G[r][r] * G[r][r] > rank_tolerance * diagonal[r];
    // A^+ = A^T G^-1: row k of A^+ is G^-1 (row k of A^T), G symmetric.
    for (int k = 0; k < kCols; ++k) {
      T x[6] = {};
      if (ok_) {
        for (int r = 0; r < 6; ++r) x[r] = A_[r][k];
        linalg::cholesky_solve(G, x);
      }
      for (int r = 0; r < 6; ++r) pinv_[k][r] = x[r];
    }
    return ok_;
  }

  bool ok() const { return ok_; }
  T c_p() const { return c_p_; }
  bool failed(int arm) const { return (failed_arms_ >> arm) & 1u; }
  std::uint32_t failed_arms() const { return failed_arms_; }
  T A(int r, int c) const { return A_[r][c]; }
  T pinv(int r, int c) const { return pinv_[r][c]; }

  // t = A^+ u: the least-norm thrust vectors (gd_i^2 p3_i in B, 3 per arm) for u = [F_B; tau_B].
  void thrust_vectors(const T* u, T* t) const {
    for (int k = 0; k < kCols; ++k) {
      T s = T(0);
      for (int r = 0; r < 6; ++r) s += pinv_[k][r] * u[r];
      t[k] = s;
    }
  }
  // u = A t: the wrench the thrust vectors put on the base.
  void wrench(const T* t, T* u) const {
    for (int r = 0; r < 6; ++r) {
      T s = T(0);
      for (int k = 0; k < kCols; ++k) s += A_[r][k] * t[k];
      u[r] = s;
    }
  }

 private:
  T A_[6][kCols] = {};
  T pinv_[kCols][6] = {};
  T c_p_ = T(0);
  std::uint32_t failed_arms_ = 0;
  bool ok_ = false;
};

}  // namespace ttgen::runtime
