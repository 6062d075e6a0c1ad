// Attitude control of the spherical copter (thesis 4.9, Fig. 4.4): one centralized computed-torque
// law over the whole copter, a wrench mapper for the base rows (which have no actuator) and the
// arms' inverse kinematics, as one object a firmware loop calls at its control rate.
//
// Coordinates (model order): q = [psi, theta, phi, alpha1, beta1, gamma1, ..., alphaN, betaN,
// gammaN], the base's Z-Y-X angles then the arms. Each call of compute():
//
//  1. the law 4.294 with the desired vectors 4.298, v = qdd_d + Kp (q_d - q) + Kd (qd_d - qd),
//     over the model Gen (the thesis-rules spherical model in the thesis);
//  2. the base rows tau_B = M_BB v_B + [C qd + g]_B: the generalized force (Euler-angle
//     coordinates) the thrusts and drags must supply. f and d are left out of N on these rows:
//     they *are* the base's actuator (their value at the current propellers is what is being
//     replaced), so tau_B is the whole demand, not an increment on the current thrusts. The arm
//     columns M_BA v_A (the reaction of the commanded arm accelerations) are left out too: v_A
//     holds the set-points' rates, which come from tau_B, and that algebraic loop through the
//     mapper diverges within a few samples (measured); the reaction is left to the feedback;
//  3. the base-frame torque tau_body = J_w^-T tau_B, where omega_BN_B = J_w(theta, phi) qd_B (the
//     Euler-rate matrix; Q = J_w^T tau_body for a torque on the rigidly rotating copter);
//  4. the wrench u = [F_B; tau_body] with F_B = R_NB^T (m g0 n3), the force equal and opposite to
//     the weight (footnote 2 of 4.9), which is vertical in N and so tilts in B with the base;
//  5. the least-norm thrust vectors t = A^+ u (allocation.hpp), and per arm the inverse kinematics
//     (arm_inverse_kinematics.hpp): alpha_d, beta_d and a signed gd_d = spin sqrt(|t_i|);
//  6. the law again with these set-points; its arm rows are the motor torques.
//
// References (Config::reference):
//  - printed (4.297-4.298 to the letter): q_d = [q_B,d; alpha_d, beta_d, 0 ...], qd_d = [0; 0, 0,
//    gd_d ...], qdd_d = 0 (4.294 has no qdd_d). The base's zero rate makes its derivative term
//    brake every motion (a lag of (k_d / k_p) psi_dot, ~48 deg in a 45 deg/s yaw);
//  - thesis: 4.294 as printed (no qdd_d) with the rates of 4.298 complete: qd_B,d from the
//    trajectory and the set-points' rates alpha_dot_d, beta_dot_d. Without the arm rates the yaw,
//    which only the slow twist axes can produce, is unstable with the thesis's gains: base PD
//    (k_p 3.16, k_d 3.37) in series with the twist's closed loop 10 / (s^2 + 4.58 s + 10) gives
//    s^4 + 4.58 s^3 + 10 s^2 + 33.6 s + 31.6, which fails Routh's test (docs/CONTROL.md);
//  - full: also qdd_d: the trajectory's base acceleration and the set-points' accelerations.
// The set-points' rates and accelerations are backward differences between calls, each through a
// first-order low-pass (rate_filter_s): the set-points come out of the feedback itself, so they
// have no closed form to differentiate.
//
// Heap-free and exception-free (fixed-size arrays on the stack and in the object), templated on
// the scalar and on the model Gen: a generated header's Equations (baked parameters) or anything
// with its static-or-member functions mass_matrix, coriolis_times_qd, thrust, drag, gravity and kSize.
#pragma once

#include "allocation.hpp"
#include "arm_inverse_kinematics.hpp"

#include <cmath>

namespace ttgen::runtime {

// What the law is given besides the positions q_B,d and the arm set-points alpha_d, beta_d, gd_d.
enum class AttitudeReference {
  Printed,  // 4.298 to the letter: qd_B,d = 0 too (the base's derivative term brakes every motion)
  Thesis,   // the law as printed (4.294 without qdd_d, 4.297 without arm rates), qd_B,d from the trajectory
  Full,     // every rate and acceleration, the arm set-points' by central differences (see above)
};

template <class Gen, int NArms, typename T = double>
class HierarchicalAttitudeController {
 public:
  static constexpr int kSize = Gen::kSize;
  static constexpr int kArms = NArms;
  static_assert(kSize == 3 + 3 * NArms, "q = [psi, theta, phi, then alpha_i, beta_i, gamma_i per arm]");
  static_assert(!Gen::kRuntimeParams, "use a header generated without --runtime-params");

  struct Config {
    ArmGeometry<T> arms[NArms];
    T c_p = T(0), c_t = T(0);  // thrust and drag coefficients
    T weight = T(0);           // m g0 of the whole copter (N)
    T kp[kSize] = {}, kd[kSize] = {};  // PD gains per coordinate (1/s^2, 1/s), e.g. from attitude_gains.hpp
    AttitudeReference reference = AttitudeReference::Thesis;
    T dt = T(0.001);             // the period compute() is called at (s)
    T rate_filter_s = T(0.02);     // time constant of the set-points' rate filter (s)
    IkTolerances<T> ik{};
  };
  // The base's desired attitude and its derivatives (psi, theta, phi).
  struct BaseReference {
    T q[3] = {}, qd[3] = {}, qdd[3] = {};
  };
  struct Output {
    T tau[kSize];            // the law in every row; the arm rows are the motor torques, the base rows tau_B
    T wrench[6];             // [F_B; tau_body] given to the mapper (N, N m, in B)
    T thrust[3 * NArms];     // t = A^+ wrench (gd_i^2 p3_i in B)
    T q_d[kSize], qd_d[kSize], qdd_d[kSize];  // the desired vectors of 4.298 used in step 6
  };

  HierarchicalAttitudeController() = default;
  explicit HierarchicalAttitudeController(Gen model) : model_(model) {}

  // False if the arms' allocation matrix does not have rank 6.
  bool configure(const Config& c) {
    cfg_ = c;
    started_ = false;
    return alloc_.configure(cfg_.arms, cfg_.c_p, cfg_.c_t);
  }
  const Config& config() const { return cfg_; }
  const Allocation<T, NArms>& allocation() const { return alloc_; }

  void compute(const BaseReference& r, const T* q, const T* qd, Output& out) {
    if (!started_) start(q, qd);
    Eval e;
    evaluate(q, qd, e);
    ArmSet s0;
    setpoints(e, r, q, qd, set_, current_angles(q), s0, out.wrench, out.thrust);
    if (cfg_.reference != AttitudeReference::Printed) {
      // Rates (and for `full` accelerations) of the set-points: backward differences through a
      // first-order low-pass of time constant rate_filter_s.
      const T a = cfg_.dt / (cfg_.rate_filter_s + cfg_.dt);
      for (int i = 0; i < NArms; ++i)
        for (int j = 0; j < 3; ++j) {
          const T raw = (s0.value[i][j] - set_.value[i][j]) / cfg_.dt;
          s0.rate[i][j] = set_.rate[i][j] + a * (raw - set_.rate[i][j]);
          const T raw_accel = (s0.rate[i][j] - set_.rate[i][j]) / cfg_.dt;
          s0.accel[i][j] = set_.accel[i][j] + a * (raw_accel - set_.accel[i][j]);
        }
    }
    set_ = s0;
    T v[kSize];
    desired(r, set_, q, out.q_d, out.qd_d, out.qdd_d);
    law(e, q, qd, out.q_d, out.qd_d, out.qdd_d, v, out.tau, /*with_thrust=*/true);
  }

 private:
  struct Eval {
    T M[kSize * kSize], cqd[kSize], f[kSize], d[kSize], g[kSize];
  };
  // Per arm: [alpha_d, beta_d, gd_d], their rates and accelerations (full reference only).
  struct ArmSet {
    T value[NArms][3] = {}, rate[NArms][3] = {}, accel[NArms][3] = {};
  };
  struct Angles {
    T alpha[NArms], beta[NArms];
  };

  void start(const T* q, const T* qd) {
    for (int i = 0; i < NArms; ++i) {
      set_.value[i][0] = q[3 + 3 * i];
      set_.value[i][1] = q[4 + 3 * i];
      set_.value[i][2] = qd[5 + 3 * i];
      for (int j = 0; j < 3; ++j) set_.rate[i][j] = set_.accel[i][j] = T(0);
    }
    started_ = true;
  }

  void evaluate(const T* q, const T* qd, Eval& e) const {
    model_.mass_matrix(q, qd, e.M);
    model_.coriolis_times_qd(q, qd, e.cqd);
    model_.thrust(q, qd, e.f);
    model_.drag(q, qd, e.d);
    model_.gravity(q, qd, e.g);
  }

  static Angles current_angles(const T* q) {
    Angles a;
    for (int i = 0; i < NArms; ++i) {
      a.alpha[i] = q[3 + 3 * i];
      a.beta[i] = q[4 + 3 * i];
    }
    return a;
  }
  // The desired vectors of 4.298 (thesis) or with every rate and acceleration (full).
  void desired(const BaseReference& r, const ArmSet& s, const T* q, T* q_d, T* qd_d, T* qdd_d) const {
    const bool full = cfg_.reference == AttitudeReference::Full;
    const bool base_rate = cfg_.reference != AttitudeReference::Printed;
    for (int k = 0; k < 3; ++k) {
      q_d[k] = r.q[k];
      qd_d[k] = base_rate ? r.qd[k] : T(0);
      qdd_d[k] = full ? r.qdd[k] : T(0);
    }
    for (int i = 0; i < NArms; ++i) {
      const int a = 3 + 3 * i;
      q_d[a] = s.value[i][0];
      q_d[a + 1] = s.value[i][1];
      q_d[a + 2] = q[a + 2];  // the propeller's angle is not controlled (its position gain is 0)
      qd_d[a] = base_rate ? s.rate[i][0] : T(0);
      qd_d[a + 1] = base_rate ? s.rate[i][1] : T(0);
      qd_d[a + 2] = s.value[i][2];
      qdd_d[a] = full ? s.accel[i][0] : T(0);
      qdd_d[a + 1] = full ? s.accel[i][1] : T(0);
      qdd_d[a + 2] = full ? s.rate[i][2] : T(0);
    }
  }

  // tau = M v + C qd + g (+ f + d if with_thrust), v = qdd_d + Kp (q_d - q) + Kd (qd_d - qd).
  void law(const Eval& e, const T* q, const T* qd, const T* q_d, const T* qd_d, const T* qdd_d, T* v, T* tau,
           bool with_thrust) const {
    for (int k = 0; k < kSize; ++k) v[k] = qdd_d[k] + cfg_.kp[k] * (q_d[k] - q[k]) + cfg_.kd[k] * (qd_d[k] - qd[k]);
    for (int r = 0; r < kSize; ++r) {
      T s = e.cqd[r] + e.g[r];
      if (with_thrust) s += e.f[r] + e.d[r];
      for (int c = 0; c < kSize; ++c) s += e.M[r * kSize + c] * v[c];
      tau[r] = s;
    }
  }

  // Steps 1-5: the arm set-points for the state (q, qd), given the set-points `prev` the law uses
  // on the arm rows and the angles `near` the IK's branch is chosen nearest to.
  void setpoints(const Eval& e, const BaseReference& r, const T* q, const T* qd, const ArmSet& prev,
                 const Angles& near, ArmSet& out, T* u, T* t) const {
    T q_d[kSize], qd_d[kSize], qdd_d[kSize], v[kSize], tau[kSize];
    desired(r, prev, q, q_d, qd_d, qdd_d);
    law(e, q, qd, q_d, qd_d, qdd_d, v, tau, /*with_thrust=*/false);
    // tau_B from the base's own columns: [M_BB v_B + C qd + g]_B (see the header comment, step 2).
    for (int row = 0; row < 3; ++row) {
      T sum = e.cqd[row] + e.g[row];
      for (int c = 0; c < 3; ++c) sum += e.M[row * kSize + c] * v[c];
      tau[row] = sum;
    }
    const T st = std::sin(q[1]), ct = std::cos(q[1]), sf = std::sin(q[2]), cf = std::cos(q[2]);
    // J_w^T x = tau_B with J_w = [[-s_th, 0, 1], [c_th s_ph, c_ph, 0], [c_th c_ph, -s_ph, 0]].
    const T ct_safe = std::abs(ct) > T(1e-6) ? ct : (ct < T(0) ? T(-1e-6) : T(1e-6));
    const T w = (tau[0] + st * tau[2]) / ct_safe;
    u[3] = tau[2];
    u[4] = cf * tau[1] + sf * w;
    u[5] = -sf * tau[1] + cf * w;
    // R_NB^T n3 = [-s_th, c_th s_ph, c_th c_ph].
    u[0] = -st * cfg_.weight;
    u[1] = ct * sf * cfg_.weight;
    u[2] = ct * cf * cfg_.weight;
    alloc_.thrust_vectors(u, t);
    for (int i = 0; i < NArms; ++i) {
      const ArmSetpoint<T> s = arm_inverse_kinematics(cfg_.arms[i], t + 3 * i, near.alpha[i], near.beta[i], cfg_.ik);
      out.value[i][0] = s.alpha;
      out.value[i][1] = s.beta;
      out.value[i][2] = s.gamma_dot;
    }
  }

  Config cfg_{};
  Allocation<T, NArms> alloc_{};
  Gen model_{};
  ArmSet set_{};
  bool started_ = false;
};

}  // namespace ttgen::runtime
