// A payload the plant carries and the controller does not know: a point mass m_p rigidly fixed at
// r_B in the base frame B, added to a model's equations M(q) qdd + C qd + f + d + g = tau exactly
// (what deriving the model file with the mass on a fixed joint gives, tests/test_payload.cpp).
//
// The base's coordinates come first: q = [x, y, z, psi, theta, phi, ...] for the free base (p_B,
// the position of B's origin in N, then Z-Y-X Euler angles, R_NB = Rz(psi) Ry(theta) Rx(phi)), or
// q = [psi, theta, phi, ...] for the spherical base (B's origin fixed at N's). The payload is at
//   p_N = p_B + R_NB r_B,   pdot_N = J_p qd,   J_p = dp_N/dq  (3 x n, nonzero in the base's columns),
// and its kinetic and potential energy, T = m_p/2 |J_p qd|^2 and U = m_p g0 p_N.z, add
//   dM    = m_p J_p^T J_p,
//   dbias = m_p J_p^T (Jdot_p qd)   (its velocity-product terms, the part of C qd it adds),
//   dg    = -m_p J_p^T g_N,  g_N = [0, 0, -g0]   (dU/dq: g is the gravity force moved to the left).
// J_p's angular columns are a_k x s_N, with s_N = R_NB r_B and a_k the Euler angles' axes in N;
// Jdot_p qd = alpha x s_N + omega x (omega x s_N) with omega = sum a_k qd_k and alpha omega's rate
// at qdd = 0, both analytic (exact to rounding).
//
// Attaching it: at the attach instant the payload is caught moving with its attachment point, so no
// impulse acts: q and qd are continuous, and the system's momentum grows by the payload's own,
// m_p pdot_N. From then on the equations are the augmented ones. (A payload caught at rest in N
// would instead make qd jump, (M + dM) qd+ = M qd-; near hover the two hardly differ.)
//
// It is added to the plant only: the controller keeps the nominal model, so the payload (20 % more
// mass, its weight acting off the base's centre) is an unknown disturbance its loops must reject.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttgen::experiments {

struct PointMass {
  double mass;    // m_p, kg
  double r_B[3];  // its position in the base frame B, from B's origin, m
  double g0;      // gravity, along -z of N, m/s^2
};

namespace payload_detail {
inline void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
}  // namespace payload_detail

// Adds the payload's dM into M (row-major n x n) and its dbias + dg into bias (the sum
// C qd + f + d + g), at the state q, qd of n coordinates whose first base_size (6: free base, 3:
// spherical) are the base's. Either output may be nullptr. No allocation.
inline void add_payload(const PointMass& payload, int base_size, const double* q, const double* qd, int n, double* M,
                        double* bias) {
  using payload_detail::cross;
  using payload_detail::dot;
  if ((base_size != 6 && base_size != 3) || n < base_size)
    throw std::invalid_argument("add_payload: the base has 6 (free) or 3 (spherical) coordinates, first of q");
  const int angles = base_size - 3;  // psi's index
  const double spsi = std::sin(q[angles]), cpsi = std::cos(q[angles]);
  const double sth = std::sin(q[angles + 1]), cth = std::cos(q[angles + 1]);
  const double sphi = std::sin(q[angles + 2]), cphi = std::cos(q[angles + 2]);
  const double R_NB[3][3] = {{cpsi * cth, cpsi * sth * sphi - spsi * cphi, cpsi * sth * cphi + spsi * sphi},
                             {spsi * cth, spsi * sth * sphi + cpsi * cphi, spsi * sth * cphi - cpsi * sphi},
                             {-sth, cth * sphi, cth * cphi}};
  double s_N[3];  // the payload from B's origin, in N
  for (int i = 0; i < 3; ++i) s_N[i] = dot(R_NB[i], payload.r_B);

  // The Euler angles' axes in N: psi about N's z, theta about the yawed y, phi about B's x.
  const double axis_N[3][3] = {{0, 0, 1}, {-spsi, cpsi, 0}, {R_NB[0][0], R_NB[1][0], R_NB[2][0]}};
  // J_p's columns: x, y, z (free base) move the payload as themselves, an angle q_k by a_k x s_N.
  double J_p[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < 3; ++k) cross(axis_N[k], s_N, J_p[angles + k]);

  // Each axis turns with the angular velocity of the frames before it (theta's with psi's, phi's
  // with both): d(a_k)/dt = omega_before_k x a_k, and alpha = sum qd_k d(a_k)/dt.
  double omega_N[3] = {0, 0, 0}, alpha_N[3] = {0, 0, 0}, turn[3];
  for (int k = 0; k < 3; ++k) {
    const double rate = qd[angles + k];
    cross(omega_N, axis_N[k], turn);
    for (int i = 0; i < 3; ++i) alpha_N[i] += rate * turn[i], omega_N[i] += rate * axis_N[k][i];
  }

  if (M)
    for (int i = 0; i < base_size; ++i)
      for (int j = 0; j < base_size; ++j) M[i * n + j] += payload.mass * dot(J_p[i], J_p[j]);
  if (bias) {
    // The force on the payload that makes Jdot_p qd against gravity, m_p (Jdot_p qd - g_N), as
    // generalized forces: J_p^T.
    double tangential[3], omega_x_s[3], centripetal[3], force_N[3];
    cross(alpha_N, s_N, tangential);
    cross(omega_N, s_N, omega_x_s);
    cross(omega_N, omega_x_s, centripetal);
    for (int i = 0; i < 3; ++i) force_N[i] = payload.mass * (tangential[i] + centripetal[i]);
    force_N[2] += payload.mass * payload.g0;
    for (int i = 0; i < base_size; ++i) bias[i] += dot(J_p[i], force_N);
  }
}

// A model (the five functions RigidPlant calls, attitude_plant.hpp) meeting an experiment's event
// in the plant only: once `attached`, the payload (dM in mass_matrix, dbias + dg in gravity: the
// plant subtracts only their sum); once `failed_propeller` (a coordinate) is set, that propeller's
// thrust and drag are gone (both are functions of its speed alone, zero at rest: evaluated with it 0).
// The flags are the run's state, switched by the closed loop at the event.
template <class Model>
struct Disturbed : Model {
  mutable PointMass payload{};
  mutable int base_size = 6;
  mutable bool attached = false;
  mutable int failed_propeller = -1;
  void mass_matrix(const double* q, const double* qd, double* M) const {
    Model::mass_matrix(q, qd, M);
    if (attached) add_payload(payload, base_size, q, qd, Model::kSize, M, nullptr);
  }
  void gravity(const double* q, const double* qd, double* g) const {
    Model::gravity(q, qd, g);
    if (attached) add_payload(payload, base_size, q, qd, Model::kSize, nullptr, g);
  }
  void thrust(const double* q, const double* qd, double* f) const { Model::thrust(q, without_failed(qd), f); }
  void drag(const double* q, const double* qd, double* d) const { Model::drag(q, without_failed(qd), d); }

 private:
  const double* without_failed(const double* qd) const {
    if (failed_propeller < 0) return qd;
    std::copy(qd, qd + Model::kSize, stopped_);
    stopped_[failed_propeller] = 0.0;
    return stopped_;
  }
  mutable double stopped_[Model::kSize] = {};
};

}  // namespace ttgen::experiments
