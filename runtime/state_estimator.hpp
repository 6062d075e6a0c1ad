// The copter's state estimator: q and qd in the controller's coordinates (HierarchicalController's
// q = [(x, y, z,) psi, theta, phi, alpha1, beta1, gamma1, ..., alphaN, betaN, gammaN]) from an IMU
// at the base origin, a delayed external pose fix (motion capture), the arms' joint encoders and
// the ESCs' propeller speeds, one step() per IMU sample (docs/ESTIMATION.md).
//
//  - The base: an error-state Kalman filter. Nominal state: position p_N and velocity v_N of the
//    base origin, attitude q_NB (unit quaternion, w x y z), gyro bias b_g and accelerometer bias
//    b_a; error state [dp, dv, dtheta, db_g, db_a] (15), with the attitude error in N,
//    R_NB = Exp(dtheta) R_NB_est. The spherical copter (pivot fixed at the base origin) keeps
//    [dtheta, db_g] (6) and does not use the accelerometer: next to a 0.1 deg fix at 100 Hz a tilt
//    from gravity adds little and would need its bias estimated too.
//  - Propagation with each IMU sample: the rates and specific forces taken linear between two
//    samples (trapezoid, with the coning term on the rotation), a_N = R_NB (f_B - b_a) + g_N. The
//    covariance P = F P F^T + Q is applied as row and column operations on P's 3x3 blocks (F is
//    the identity but for dt I, -[f_N]x dt, -R_NB dt), in place and on the upper triangle only:
//    540 multiply-adds for the free base instead of 2 x 15^3 for dense products.
//  - The fix's latency: the fix is compared with the nominal pose of the time it was taken
//    (SensorReadings::fix_age back, from a ring buffer of the last kHistory poses), and the
//    correction is applied to the current state with the current covariance. The fix corrects
//    the error state, which changes over a 10 ms latency by ~latency x dv (micrometres), far below
//    the fix's noise, so nothing is re-propagated and the step's cost does not spike. The buffered
//    poses from the fix's time on get the same correction, so that a later fix is not compared
//    with poses the filter has already corrected (fixes arrive in the order they were taken).
//    The update is the Kalman update in square-root form (a 6x6 Cholesky factor and its
//    triangular inverse); no outlier gating.
//  - Each arm joint (alpha, beta): an alpha-beta tracker on the quantized encoder angle (constant
//    rate model), its gains placing the error dynamics' poles at a Butterworth pair of
//    Config::joint_bandwidth, the shape of a constant-rate Kalman filter's steady state.
//  - Each propeller: a first-order low-pass on the ESC's speed; its angle gamma (not measured,
//    and not used by the law: its position gain is 0) the integral of that speed from 0, wrapped
//    to [-pi, pi) so that float keeps its resolution.
//  - Output: p_N, v_N; the Z-Y-X angles of q_NB (psi and phi unwrapped, continuous from the
//    previous step: the experiments' yaw runs from 0 to 360 deg); their rates J_w^-1 (omega_m - b_g)
//    from the latest gyro sample; the arms' tracked angles and rates, gamma and the filtered speed.
//
// Heap-free, exception-free, no Eigen: plain arrays, templated on the scalar (firmware).
#pragma once

#include "allocation.hpp"  // linalg::cross

#include <cmath>
#include <utility>

namespace ttgen::runtime {

// Unit quaternions q_NB = [w, x, y, z] (Hamilton product, v_N = q v_B q^*) and the Z-Y-X angles.
namespace rotation {

template <typename T>
inline void multiply(const T* a, const T* b, T* c) {
  c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

template <typename T>
inline void normalize(T* q) {
  const T s = T(1) / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; ++k) q[k] *= s;
}

// R_NB of q_NB, row-major.
template <typename T>
inline void to_matrix(const T* q, T (&R)[3][3]) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  R[0][0] = T(1) - T(2) * (y * y + z * z);
  R[0][1] = T(2) * (x * y - w * z);
  R[0][2] = T(2) * (x * z + w * y);
  R[1][0] = T(2) * (x * y + w * z);
  R[1][1] = T(1) - T(2) * (x * x + z * z);
  R[1][2] = T(2) * (y * z - w * x);
  R[2][0] = T(2) * (x * z - w * y);
  R[2][1] = T(2) * (y * z + w * x);
  R[2][2] = T(1) - T(2) * (x * x + y * y);
}

// q_NB of R_NB = Rz(psi) Ry(theta) Rx(phi).
template <typename T>
inline void from_euler(T psi, T theta, T phi, T* q) {
  const T cy = std::cos(psi / T(2)), sy = std::sin(psi / T(2));
  const T cp = std::cos(theta / T(2)), sp = std::sin(theta / T(2));
  const T cr = std::cos(phi / T(2)), sr = std::sin(phi / T(2));
  q[0] = cy * cp * cr + sy * sp * sr;
  q[1] = cy * cp * sr - sy * sp * cr;
  q[2] = cy * sp * cr + sy * cp * sr;
  q[3] = sy * cp * cr - cy * sp * sr;
}

// psi, theta, phi of R_NB (psi, phi in (-pi, pi], theta in [-pi/2, pi/2]).
template <typename T>
inline void euler_of(const T (&R)[3][3], T* angles) {
  angles[0] = std::atan2(R[1][0], R[0][0]);
  angles[1] = std::atan2(-R[2][0], std::sqrt(R[2][1] * R[2][1] + R[2][2] * R[2][2]));
  angles[2] = std::atan2(R[2][1], R[2][2]);
}

// Exp of a rotation vector v (rad) of at most ~0.1 rad (an IMU period at 100 rad/s, a filter
// correction): the series of cos(|v|/2) and sin(|v|/2) / |v| to |v|^4, exact in float and double
// there, without trigonometry.
template <typename T>
inline void small_rotation(const T* v, T* q) {
  const T a2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  q[0] = T(1) - a2 / T(8) + a2 * a2 / T(384);
  const T s = T(0.5) - a2 / T(48) + a2 * a2 / T(3840);
  for (int k = 0; k < 3; ++k) q[1 + k] = s * v[k];
}

// Log of a unit quaternion near the identity (a fix within degrees of the estimate): the rotation
// vector 2 vec(q), on the hemisphere w >= 0.
template <typename T>
inline void small_rotation_vector(const T* q, T* v) {
  const T s = q[0] < T(0) ? T(-2) : T(2);
  for (int k = 0; k < 3; ++k) v[k] = s * q[1 + k];
}

}  // namespace rotation

// One IMU period's readings, as the sensors' drivers hand them over.
template <int NArms, typename T = double>
struct SensorReadings {
  T gyro_B[3] = {};            // omega_BN in B, with the gyro's bias and noise (rad/s)
  T specific_force_B[3] = {};  // R_NB^T (a_N - g_N) at the base origin, with bias and noise (m/s^2)
  bool fix = false;            // a pose fix (motion capture) arrived this period
  T fix_age = T(0);            // how long before this period's IMU sample the fix was taken (s)
  T fix_p_N[3] = {};           // the base origin in N (m); unused by the spherical copter
  T fix_q_NB[4] = {T(1), T(0), T(0), T(0)};  // the attitude, unit quaternion w, x, y, z
  T joint_angle[NArms][2] = {};              // alpha, beta per arm, as the encoders read them (rad)
  T propeller_speed[NArms] = {};             // gamma_dot per arm from the ESC telemetry (rad/s)
};

// The filter's sensor model and tuning; the defaults are experiments/sensors.hpp's SensorSpec
// defaults (the hardware each is modelled on is named there).
template <typename T = double>
struct EstimatorConfig {
  T dt = T(0.001);       // the IMU period, one step() each (s)
  T g0 = T(9.80665);     // g_N = [0, 0, -g0] (m/s^2)
  T gyro_noise_density = T(4.887e-5);   // rad/s/sqrt(Hz)
  T gyro_bias_walk = T(2e-5);           // rad/s^2/sqrt(Hz)
  T accel_noise_density = T(6.865e-4);  // m/s^2/sqrt(Hz)
  T accel_bias_walk = T(1e-3);          // m/s^3/sqrt(Hz)
  T fix_position_sigma = T(5e-4);       // m, per axis
  T fix_angle_sigma = T(1.745e-3);      // rad, per axis (0.1 deg)
  // The uncertainty at initialize(): the position and attitude are the fix's, the velocity 0.
  T initial_velocity_sigma = T(1);        // m/s
  T initial_gyro_bias_sigma = T(8.7e-3);  // rad/s (0.5 deg/s)
  T initial_accel_bias_sigma = T(0.2);    // m/s^2 (20 mg)
  // The arms' alpha-beta trackers: the bandwidth trades the encoders' quantization noise on the
  // rate (~bandwidth^1.5) against its lag in an acceleration a (~1.4 a / bandwidth).
  // 120 rad/s: the arms' computed-torque laws cancel the propellers' gyroscopic coupling with these
  // rates, and at 60 rad/s the tracker's lag left the free copter's arms unstable in closed loop.
  T joint_bandwidth = T(120);           // rad/s
  T propeller_time_constant = T(0.005);  // s, of the ESC speed's low-pass
};

template <int Base, int NArms, typename T = double>
class StateEstimator {
 public:
  static_assert(Base == 3 || Base == 6, "the base: 3 angles (spherical copter) or position and angles (free)");
  static constexpr int kBase = Base;
  static constexpr int kSize = Base + 3 * NArms;
  static constexpr int kRot = Base - 3;  // where the angles start in q
  static constexpr bool kFree = Base == 6;
  static constexpr int kErrors = kFree ? 15 : 6;
  // Poses kept for the fix's latency: fixes up to kHistory - 1 IMU periods old are used.
  static constexpr int kHistory = 32;
  using Config = EstimatorConfig<T>;
  using Readings = SensorReadings<NArms, T>;

  void configure(const Config& c) {
    cfg_ = c;
    const T w = c.joint_bandwidth * c.dt;
    joint_angle_gain_ = std::sqrt(T(2)) * w;
    joint_rate_gain_ = w * w / c.dt;
    propeller_gain_ = T(1) - std::exp(-c.dt / c.propeller_time_constant);
    initialized_ = false;
  }

  // Starts from a reading with a fix (false without one): the fix's pose taken as current (start
  // at rest or slowly moving), zero velocity and biases, the encoders' angles at zero rate, the
  // ESCs' speeds.
  bool initialize(const Readings& r) {
    if (!r.fix) return false;
    for (int k = 0; k < 3; ++k) {
      p_[k] = kFree ? r.fix_p_N[k] : T(0);
      v_[k] = b_g_[k] = b_a_[k] = T(0);
      last_gyro_[k] = r.gyro_B[k];
      last_force_[k] = r.specific_force_B[k];
    }
    for (int k = 0; k < 4; ++k) q_[k] = r.fix_q_NB[k];
    rotation::normalize(q_);
    for (int i = 0; i < kErrors; ++i)
      for (int j = 0; j < kErrors; ++j) P_[i][j] = T(0);
    for (int k = 0; k < 3; ++k) {
      if constexpr (kFree) {
        P_[kP + k][kP + k] = cfg_.fix_position_sigma * cfg_.fix_position_sigma;
        P_[kV + k][kV + k] = cfg_.initial_velocity_sigma * cfg_.initial_velocity_sigma;
        P_[kBa + k][kBa + k] = cfg_.initial_accel_bias_sigma * cfg_.initial_accel_bias_sigma;
      }
      P_[kTh + k][kTh + k] = cfg_.fix_angle_sigma * cfg_.fix_angle_sigma;
      P_[kBg + k][kBg + k] = cfg_.initial_gyro_bias_sigma * cfg_.initial_gyro_bias_sigma;
    }
    newest_ = 0;
    stored_ = 0;
    remember_pose();
    for (int i = 0; i < NArms; ++i) {
      for (int j = 0; j < 2; ++j) joint_[i][j] = {r.joint_angle[i][j], T(0)};
      propeller_speed_[i] = r.propeller_speed[i];
      propeller_angle_[i] = T(0);
    }
    dropped_fixes_ = 0;
    rotation::to_matrix(q_, R_);
    rotation::euler_of(R_, angles_);
    update_outputs();
    initialized_ = true;
    return true;
  }

  // One IMU period: propagate with the IMU sample, correct with the fix if one arrived, track the
  // joints and propellers. Does nothing before initialize().
  void step(const Readings& r) {
    if (!initialized_) return;
    propagate(r.gyro_B, r.specific_force_B);
    remember_pose();
    if (r.fix) correct(r);
    track_arms(r);
    rotation::to_matrix(q_, R_);
    update_outputs();
  }

  // q and qd (kSize each) in the controller's coordinates: m, rad; m/s, rad/s.
  void estimate(T* q, T* qd) const {
    for (int k = 0; k < kRot; ++k) {
      q[k] = p_[k];
      qd[k] = v_[k];
    }
    for (int k = 0; k < 3; ++k) {
      q[kRot + k] = angles_[k];
      qd[kRot + k] = angle_rates_[k];
    }
    for (int i = 0; i < NArms; ++i) {
      const int a = kBase + 3 * i;
      for (int j = 0; j < 2; ++j) {
        q[a + j] = joint_[i][j].angle;
        qd[a + j] = joint_[i][j].rate;
      }
      q[a + 2] = propeller_angle_[i];
      qd[a + 2] = propeller_speed_[i];
    }
  }

  bool initialized() const { return initialized_; }
  const T* gyro_bias() const { return b_g_; }   // rad/s, in B
  const T* accel_bias() const { return b_a_; }  // m/s^2, in B (0 for the spherical copter)
  // Fixes not used: older than the pose history (or, never seen, with P no longer positive definite).
  int dropped_fixes() const { return dropped_fixes_; }

 private:
  // The error state's blocks (the spherical copter's start at dtheta).
  static constexpr int kP = 0, kV = 3, kTh = kFree ? 6 : 0, kBg = kTh + 3, kBa = 12;
  static constexpr int kFixRows = kFree ? 6 : 3;  // what the fix measures: [dp,] dtheta
  using FixRows = std::make_index_sequence<kFixRows>;
  static constexpr int fix_row(int a) { return kFree && a < 3 ? kP + a : kTh + a - (kFixRows - 3); }
  T fix_variance(int a) const {
    const T sigma = kFree && a < 3 ? cfg_.fix_position_sigma : cfg_.fix_angle_sigma;
    return sigma * sigma;
  }

  // sum_k a[k] b[k], unrolled (-O2 keeps a loop, at 2.5x the instructions of the products).
  template <std::size_t... K>
  static T dot(const T* a, const T* b, std::index_sequence<K...>) {
    return ((a[K] * b[K]) + ...);
  }

  struct Pose {
    T p[3], q[4];
  };
  struct JointTrack {
    T angle, rate;
  };

  void propagate(const T* gyro, const T* force) {
    const T dt = cfg_.dt;
    T w0[3], w1[3], coning[3], turn[3];
    for (int k = 0; k < 3; ++k) {
      w0[k] = last_gyro_[k] - b_g_[k];
      w1[k] = gyro[k] - b_g_[k];
    }
    linalg::cross(w0, w1, coning);
    for (int k = 0; k < 3; ++k) turn[k] = dt * (w0[k] + w1[k]) / T(2) + dt * dt / T(12) * coning[k];
    T dq[4], q1[4];
    rotation::small_rotation(turn, dq);
    rotation::multiply(q_, dq, q1);
    rotation::normalize(q1);
    T R1[3][3];
    rotation::to_matrix(q1, R1);
    T f_N[3] = {};  // the mean specific force over the period, in N
    if constexpr (kFree) {
      T a0[3], a1[3];
      for (int i = 0; i < 3; ++i) {
        a0[i] = a1[i] = T(0);
        for (int j = 0; j < 3; ++j) {
          a0[i] += R_[i][j] * (last_force_[j] - b_a_[j]);
          a1[i] += R1[i][j] * (force[j] - b_a_[j]);
        }
        f_N[i] = (a0[i] + a1[i]) / T(2);
      }
      a0[2] -= cfg_.g0;
      a1[2] -= cfg_.g0;
      for (int i = 0; i < 3; ++i) {
        p_[i] += dt * v_[i] + dt * dt * (a0[i] / T(3) + a1[i] / T(6));
        v_[i] += dt * (a0[i] + a1[i]) / T(2);
      }
    }
    for (int k = 0; k < 4; ++k) q_[k] = q1[k];
    for (int k = 0; k < 3; ++k) {
      last_gyro_[k] = gyro[k];
      last_force_[k] = force[k];
    }
    propagate_covariance(R1, f_N);
  }

  // P = F P F^T + Q, F = I + dt I (p <- v) - [f_N]x dt (v <- dtheta) - R dt (v <- db_a, dtheta <- db_g):
  // first the rows (F P), then the columns ((F P) F^T), each block before the blocks it reads are
  // changed. Only the upper triangle is computed (P is symmetric: a row block from its own column
  // on, a column block down to its own row) and then mirrored.
  void propagate_covariance(const T (&R)[3][3], const T* f_N) {
    const T dt = cfg_.dt;
    T Rdt[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rdt[i][j] = R[i][j] * dt;
    if constexpr (kFree) {
      const T X[3][3] = {{T(0), -f_N[2] * dt, f_N[1] * dt}, {f_N[2] * dt, T(0), -f_N[0] * dt},
                         {-f_N[1] * dt, f_N[0] * dt, T(0)}};  // [f_N]x dt
      add_rows(kP, kV, dt);
      subtract_rows(kV, kTh, X);
      subtract_rows(kV, kBa, Rdt);
      subtract_rows(kTh, kBg, Rdt);
      add_columns(kP, kV, dt);
      subtract_columns(kV, kTh, X);
      subtract_columns(kV, kBa, Rdt);
      subtract_columns(kTh, kBg, Rdt);
    } else {
      subtract_rows(kTh, kBg, Rdt);
      subtract_columns(kTh, kBg, Rdt);
    }
    mirror_upper_triangle();
    const T gyro = cfg_.gyro_noise_density * cfg_.gyro_noise_density * dt;
    const T gyro_walk = cfg_.gyro_bias_walk * cfg_.gyro_bias_walk * dt;
    for (int k = 0; k < 3; ++k) {
      P_[kTh + k][kTh + k] += gyro;
      P_[kBg + k][kBg + k] += gyro_walk;
      if constexpr (kFree) {
        P_[kV + k][kV + k] += cfg_.accel_noise_density * cfg_.accel_noise_density * dt;
        P_[kBa + k][kBa + k] += cfg_.accel_bias_walk * cfg_.accel_bias_walk * dt;
      }
    }
  }

  // Rows dst..dst+2 of P += s times rows src..src+2 (from column dst on).
  void add_rows(int dst, int src, T s) {
    for (int i = 0; i < 3; ++i)
      for (int c = dst; c < kErrors; ++c) P_[dst + i][c] += s * P_[src + i][c];
  }
  // Columns dst..dst+2 of P += s times columns src..src+2 (down to row dst+2).
  void add_columns(int dst, int src, T s) {
    for (int r = 0; r < dst + 3; ++r)
      for (int i = 0; i < 3; ++i) P_[r][dst + i] += s * P_[r][src + i];
  }
  // Rows dst..dst+2 of P -= A times rows src..src+2 (from column dst on).
  void subtract_rows(int dst, int src, const T (&A)[3][3]) {
    const T a00 = A[0][0], a01 = A[0][1], a02 = A[0][2], a10 = A[1][0], a11 = A[1][1], a12 = A[1][2];
    const T a20 = A[2][0], a21 = A[2][1], a22 = A[2][2];
    for (int c = dst; c < kErrors; ++c) {
      const T x0 = P_[src][c], x1 = P_[src + 1][c], x2 = P_[src + 2][c];
      P_[dst][c] -= a00 * x0 + a01 * x1 + a02 * x2;
      P_[dst + 1][c] -= a10 * x0 + a11 * x1 + a12 * x2;
      P_[dst + 2][c] -= a20 * x0 + a21 * x1 + a22 * x2;
    }
  }
  // Columns dst..dst+2 of P -= columns src..src+2 times A^T (down to row dst+2).
  void subtract_columns(int dst, int src, const T (&A)[3][3]) {
    const T a00 = A[0][0], a01 = A[0][1], a02 = A[0][2], a10 = A[1][0], a11 = A[1][1], a12 = A[1][2];
    const T a20 = A[2][0], a21 = A[2][1], a22 = A[2][2];
    for (int r = 0; r < dst + 3; ++r) {
      const T x0 = P_[r][src], x1 = P_[r][src + 1], x2 = P_[r][src + 2];
      P_[r][dst] -= a00 * x0 + a01 * x1 + a02 * x2;
      P_[r][dst + 1] -= a10 * x0 + a11 * x1 + a12 * x2;
      P_[r][dst + 2] -= a20 * x0 + a21 * x1 + a22 * x2;
    }
  }
  void mirror_upper_triangle() {
    for (int i = 1; i < kErrors; ++i)
      for (int j = 0; j < i; ++j) P_[i][j] = P_[j][i];
  }

  void remember_pose() {
    newest_ = (newest_ + 1) % kHistory;
    Pose& s = history_[newest_];
    for (int k = 0; k < 3; ++k) s.p[k] = p_[k];
    for (int k = 0; k < 4; ++k) s.q[k] = q_[k];
    if (stored_ < kHistory) ++stored_;
  }
  Pose& pose_ago(int periods) { return history_[(newest_ - periods + kHistory) % kHistory]; }

  // The fix against the pose of its time: residuals r = [p_fix - p; Log(q_fix q^*)] (an attitude
  // error in N, like dtheta) with H selecting [dp; dtheta]. In square-root form, with
  // S = H P H^T + R_fix = L L^T and W = P H^T L^-T: dx = W L^-1 r and P -= W W^T.
  void correct(const Readings& r) {
    const int age = static_cast<int>(std::floor(r.fix_age / cfg_.dt + T(0.5)));
    if (age < 0 || age >= stored_) {
      ++dropped_fixes_;
      return;
    }
    const Pose& then = pose_ago(age);
    T residual[kFixRows];
    if constexpr (kFree)
      for (int k = 0; k < 3; ++k) residual[k] = r.fix_p_N[k] - then.p[k];
    const T inverse[4] = {then.q[0], -then.q[1], -then.q[2], -then.q[3]};
    T e[4];
    rotation::multiply(r.fix_q_NB, inverse, e);
    rotation::small_rotation_vector(e, residual + kFixRows - 3);
    T L[kFixRows][kFixRows], Linv[kFixRows][kFixRows] = {};
    for (int a = 0; a < kFixRows; ++a)
      for (int b = 0; b < kFixRows; ++b) L[a][b] = P_[fix_row(a)][fix_row(b)] + (a == b ? fix_variance(a) : T(0));
    if (!linalg::cholesky(L)) {  // only if P has lost its positive definiteness
      ++dropped_fixes_;
      return;
    }
    for (int c = 0; c < kFixRows; ++c)  // L^-1 column by column, by forward substitution
      for (int a = c; a < kFixRows; ++a) {
        T s = a == c ? T(1) : T(0);
        for (int b = c; b < a; ++b) s -= L[a][b] * Linv[b][c];
        Linv[a][c] = s / L[a][a];
      }
    T W[kErrors][kFixRows], z[kFixRows], dx[kErrors];
    for (int i = 0; i < kErrors; ++i) {
      T column[kFixRows];  // row i of P H^T
      for (int a = 0; a < kFixRows; ++a) column[a] = P_[i][fix_row(a)];
      for (int a = 0; a < kFixRows; ++a) W[i][a] = dot(Linv[a], column, FixRows{});
    }
    for (int a = 0; a < kFixRows; ++a) z[a] = dot(Linv[a], residual, FixRows{});
    for (int i = 0; i < kErrors; ++i) {
      dx[i] = dot(W[i], z, FixRows{});
      for (int j = i; j < kErrors; ++j) P_[i][j] = P_[j][i] = P_[i][j] - dot(W[i], W[j], FixRows{});
    }
    T dq[4];
    rotation::small_rotation(dx + kTh, dq);
    apply(dx, dq, p_, q_);
    rotation::normalize(q_);
    for (int k = 0; k < 3; ++k) {
      b_g_[k] += dx[kBg + k];
      if constexpr (kFree) {
        v_[k] += dx[kV + k];
        b_a_[k] += dx[kBa + k];
      }
    }
    for (int j = 0; j <= age; ++j) {
      Pose& s = pose_ago(j);
      apply(dx, dq, s.p, s.q);
    }
  }

  // A correction (dp = dx[kP..], dq = Exp(dtheta)) applied to a pose: p += dp, q = dq q.
  static void apply(const T* dx, const T* dq, T* p, T* q) {
    if constexpr (kFree)
      for (int k = 0; k < 3; ++k) p[k] += dx[kP + k];
    T corrected[4];
    rotation::multiply(dq, q, corrected);
    for (int k = 0; k < 4; ++k) q[k] = corrected[k];
  }

  void track_arms(const Readings& r) {
    const T dt = cfg_.dt, two_pi = T(2) * T(3.14159265358979323846);
    for (int i = 0; i < NArms; ++i) {
      for (int j = 0; j < 2; ++j) {
        JointTrack& s = joint_[i][j];
        s.angle += dt * s.rate;
        const T e = r.joint_angle[i][j] - s.angle;
        s.angle += joint_angle_gain_ * e;
        s.rate += joint_rate_gain_ * e;
      }
      propeller_speed_[i] += propeller_gain_ * (r.propeller_speed[i] - propeller_speed_[i]);
      const T gamma = propeller_angle_[i] + dt * propeller_speed_[i];
      propeller_angle_[i] = gamma - two_pi * std::floor(gamma / two_pi + T(0.5));
    }
  }

  // The Z-Y-X angles of R_ (psi and phi on the branch nearest the previous ones) and their rates
  // J_w^-1 omega, omega = omega_m - b_g: psi_dot = (s_ph w2 + c_ph w3) / c_th,
  // theta_dot = c_ph w2 - s_ph w3, phi_dot = w1 + s_th psi_dot.
  void update_outputs() {
    T principal[3];
    rotation::euler_of(R_, principal);
    const T two_pi = T(2) * T(3.14159265358979323846);
    for (int k = 0; k < 3; k += 2)
      angles_[k] = principal[k] + two_pi * std::floor((angles_[k] - principal[k]) / two_pi + T(0.5));
    angles_[1] = principal[1];
    const T st = -R_[2][0], ct = std::sqrt(R_[2][1] * R_[2][1] + R_[2][2] * R_[2][2]);
    const T sf = R_[2][1] / ct, cf = R_[2][2] / ct;
    T w[3];
    for (int k = 0; k < 3; ++k) w[k] = last_gyro_[k] - b_g_[k];
    angle_rates_[0] = (sf * w[1] + cf * w[2]) / ct;
    angle_rates_[1] = cf * w[1] - sf * w[2];
    angle_rates_[2] = w[0] + st * angle_rates_[0];
  }

  Config cfg_{};
  bool initialized_ = false;
  // The base's nominal state (p_, v_, b_a_ stay 0 for the spherical copter) and error covariance.
  T p_[3] = {}, v_[3] = {}, q_[4] = {T(1), T(0), T(0), T(0)}, b_g_[3] = {}, b_a_[3] = {};
  T P_[kErrors][kErrors] = {};
  T R_[3][3] = {};  // R_NB of q_
  T last_gyro_[3] = {}, last_force_[3] = {};
  Pose history_[kHistory] = {};
  int newest_ = 0, stored_ = 0;
  int dropped_fixes_ = 0;
  T angles_[3] = {}, angle_rates_[3] = {};
  JointTrack joint_[NArms][2] = {};
  T propeller_speed_[NArms] = {}, propeller_angle_[NArms] = {};
  T joint_angle_gain_ = T(0), joint_rate_gain_ = T(0), propeller_gain_ = T(0);
};

}  // namespace ttgen::runtime
