// The hierarchical controller of the twist-tilt copter: attitude control of the spherical copter
// (thesis 4.9, Fig. 4.4) and, with the base free, 6-DOF control of the full copter (5.3, Fig. 5.2).
// One centralized computed-torque law over the whole copter, an LQI position law (5.21-5.23) for
// the free copter, a wrench mapper for the base rows (which have no actuator) and the arms' inverse
// kinematics, as one object a firmware loop calls at its control rate.
//
// Coordinates (model order): q = [(x, y, z,) psi, theta, phi, alpha1, beta1, gamma1, ..., alphaN,
// betaN, gammaN]: the base's position in N (the full copter only), its Z-Y-X angles, then the arms.
// Each call of compute():
//
//  0. the full copter: the inertial force Xi = W + m [pdd_d] + K1 (p_d - p) + K2 (pd_d - pd) + K3 e_i,
//     e_i = int (p_d - p) dt (5.21-5.23 with the errors; `printed` feeds back -K1 p - K2 pd as 5.23
//     prints). The spherical copter: Xi = W, the force equal and opposite to the weight;
//  1. the base's part of the law 4.294, v_B = [qdd_B,d] + Kp (q_B,d - q_B) + Kd (qd_B,d - qd_B);
//  2. the base rows tau_B = M_BB v_B + [C qd + g]_B (model Gen, the thesis-rules spherical model
//     in the thesis): the generalized force (Euler-angle coordinates) the thrusts and drags must
//     supply. f and d are left out of N on these rows: they *are* the base's actuator, so tau_B is
//     the whole demand, not an increment on the current thrusts. In C qd of the base rows the arm
//     rates are the set-points' rates (HierarchicalAblation::base_gyro_from_setpoints), not the measured ones:
//     the gyroscopic torques I_P gd x (alpha_dot, beta_dot) are the reaction of the arm motion the
//     set-points command, and with the measured rates they close a fast loop (arm rate -> tau_B ->
//     set-point -> arm rate) that the arm loops cannot follow (docs/CONTROL.md);
//  3. the base-frame torque tau_body = J_w^-T tau_B, where omega_BN_B = J_w(theta, phi) qd_B (the
//     Euler-rate matrix; Q = J_w^T tau_body for a torque on the rigidly rotating copter);
//  4. the wrench u = [F_B; tau_body] with F_B = R_NB^T Xi (5.15; for the spherical copter the force
//     equal and opposite to the weight, footnote 2 of 4.9, vertical in N and tilting in B);
//  5. the least-norm thrust vectors t = A^+ u (allocation.hpp), and per arm the inverse kinematics
//     (arm_inverse_kinematics.hpp): alpha_d, beta_d and a signed gd_d = spin sqrt(|t_i|), on the
//     branch nearest the previous set-points; or, with the robust allocation, both at once by
//     damped least squares from the previous set-points (robust_allocation.hpp);
//  6. the set-points' rates and accelerations, without differencing anything measured: steps 1-5
//     are a function S(x) of the base's state x = (q_B, qd_B) and of tau_B; along the nominal
//     closed loop (qdd_B = v_B, M and N held) the state and tau_B have known derivatives
//       q_B(s) = q_B + s qd_B + s^2/2 v_B,   tau_B(s) = tau_B + M_BB (s v_B' + s^2/2 v_B''),
//       Xi(s) = Xi + s m a' + s^2/2 m a'' (a the position's acceleration feedforward: Xi's feedback
//       part is held over the path, see compute()),
//       v_B'  = [qddd_d] + Kp e' + Kd e'',  e' = qd_d - qd_B, e'' = qdd_d - v_B,
//       v_B'' = [qdddd_d] + Kp e'' + Kd e''', e''' = qddd_d - v_B',
//     so the set-points' rate and acceleration are the central first and second differences of
//     S along that Taylor path at s = -h, 0, h (h = Config::taylor_step): exact to O(h^2) for the
//     nominal loop, and free of measurement noise and of algebraic loops;
//  7. the law again over every row with these set-points; its arm rows are the motor torques.
//
// References (Config::reference), what is fed forward besides q_B,d and the arm set-points:
//  - printed (4.297-4.298 to the letter): qd_B,d = 0, arm rates 0 but gd_d, no accelerations.
//    The base's zero rate makes its derivative term brake every motion (a lag of (k_d / k_p)
//    psi_dot, ~48 deg in a 45 deg/s yaw);
//  - thesis: 4.294 as printed (no qdd_d) with the trajectory's qd_B,d and the set-points' rates of
//    step 6 (4.298 leaves them 0; without them the yaw through the slow twist loops fails Routh's
//    test with ch. 3's weights, docs/CONTROL.md);
//  - full: also every acceleration: qdd_B,d, the set-points' accelerations (step 6) and the
//    reaction M_BA qdd_A,d of the arms' commanded accelerations on the base rows.
//
// A failed arm (set_arm_failed: its propeller stopped, detected by the caller; the twist and tilt
// servos still work):
//  - the allocation leaves it out (zero columns of A): the remaining arms make the whole wrench,
//    least-norm over them, and set_arm_failed returns false if they cannot (rank < 6; a
//    hexacopter without any one arm can, so can the thesis's quad without one, not without two
//    opposite ones); the robust allocation neither gives it thrust nor moves its set-points;
//  - its set-points: the twist and tilt hold their last values (rates and accelerations 0), the
//    propeller's speed is 0 (the IK's case |t| = 0, and the robust allocation's failed arm);
//  - its torques: the twist and tilt servos hold the set-points by the law of step 7, so the arm
//    stays where the rest of the law expects it (a limp arm, 0.61 kg, would swing with the base
//    and disturb it); the propeller's torque is 0 and no acceleration is asked of it (its motor is
//    dead: it coasts);
//  - the model's thrust f and drag d are evaluated with its propeller's speed 0 (it may still turn,
//    so C qd keeps the measured speed): in the generated headers f and d depend on q and the
//    propellers' speeds gd_i only, through c_p gd_i^2 and c_t gd_i |gd_i|, so this removes exactly
//    that propeller's thrust and drag from the base's acceleration a_B (step 6's path) and from
//    the law of step 7.
// Failures survive configure(). With no arm failed the outputs are bit for bit those of the law
// without this logic, at the cost of a few branches.
//
// Heap-free and exception-free (fixed-size arrays on the stack and in the object), templated on
// the scalar and on the model Gen: a generated header's Equations (baked parameters) or anything
// with its static-or-member functions mass_matrix, coriolis_times_qd, thrust, drag, gravity and kSize.
#pragma once

#include "allocation.hpp"
#include "arm_inverse_kinematics.hpp"
#include "robust_allocation.hpp"

#include <cmath>
#include <cstdint>

namespace ttgen::runtime {

// What the law is given besides the positions q_B,d and the arm set-points alpha_d, beta_d, gd_d.
enum class AttitudeReference {
  Printed,  // 4.298 to the letter: qd_B,d = 0, no arm rates, no accelerations
  Thesis,   // 4.294 (no qdd_d) with qd_B,d from the trajectory and the set-points' rates
  Full,     // every rate and acceleration fed forward through the hierarchy
};

// How the wrench becomes arm set-points (--allocation thesis|robust): A^+ then each arm's atan2
// inverse kinematics (the thesis), or both at once by damped least squares (robust_allocation.hpp).
enum class ArmIk { Atan, Robust };

// Departures from the law below, for the tests' negative controls and the measurements of
// docs/CONTROL.md; not part of a firmware's configuration (HierarchicalController::set_ablation;
// the defaults are the law).
struct HierarchicalAblation {
  // Step 2: the arm rates in the base rows' C qd are the set-points' rates (true) or the measured
  // ones (false: the thesis's N(q, qd); unstable, kept for the negative control of the tests).
  bool base_gyro_from_setpoints = true;
  // Leave C qd out of N altogether (the tests' negative control: no gyroscopic compensation).
  bool drop_coriolis = false;
  // The base acceleration used for the set-points' rates (step 6): 0 the commanded v_B, 1 the
  // model's base rows at the measured state without the arms' reaction, 2 with it.
  int base_accel_mode = 1;
  // Feed the set-points' accelerations to the arm rows (always for `full`; for `thesis` too when
  // true: the inner loops' feedforward, without which the arms lag the set-points at 30 deg).
  bool thesis_setpoint_accelerations = true;
  // Step 7's base acceleration on the arm rows: v_B (false), or the one the arms' commanded
  // accelerations produce, qdd_B = a_B - M_BB^-1 M_BA v_A (true; measured worse, docs/CONTROL.md).
  bool arm_rows_underactuated_base = false;
  // Step 6 for the free copter: Xi's path with its feedback part's derivatives too (true; diverges
  // in the pitch moves on the spot, kept for the negative control of the tests) or with the
  // feedforward's only (false).
  bool position_feedback_rates = false;
};

template <class Gen, int NArms, typename T = double>
class HierarchicalController {
 public:
  static constexpr int kSize = Gen::kSize;
  static constexpr int kArms = NArms;
  // The base's coordinates: 3 (psi, theta, phi) on the spherical joint, 6 (x, y, z, psi, theta, phi)
  // for the free copter; the angles start at kRot, the arms at kBase.
  static constexpr int kBase = kSize - 3 * NArms;
  static constexpr int kRot = kBase - 3;
  static_assert(kBase == 3 || kBase == 6, "q = [(x, y, z,) psi, theta, phi, then alpha_i, beta_i, gamma_i per arm]");
  static_assert(!Gen::kRuntimeParams, "use a header generated without --runtime-params");

  struct Config {
    ArmGeometry<T> arms[NArms];
    T c_p = T(0), c_t = T(0);  // thrust and drag coefficients
    T mass = T(0);             // m of the whole copter (kg, 5.17)
    T weight = T(0);           // m g0 (N)
    // Per coordinate: the law's gains (1/s^2, 1/s), e.g. from attitude_gains.hpp; for x, y, z the
    // LQI's K1 / m, K2 / m and, in ki, K3 / m (1/s^3), e.g. from position_gains.hpp.
    T kp[kSize] = {}, kd[kSize] = {}, ki[kSize] = {};
    AttitudeReference reference = AttitudeReference::Thesis;
    T dt = T(0.001);          // the period compute() is called at (s)
    T taylor_step = T(0.01);  // h of step 6 (s)
    // `full`: the time constant (s) of a first-order lag on the base's acceleration feedforward;
    // 0 feeds qdd_d, its jerk and snap as they are (see feedforward()).
    T feedforward_lag = T(0);
    T position_feedforward_lag = T(0);  // the same for x, y, z
    IkTolerances<T> ik{};
    // The allocation: A^+ and each arm's atan2 inversion (the thesis), or the wrench and the arms
    // solved together by damped least squares from the previous set-points (robust_allocation.hpp),
    // which stays smooth through a tilt of 90 deg and a vanishing thrust.
    ArmIk ik_method = ArmIk::Atan;
    RobustAllocationParameters<T> robust{};
    // A disturbance observer on the free base's x, y, z (0: none): the acceleration the model does
    // not explain (an unknown payload's weight, a parameter error), estimated through a first-order
    // filter of this bandwidth (rad/s) from the measured velocity and the model's acceleration, and
    // taken off v_B (see observe()). Not on the angles: there, with the realistic profile's delay
    // and drives, it destabilized the loop at 2 rad/s already (docs/CONTROL.md).
    T disturbance_observer_bandwidth = T(0);
  };
  // The base's desired coordinates ((x, y, z in N,) psi, theta, phi) and their derivatives; jerk
  // and snap are used by the `full` reference only.
  struct BaseReference {
    T q[kBase] = {}, qd[kBase] = {}, qdd[kBase] = {}, qddd[kBase] = {}, qdddd[kBase] = {};
  };
  struct Output {
    T tau[kSize];            // the law in every row; the arm rows are the motor torques, the base
                             // rows Xi (x, y, z; N) and tau_B (the angles; N m)
    T wrench[6];             // [F_B; tau_body] given to the mapper (N, N m, in B)
    T thrust[3 * NArms];     // t = A^+ wrench (gd_i^2 p3_i in B)
    T q_d[kSize], qd_d[kSize], qdd_d[kSize];  // the desired vectors of step 7
  };

  HierarchicalController() = default;
  explicit HierarchicalController(Gen model) : model_(model) {}

  // False if the working arms' allocation matrix does not have rank 6. Failed arms stay failed.
  bool configure(const Config& c) {
    cfg_ = c;
    started_ = false;
    return alloc_.configure(cfg_.arms, cfg_.c_p, cfg_.c_t, alloc_.failed_arms());
  }
  // Arm `arm` (0-based, the model's order) failed or working again, from the next compute() on.
  // False if the working arms cannot make every wrench (rank < 6; the allocation then gives no
  // thrust) or `arm` is out of range (nothing changes).
  bool set_arm_failed(int arm, bool failed) {
    if (arm < 0 || arm >= NArms) return false;
    const std::uint32_t bit = std::uint32_t(1) << arm;
    const std::uint32_t mask = failed ? alloc_.failed_arms() | bit : alloc_.failed_arms() & ~bit;
    return alloc_.configure(cfg_.arms, cfg_.c_p, cfg_.c_t, mask);
  }
  bool arm_failed(int arm) const { return arm >= 0 && arm < NArms && alloc_.failed(arm); }
  const Config& config() const { return cfg_; }
  void set_ablation(const HierarchicalAblation& a) { ablation_ = a; }
  const Allocation<T, NArms>& allocation() const { return alloc_; }

  void compute(const BaseReference& r, const T* q, const T* qd, Output& out) {
    if (!started_) start(r, q, qd);
    Eval e;
    evaluate(q, qd, e);
    BaseDemand b;
    base_demand(r, q, qd, e, b);                                   // steps 0-2
    arm_setpoints({q, qd, b.aB, b.tauB, b.tauB_dot, b.tauB_ddot, b.vB, b.vB_dot, b.vB_ddot}, out);  // 3-6
    joint_torques(r, q, qd, e, b, out);                            // step 7
    advance(r, q);
    observe(qd, b.a_model);
  }

 private:
  struct Eval {
    T M[kSize * kSize], cqd[kSize], f[kSize], d[kSize], g[kSize];
  };
  // Per arm: [alpha_d, beta_d, gd_d], their rates and accelerations.
  struct ArmSet {
    T value[NArms][3] = {}, rate[NArms][3] = {}, accel[NArms][3] = {};
  };
  // The nominal closed loop of step 6 at this call: the state, the base's acceleration a_B, tau_B
  // and v_B with their first two derivatives.
  struct Path {
    const T *q, *qd, *aB, *tauB, *tauB_dot, *tauB_ddot, *vB, *vB_dot, *vB_ddot;
  };

  // What the base needs, steps 0-2: its acceleration now (aB), the law's v_B with its first and
  // second time derivatives along the nominal closed loop (step 6's path), and the generalized
  // force tau_B of its angle rows with the same two derivatives.
  struct BaseDemand {
    T aB[kBase], vB[kBase], vB_dot[kBase], vB_ddot[kBase];
    T a_model[kBase];  // the model's base acceleration now (whatever aB is made of)
    T tauB[3], tauB_dot[3], tauB_ddot[3];
  };

  void base_demand(const BaseReference& r, const T* q, const T* qd, const Eval& e, BaseDemand& b) const {
    const bool printed = cfg_.reference == AttitudeReference::Printed;
    const bool full = cfg_.reference == AttitudeReference::Full;
    // The base's acceleration now, from the model at the measured state: the thrusts and drags of
    // the measured arms and propellers, with the arms accelerating as last commanded.
    base_acceleration(e, b.aB);
    for (int k = 0; k < kBase; ++k) b.a_model[k] = b.aB[k];
    // `full`: the base's acceleration feedforward and its two derivatives (Config::feedforward_lag).
    T ff[kBase], ff_dot[kBase], ff_ddot[kBase];
    feedforward(r, ff, ff_dot, ff_ddot);
    // Steps 0-1 (v_B; for x, y, z Xi = W + m v). `printed` feeds back -p and -pd on x, y, z (5.23)
    // and a zero rate on the angles (4.298).
    T error[kBase], error_rate[kBase];
    for (int k = 0; k < kBase; ++k) {
      const bool position = k < kRot;
      error[k] = (printed && position ? T(0) : r.q[k]) - q[k];
      error_rate[k] = (printed ? T(0) : r.qd[k]) - qd[k];
      b.vB[k] = ff[k] + cfg_.kp[k] * error[k] + cfg_.kd[k] * error_rate[k] + cfg_.ki[k] * integral_[k] -
                disturbance_[k];
    }
    if (ablation_.base_accel_mode == 0)
      for (int k = 0; k < kBase; ++k) b.aB[k] = b.vB[k];
    // v_B's derivatives along the closed loop (step 6). Xi's path carries the feedforward's
    // derivatives only: with the feedback's too, the tilt set-points' rates close a loop through
    // the arms' lag that diverges in the pitch and roll moves on the spot (docs/CONTROL.md).
    for (int k = 0; k < kBase; ++k) {
      const bool position = k < kRot;
      if (position && !ablation_.position_feedback_rates) {
        b.vB_dot[k] = ff_dot[k];
        b.vB_ddot[k] = ff_ddot[k];
        continue;
      }
      const T error_accel = (printed && position ? T(0) : r.qdd[k]) - b.aB[k];
      b.vB_dot[k] = ff_dot[k] + cfg_.kp[k] * error_rate[k] + cfg_.kd[k] * error_accel + cfg_.ki[k] * (r.q[k] - q[k]);
      const T error_jerk = (printed && position ? T(0) : r.qddd[k]) - b.vB_dot[k];
      b.vB_ddot[k] = ff_ddot[k] + cfg_.kp[k] * error_accel + cfg_.kd[k] * error_jerk + cfg_.ki[k] * (r.qd[k] - qd[k]);
    }
    // Step 2: tau_B = M_BB v_B + [C qd + g]_B (+ M_BA qdd_A,d for `full`), with the arm rates of the
    // base rows' C qd from the previous call's set-points.
    T cqd_B[3];
    base_coriolis(q, qd, e, cqd_B);
    for (int k = 0; k < 3; ++k) {
      const int row = kRot + k;
      T tau = cqd_B[k] + e.g[row], tau_dot = T(0), tau_ddot = T(0);
      for (int c = 0; c < kBase; ++c) {
        const T m = e.M[row * kSize + c];
        tau += m * b.vB[c];
        tau_dot += m * b.vB_dot[c];
        tau_ddot += m * b.vB_ddot[c];
      }
      if (full)
        for (int i = 0; i < NArms; ++i)
          for (int j = 0; j < 3; ++j) {
            const T qdd_arm = j == 2 ? set_.rate[i][2] : set_.accel[i][j];
            tau += e.M[row * kSize + arm(i) + j] * qdd_arm;
          }
      b.tauB[k] = tau;
      b.tauB_dot[k] = tau_dot;
      b.tauB_ddot[k] = tau_ddot;
    }
  }

  // Steps 3-6: the arm set-points at s = 0 along the nominal path, and their rates and
  // accelerations by central differences at s = -h, +h (into set_; the wrench and thrusts of s = 0
  // into out).
  void arm_setpoints(const Path& path, Output& out) {
    const T h = cfg_.taylor_step;
    ArmSet now{};
    T sp0[NArms][3], spm[NArms][3], spp[NArms][3];
    setpoints_at(path, T(0), set_, sp0, out.wrench, out.thrust);
    T u_scratch[6], t_scratch[3 * NArms];
    ArmSet near{};
    for (int i = 0; i < NArms; ++i)
      for (int j = 0; j < 3; ++j) near.value[i][j] = sp0[i][j];
    setpoints_at(path, -h, near, spm, u_scratch, t_scratch);
    setpoints_at(path, h, near, spp, u_scratch, t_scratch);
    // The robust allocation moves on from sp0 even at s = 0 (it converges over calls, each call
    // starting from the last): the second difference is taken about that step, so that it carries
    // the path's curvature and not the convergence (about sp0, each step's convergence c showed as
    // an acceleration 2 c / h^2 and `roll-90` left the envelope at 8.4 s instead of 12.3 s).
    T spc[NArms][3];
    if (cfg_.ik_method == ArmIk::Robust) setpoints_at(path, T(0), near, spc, u_scratch, t_scratch);
    else
      for (int i = 0; i < NArms; ++i)
        for (int j = 0; j < 3; ++j) spc[i][j] = sp0[i][j];
    for (int i = 0; i < NArms; ++i)
      for (int j = 0; j < 3; ++j) {
        now.value[i][j] = sp0[i][j];
        now.rate[i][j] = (spp[i][j] - spm[i][j]) / (T(2) * h);
        now.accel[i][j] = (spp[i][j] - T(2) * spc[i][j] + spm[i][j]) / (h * h);
      }
    set_ = now;
  }

  // Step 7: the law over every row with the set-points; its arm rows are the motor torques, its
  // base rows Xi and tau_B.
  void joint_torques(const BaseReference& r, const T* q, const T* qd, const Eval& e, const BaseDemand& b, Output& out) {
    T v[kSize];
    desired(r, set_, q, out.q_d, out.qd_d, out.qdd_d);
    for (int k = 0; k < kSize; ++k)
      v[k] = out.qdd_d[k] + cfg_.kp[k] * (out.q_d[k] - q[k]) + cfg_.kd[k] * (out.qd_d[k] - qd[k]);
    for (int i = 0; i < NArms; ++i)
      if (alloc_.failed(i)) v[arm(i) + 2] = T(0);  // a dead motor's propeller coasts
    for (int k = kBase; k < kSize; ++k) arm_accel_[k] = v[k];
    if (ablation_.arm_rows_underactuated_base) {
      // qdd_B = a_B - M_BB^-1 M_BA v_A: the base's response to the arms' commanded accelerations.
      T L[kBase][kBase], w[kBase];
      for (int r2 = 0; r2 < kBase; ++r2) {
        w[r2] = T(0);
        for (int c = kBase; c < kSize; ++c) w[r2] += e.M[r2 * kSize + c] * v[c];
        for (int c = 0; c < kBase; ++c) L[r2][c] = e.M[r2 * kSize + c];
      }
      if (linalg::cholesky<T, kBase>(L)) linalg::cholesky_solve<T, kBase>(L, w);
      for (int k = 0; k < kBase; ++k) v[k] = b.aB[k] - w[k];
    } else {
      for (int k = 0; k < kBase; ++k) v[k] = b.vB[k];
    }
    for (int row = 0; row < kSize; ++row) {
      T s = (ablation_.drop_coriolis ? T(0) : e.cqd[row]) + e.g[row] + e.f[row] + e.d[row];
      for (int c = 0; c < kSize; ++c) s += e.M[row * kSize + c] * v[c];
      out.tau[row] = s;
    }
    for (int i = 0; i < NArms; ++i)
      if (alloc_.failed(i)) out.tau[arm(i) + 2] = T(0);
    for (int k = 0; k < kRot; ++k) out.tau[k] = inertial_force(b.vB[k], k);
    for (int k = 0; k < 3; ++k) out.tau[kRot + k] = b.tauB[k];
  }

  // The integral of 5.21 and the feedforward's filter state, one period on (the filter exact for
  // the reference held over it).
  void advance(const BaseReference& r, const T* q) {
    const bool full = cfg_.reference == AttitudeReference::Full;
    for (int k = 0; k < kRot; ++k) integral_[k] += cfg_.dt * (r.q[k] - q[k]);
    for (int k = 0; k < kBase; ++k)
      if (full && lag(k) > T(0)) qdd_ff_[k] += (T(1) - std::exp(-cfg_.dt / lag(k))) * (r.qdd[k] - qdd_ff_[k]);
  }

  // The disturbance observer: d = K (qd_B - z), z' = a_model + d, so that d follows the base's
  // measured acceleration less the model's, a first-order filter of bandwidth K, without
  // differencing the measured velocity.
  void observe(const T* qd, const T* a_model) {
    const T K = cfg_.disturbance_observer_bandwidth;
    if (!(K > T(0))) return;
    for (int k = 0; k < kRot; ++k) {
      if (!observer_started_) observer_z_[k] = qd[k];
      observer_z_[k] += cfg_.dt * (a_model[k] + disturbance_[k]);
      disturbance_[k] = K * (qd[k] - observer_z_[k]);
    }
    observer_started_ = true;
  }

  static constexpr int arm(int i) { return kBase + 3 * i; }

  T lag(int k) const { return k < kRot ? cfg_.position_feedforward_lag : cfg_.feedforward_lag; }

  // Xi = W + m v on the position rows (5.23; W = m g0 n3).
  T inertial_force(T v, int k) const { return cfg_.mass * v + (k == 2 ? cfg_.weight : T(0)); }

  // The base's feedforward of `full`: q_B,d's acceleration, jerk and snap, or with
  // Config::feedforward_lag > 0 the acceleration through a first-order lag and the lag's own
  // derivatives, a' = (qdd_d - a) / lag, a'' = (qddd_d - a') / lag: continuous where the
  // reference's jerk steps (a cycloid's start and end), so tau_B's rate and the arm set-points'
  // rates are continuous there too. Other references: none.
  void feedforward(const BaseReference& r, T* ff, T* ff1, T* ff2) const {
    const bool full = cfg_.reference == AttitudeReference::Full;
    for (int k = 0; k < kBase; ++k) {
      if (!full) {
        ff[k] = ff1[k] = ff2[k] = T(0);
      } else if (lag(k) > T(0)) {
        ff[k] = qdd_ff_[k];
        ff1[k] = (r.qdd[k] - qdd_ff_[k]) / lag(k);
        ff2[k] = (r.qddd[k] - ff1[k]) / lag(k);
      } else {
        ff[k] = r.qdd[k];
        ff1[k] = r.qddd[k];
        ff2[k] = r.qdddd[k];
      }
    }
  }

  void start(const BaseReference& r, const T* q, const T* qd) {
    for (int i = 0; i < NArms; ++i) {
      set_.value[i][0] = q[arm(i)];
      set_.value[i][1] = q[arm(i) + 1];
      set_.value[i][2] = qd[arm(i) + 2];
      for (int j = 0; j < 3; ++j) set_.rate[i][j] = set_.accel[i][j] = T(0);
    }
    for (int k = 0; k < kSize; ++k) arm_accel_[k] = T(0);
    for (int k = 0; k < kBase; ++k) {
      qdd_ff_[k] = r.qdd[k];  // the lag starts settled
      integral_[k] = T(0);
    }
    started_ = true;
  }

  // The model at the measured state; the thrust and drag with the failed propellers' speeds 0.
  void evaluate(const T* q, const T* qd, Eval& e) const {
    model_.mass_matrix(q, qd, e.M);
    model_.coriolis_times_qd(q, qd, e.cqd);
    const T* qd_for_thrust = qd;
    T qd_failed_stopped[kSize];
    if (alloc_.failed_arms()) {
      for (int k = 0; k < kSize; ++k) qd_failed_stopped[k] = qd[k];
      for (int i = 0; i < NArms; ++i)
        if (alloc_.failed(i)) qd_failed_stopped[arm(i) + 2] = T(0);
      qd_for_thrust = qd_failed_stopped;
    }
    model_.thrust(q, qd_for_thrust, e.f);
    model_.drag(q, qd_for_thrust, e.d);
    model_.gravity(q, qd, e.g);
  }

  // The base rows of the model solved for qdd_B: M_BB qdd_B = -[C qd + f + d + g]_B - M_BA qdd_A,
  // qdd_A the arms' commanded accelerations of the previous call.
  void base_acceleration(const Eval& e, T* aB) const {
    T L[kBase][kBase];
    for (int r = 0; r < kBase; ++r) {
      T s = -(e.cqd[r] + e.f[r] + e.d[r] + e.g[r]);
      if (ablation_.base_accel_mode == 2)
        for (int c = kBase; c < kSize; ++c) s -= e.M[r * kSize + c] * arm_accel_[c];
      aB[r] = s;
      for (int c = 0; c < kBase; ++c) L[r][c] = e.M[r * kSize + c];
    }
    if (linalg::cholesky<T, kBase>(L)) linalg::cholesky_solve<T, kBase>(L, aB);
    else
      for (int r = 0; r < kBase; ++r) aB[r] = T(0);
  }

  // [C qd] of the angle rows for step 2: at the measured rates, or with the arms' twist and tilt
  // rates replaced by the set-points' rates (the propellers' speeds stay measured).
  void base_coriolis(const T* q, const T* qd, const Eval& e, T* out) const {
    if (ablation_.drop_coriolis) {
      for (int k = 0; k < 3; ++k) out[k] = T(0);
      return;
    }
    if (!ablation_.base_gyro_from_setpoints) {
      for (int k = 0; k < 3; ++k) out[k] = e.cqd[kRot + k];
      return;
    }
    T qd_mix[kSize], c[kSize];
    for (int k = 0; k < kSize; ++k) qd_mix[k] = qd[k];
    for (int i = 0; i < NArms; ++i) {
      qd_mix[arm(i)] = set_.rate[i][0];
      qd_mix[arm(i) + 1] = set_.rate[i][1];
    }
    model_.coriolis_times_qd(q, qd_mix, c);
    for (int k = 0; k < 3; ++k) out[k] = c[kRot + k];
  }

  // The desired vectors of step 7.
  void desired(const BaseReference& r, const ArmSet& s, const T* q, T* q_d, T* qd_d, T* qdd_d) const {
    const bool full = cfg_.reference == AttitudeReference::Full;
    const bool rates = cfg_.reference != AttitudeReference::Printed;
    const bool arm_accel =
        full || (cfg_.reference == AttitudeReference::Thesis && ablation_.thesis_setpoint_accelerations);
    for (int k = 0; k < kBase; ++k) {
      q_d[k] = r.q[k];
      qd_d[k] = rates ? r.qd[k] : T(0);
      qdd_d[k] = full ? r.qdd[k] : T(0);
    }
    for (int i = 0; i < NArms; ++i) {
      const int a = arm(i);
      q_d[a] = s.value[i][0];
      q_d[a + 1] = s.value[i][1];
      q_d[a + 2] = q[a + 2];  // the propeller's angle is not controlled (its position gain is 0)
      qd_d[a] = rates ? s.rate[i][0] : T(0);
      qd_d[a + 1] = rates ? s.rate[i][1] : T(0);
      qd_d[a + 2] = s.value[i][2];
      qdd_d[a] = arm_accel ? s.accel[i][0] : T(0);
      qdd_d[a + 1] = arm_accel ? s.accel[i][1] : T(0);
      qdd_d[a + 2] = arm_accel ? s.rate[i][2] : T(0);
    }
  }

  // Steps 3-5 at the time offset s along the nominal path (step 6): base angles q_B(s), tau_B(s),
  // Xi(s); branches nearest `near`'s values. Writes the set-points, the wrench u and the thrusts t.
  void setpoints_at(const Path& p, T s, const ArmSet& near, T (&sp)[NArms][3], T* u, T* t) const {
    const T half_s2 = T(0.5) * s * s;
    const auto along = [&](int k) { return p.q[k] + s * p.qd[k] + half_s2 * p.aB[k]; };
    const T ps = along(kRot), th = along(kRot + 1), ph = along(kRot + 2);
    T tau[3];
    for (int k = 0; k < 3; ++k) tau[k] = p.tauB[k] + s * p.tauB_dot[k] + half_s2 * p.tauB_ddot[k];
    const T st = std::sin(th), ct = std::cos(th), sf = std::sin(ph), cf = std::cos(ph);
    // J_w^T x = tau with J_w = [[-s_th, 0, 1], [c_th s_ph, c_ph, 0], [c_th c_ph, -s_ph, 0]].
    const T eps = T(1e-6);
    const T ct_safe = std::abs(ct) > eps ? ct : (ct < T(0) ? -eps : eps);
    const T w = (tau[0] + st * tau[2]) / ct_safe;
    u[3] = tau[2];
    u[4] = cf * tau[1] + sf * w;
    u[5] = -sf * tau[1] + cf * w;
    // F_B = R_NB^T Xi, R_NB = R_z(psi) R_y(theta) R_x(phi); the spherical copter's Xi = W.
    T xi[3] = {T(0), T(0), cfg_.weight};
    for (int k = 0; k < kRot; ++k) xi[k] = inertial_force(p.vB[k] + s * p.vB_dot[k] + half_s2 * p.vB_ddot[k], k);
    const T sy = std::sin(ps), cy = std::cos(ps);
    const T a0 = cy * xi[0] + sy * xi[1], a1 = -sy * xi[0] + cy * xi[1];
    u[0] = ct * a0 - st * xi[2];
    const T b2 = st * a0 + ct * xi[2];
    u[1] = cf * a1 + sf * b2;
    u[2] = -sf * a1 + cf * b2;
    if (cfg_.ik_method == ArmIk::Robust) {
      ArmSetpoint<T> from[NArms], to[NArms];
      for (int i = 0; i < NArms; ++i) from[i] = {near.value[i][0], near.value[i][1], near.value[i][2]};
      robust_allocation(alloc_, cfg_.arms, u, from, cfg_.robust, to, t);
      for (int i = 0; i < NArms; ++i) {
        sp[i][0] = to[i].alpha;
        sp[i][1] = to[i].beta;
        sp[i][2] = to[i].gamma_dot;
      }
      return;
    }
    alloc_.thrust_vectors(u, t);
    for (int i = 0; i < NArms; ++i) {
      const ArmSetpoint<T> a = arm_inverse_kinematics(cfg_.arms[i], t + 3 * i, near.value[i][0], near.value[i][1], cfg_.ik);
      sp[i][0] = a.alpha;
      sp[i][1] = a.beta;
      sp[i][2] = a.gamma_dot;
    }
  }

  Config cfg_{};
  Allocation<T, NArms> alloc_{};
  HierarchicalAblation ablation_{};
  Gen model_{};
  ArmSet set_{};
  T arm_accel_[kSize] = {};  // the last commanded accelerations (arm rows)
  bool started_ = false;
  T qdd_ff_[kBase] = {};    // the lagged base acceleration of feedforward()
  T disturbance_[kBase] = {}, observer_z_[kBase] = {};  // the observer's estimate and state (x, y, z)
  bool observer_started_ = false;
  T integral_[kBase] = {};  // e_i of 5.21 (x, y, z; the angles' entries stay 0)
};

}  // namespace ttgen::runtime
