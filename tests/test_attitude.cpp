// The spherical copter's attitude control (thesis 4.9): the wrench mapper (allocation.hpp), the arm
// inverse kinematics (arm_inverse_kinematics.hpp), the gains and the hierarchical controller
// (hierarchical_controller.hpp), and its closed loop on the exact/cad and MuJoCo plants (attitude.hpp).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "attitude.hpp"
#pragma GCC diagnostic pop
#include "derivation.hpp"
#include "evaluator.hpp"
#include "twist_tilt_spherical_exact_cad.hpp"

#include "heap_counter.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>

namespace {

namespace rt = ttgen::runtime;
namespace at = ttgen::experiments::attitude;
using ttgen::experiments::kDeg;

const std::string kSource = TTGEN_SOURCE_DIR;

// Closed-loop limits (deg) on the shortened yaw-pitch: the targets, 1 / 1 with `full` (on
// the thesis-ch3/cad model) and 4 / 2 with `thesis` (attitude / arm). Measured (Release): full
// 0.465 / 0.546, thesis 3.632 / 1.265. The negative control without the gyroscopic terms measured
// 0.503 / 2.647: it costs a factor 5 in the arm error, which these limits catch.
constexpr double kFullAttitudeLimitDeg = 1.0, kFullArmLimitDeg = 1.0;
constexpr double kThesisAttitudeLimitDeg = 4.0, kThesisArmLimitDeg = 2.0;
constexpr double kMujocoLimitDeg = 4e-13;  // measured 4.3e-14 deg (3.4e-14 before the lanes changed the round-off)

at::Copter copter(const std::string& file = "models/twist_tilt.yaml") {
  const ttgen::Model m = ttgen::load_model(kSource + "/" + file, "spherical", "cad");
  return at::copter_from_model(m);
}

template <int N>
rt::Allocation<double, N> allocation(const at::Copter& c) {
  rt::ArmGeometry<double> arms[N];
  for (int i = 0; i < N; ++i) arms[i] = c.arms[static_cast<size_t>(i)];
  rt::Allocation<double, N> a;
  EXPECT_TRUE(a.configure(arms, c.c_p, c.c_t));
  return a;
}

// A A^+ = E6, A (A^+ u) = u, and A^+ u is the least-norm solution (orthogonal to A's null space).
template <int N>
void check_allocation(const at::Copter& c) {
  ASSERT_EQ(c.arms.size(), static_cast<size_t>(N));
  const rt::Allocation<double, N> a = allocation<N>(c);
  double worst = 0;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) {
      double s = 0;
      for (int j = 0; j < 3 * N; ++j) s += a.A(r, j) * a.pinv(j, k);
      worst = std::max(worst, std::abs(s - (r == k ? 1.0 : 0.0)));
    }
  EXPECT_LT(worst, 1e-9);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    double w[6] = {u(rng), u(rng), 20.0 + u(rng), u(rng), u(rng), u(rng)}, t[3 * N], back[6];
    a.thrust_vectors(w, t);
    a.wrench(t, back);
    for (int r = 0; r < 6; ++r) EXPECT_NEAR(back[r], w[r], 1e-9 * (1.0 + std::abs(w[r])));
    // Any other solution t + n (n in the null space: n - A^+ A n) is longer.
    double n[3 * N], An[6], pAn[3 * N];
    for (double& x : n) x = 1e4 * u(rng);
    a.wrench(n, An);
    a.thrust_vectors(An, pAn);
    double norm_t = 0, norm_other = 0, dot = 0;
    for (int j = 0; j < 3 * N; ++j) {
      const double nn = n[j] - pAn[j];
      norm_t += t[j] * t[j];
      norm_other += (t[j] + nn) * (t[j] + nn);
      dot += t[j] * nn;
    }
    EXPECT_LT(std::abs(dot), 1e-9 * norm_other);
    EXPECT_GT(norm_other, norm_t);
  }
}

TEST(Allocation, CopterFourArms) { check_allocation<4>(copter()); }
TEST(Allocation, HexacopterSixArms) { check_allocation<6>(copter("models/hexa_twist_tilt.yaml")); }
TEST(Allocation, XQuadFourArmsAt45Degrees) { check_allocation<4>(copter("models/x_twist_tilt.yaml")); }

// The model file's geometry reproduces the thesis's 2.26: J_i = c_p l_S (b1^i)^ + (-1)^i c_t E3 with
// b1^i the columns of R_i (2.6).
TEST(Allocation, CopterIsEquation226) {
  const at::Copter c = copter();
  const rt::Allocation<double, 4> a = allocation<4>(c);
  const double l_S = 0.41477, c_p = 9.14e-5, c_t = 4.04e-6;
  const double b1[4][3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (int i = 0; i < 4; ++i) {
    const double sign = (i + 1) % 2 == 0 ? 1.0 : -1.0;  // (-1)^i, i = 1..4
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) {
        double e[3] = {0, 0, 0}, x[3];
        e[k] = 1;
        rt::linalg::cross(b1[i], e, x);
        EXPECT_NEAR(a.A(r, 3 * i + k), r == k ? c_p : 0.0, 1e-15);
        EXPECT_NEAR(a.A(3 + r, 3 * i + k), c_p * l_S * x[r] + (r == k ? sign * c_t : 0.0), 1e-12) << i << r << k;
      }
  }
}

// ---- Inverse kinematics -----------------------------------------------------------------------

TEST(ArmIk, RoundTripThrustToAnglesToThrust) {
  const at::Copter c = copter();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a(-3.0, 3.0), b(-1.45, 1.45), w(100.0, 400.0);
  for (const auto& g : c.arms)
    for (int trial = 0; trial < 200; ++trial) {
      const double alpha = a(rng), beta = b(rng), gd = g.spin * w(rng);
      double p3[3], t[3];
      rt::arm_thrust_direction(g, alpha, beta, p3);
      for (int r = 0; r < 3; ++r) t[r] = gd * gd * p3[r];
      const rt::ArmSetpoint<double> s = rt::arm_inverse_kinematics(g, t, alpha + 0.1, beta - 0.1);
      EXPECT_NEAR(s.alpha, alpha, 1e-9);
      EXPECT_NEAR(s.beta, beta, 1e-9);
      EXPECT_NEAR(s.gamma_dot, gd, 1e-9 * std::abs(gd));
    }
}

// Sweeping the thrust direction round and round: alpha runs on past +-pi without a 2 pi jump, and the
// other branch (alpha + pi, pi - beta) is taken when the arm is already on it.
TEST(ArmIk, BranchNearestTheCurrentAnglesIsContinuous) {
  const at::Copter c = copter();
  const auto& g = c.arms[0];
  double alpha = 0, beta = 0.3, max_step = 0;
  for (int k = 1; k <= 2000; ++k) {
    const double a_true = 0.01 * k, b_true = 0.3 + 0.2 * std::sin(0.005 * k);  // alpha to 20 rad (> 3 turns)
    double p3[3], t[3];
    rt::arm_thrust_direction(g, a_true, b_true, p3);
    for (int r = 0; r < 3; ++r) t[r] = 7e4 * p3[r];
    const rt::ArmSetpoint<double> s = rt::arm_inverse_kinematics(g, t, alpha, beta);
    max_step = std::max({max_step, std::abs(s.alpha - alpha), std::abs(s.beta - beta)});
    alpha = s.alpha;
    beta = s.beta;
  }
  EXPECT_NEAR(alpha, 20.0, 1e-9);
  EXPECT_LT(max_step, 0.02);
  // On the other branch: the same thrust from (alpha + pi, pi - beta) stays there.
  double p3[3], t[3];
  rt::arm_thrust_direction(g, 0.2, 0.3, p3);
  for (int r = 0; r < 3; ++r) t[r] = 7e4 * p3[r];
  const rt::ArmSetpoint<double> s = rt::arm_inverse_kinematics(g, t, 0.2 + 3.1, 3.14159 - 0.3);
  EXPECT_NEAR(s.alpha, 0.2 + rt::ik_detail::pi<double>(), 1e-9);
  EXPECT_NEAR(s.beta, rt::ik_detail::pi<double>() - 0.3, 1e-9);
}

TEST(ArmIk, ZeroThrustKeepsTheAnglesAndStopsThePropeller) {
  const at::Copter c = copter();
  const double t[3] = {0, 0, 0};
  const rt::ArmSetpoint<double> s = rt::arm_inverse_kinematics(c.arms[1], t, 0.4, -0.2);
  EXPECT_EQ(s.alpha, 0.4);
  EXPECT_EQ(s.beta, -0.2);
  EXPECT_EQ(s.gamma_dot, 0.0);
  const float tf[3] = {1e-9f, 0.0f, 0.0f};
  rt::ArmGeometry<float> gf{};
  for (int r = 0; r < 3; ++r) {
    gf.twist_axis[r] = static_cast<float>(c.arms[1].twist_axis[r]);
    gf.tilt_axis[r] = static_cast<float>(c.arms[1].tilt_axis[r]);
  }
  gf.spin = -1.0f;
  const rt::ArmSetpoint<float> sf = rt::arm_inverse_kinematics(gf, tf, 0.4f, -0.2f);
  EXPECT_TRUE(std::isfinite(sf.alpha) && std::isfinite(sf.beta) && std::isfinite(sf.gamma_dot));
}

// beta = +-90 deg: p3 along the twist axis, alpha free; it is held and the thrust still reproduced.
TEST(ArmIk, TiltNearNinetyDegrees) {
  const at::Copter c = copter();
  const auto& g = c.arms[2];
  for (double beta : {rt::ik_detail::pi<double>() / 2, rt::ik_detail::pi<double>() / 2 - 1e-6, -rt::ik_detail::pi<double>() / 2 + 1e-7}) {
    double p3[3], t[3];
    rt::arm_thrust_direction(g, 0.7, beta, p3);
    for (int r = 0; r < 3; ++r) t[r] = 5e4 * p3[r];
    const rt::ArmSetpoint<double> s = rt::arm_inverse_kinematics(g, t, 0.5, beta);
    ASSERT_TRUE(std::isfinite(s.alpha) && std::isfinite(s.beta));
    double back[3];
    rt::arm_thrust_direction(g, s.alpha, s.beta, back);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(back[r], p3[r], 1e-4);
    EXPECT_NEAR(s.beta, beta, 1e-4);
  }
}

// The robust allocation (--allocation robust, robust_allocation.hpp): the wrench and the arms'
// set-points solved together by damped least squares, call after call from the previous set-points.
struct RobustFixture {
  at::Copter c = copter();
  rt::ArmGeometry<double> arms[4];
  rt::Allocation<double, 4> a;
  rt::RobustAllocationParameters<double> p;
  double w_hover = 0;
  RobustFixture() {
    for (int i = 0; i < 4; ++i) arms[i] = c.arms[static_cast<size_t>(i)];
    a = allocation<4>(c);
    w_hover = c.mass * c.g0 / (4.0 * c.c_p);
    p.w_scale = w_hover;
    p.w_floor = 0.1 * w_hover;
  }
  // The thesis's set-points for u: A^+ u, then atan2 per arm from `near`.
  void thesis(const double* u, rt::ArmSetpoint<double> (&sp)[4]) const {
    double t[12];
    a.thrust_vectors(u, t);
    for (int i = 0; i < 4; ++i) sp[i] = rt::arm_inverse_kinematics(arms[i], t + 3 * i, sp[i].alpha, sp[i].beta);
  }
  // |A t - u| / |u|.
  double wrench_error(const double* t, const double* u) const {
    double w[6], e = 0, n = 0;
    a.wrench(t, w);
    for (int r = 0; r < 6; ++r) {
      e += (w[r] - u[r]) * (w[r] - u[r]);
      n += u[r] * u[r];
    }
    return std::sqrt(e / n);
  }
};

// Away from the singularities its fixed point is the thesis's allocation: from one 1 kHz period
// away (0.01 rad, 1 % speed), the calls of 0.2 s converge to A^+ u and atan2's angles.
TEST(RobustAllocation, ConvergesToTheThesissAllocationAwayFromSingularities) {
  const RobustFixture f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> force(-3.0, 3.0), torque(-0.3, 0.3), d(-0.01, 0.01);
  double worst = 0, worst_wrench = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const double weight = f.c.mass * f.c.g0;
    const double u[6] = {force(rng), force(rng), weight + force(rng), torque(rng), torque(rng), torque(rng)};
    rt::ArmSetpoint<double> target[4] = {}, sp[4], next[4];
    f.thesis(u, target);
    for (int i = 0; i < 4; ++i)
      sp[i] = {target[i].alpha + d(rng), target[i].beta + d(rng), target[i].gamma_dot * (1.0 + d(rng))};
    double t[12];
    for (int k = 0; k < 200; ++k) {
      rt::robust_allocation(f.a, f.arms, u, sp, f.p, next, t);
      for (int i = 0; i < 4; ++i) sp[i] = next[i];
    }
    for (int i = 0; i < 4; ++i)
      worst = std::max({worst, std::abs(sp[i].alpha - target[i].alpha), std::abs(sp[i].beta - target[i].beta),
                        std::abs(sp[i].gamma_dot - target[i].gamma_dot) / std::abs(target[i].gamma_dot)});
    worst_wrench = std::max(worst_wrench, f.wrench_error(t, u));
  }
  std::printf("robust vs thesis set-points after 200 calls, worst %.2e; wrench error %.2e\n", worst, worst_wrench);
  EXPECT_LT(worst, 6e-15);  // measured 6.1e-16
  EXPECT_LT(worst_wrench, 1.5e-15);  // measured 1.5e-16
}

// Rolled by 90 deg the weight is along the base's y axis, so A^+ gives arms 2 and 4 (twist axes
// along y) thrusts along their twist axes; a small force circling about y then makes atan2 run
// their twists round with it, 0.05 rad a call. The robust allocation leaves those twists nearly
// where they are and delivers the wrench with the other arms.
TEST(RobustAllocation, TiltOfNinetyDegreesDoesNotSwingTheTwist) {
  const RobustFixture f;
  const double weight = f.c.mass * f.c.g0, side = 0.01 * weight;
  const auto wrench = [&](int k, double* u) {
    const double a = 0.05 * k;
    u[0] = side * std::cos(a);
    u[1] = weight;
    u[2] = side * std::sin(a);
    u[3] = u[4] = u[5] = 0;
  };
  rt::ArmSetpoint<double> atan_sp[4] = {}, robust_sp[4], next[4];
  double u[6], t[12];
  wrench(0, u);
  f.thesis(u, atan_sp);
  for (int i = 0; i < 4; ++i) robust_sp[i] = atan_sp[i];
  double atan_step = 0, robust_step = 0, robust_error = 0;
  for (int k = 1; k <= 500; ++k) {
    wrench(k, u);
    rt::ArmSetpoint<double> before[4];
    for (int i = 0; i < 4; ++i) before[i] = atan_sp[i];
    f.thesis(u, atan_sp);
    rt::robust_allocation(f.a, f.arms, u, robust_sp, f.p, next, t);
    for (int i : {1, 3}) {
      atan_step = std::max(atan_step, std::abs(atan_sp[i].alpha - before[i].alpha));
      robust_step = std::max(robust_step, std::abs(next[i].alpha - robust_sp[i].alpha));
    }
    for (int i = 0; i < 4; ++i) robust_sp[i] = next[i];
    if (k > 20) robust_error = std::max(robust_error, f.wrench_error(t, u));
  }
  std::printf("arms 2 and 4, twist step per call: atan2 %.4f rad, robust %.5f rad; robust wrench error %.2e\n",
              atan_step, robust_step, robust_error);
  EXPECT_GT(atan_step, 0.049);
  EXPECT_LT(robust_step, 0.01 * atan_step);  // measured 6e-4 of it
  EXPECT_LT(robust_error, 3e-7);  // measured 2.6e-8
}

// A roll torque that takes the share of the weight of the arm at -y through zero and reverses it:
// the robust allocation turns the arm over no faster than its trust region (w shrinks and the floor
// of its angle columns lets it turn) and ends on the reversed thrust with the wrench met. (atan2
// stays continuous here too, largest step 0.009 rad: A^+ also gives that arm a share of the torque
// through the drag, along x, so its thrust turns through the horizontal instead of through zero.)
TEST(RobustAllocation, ThrustThroughZeroTurnsTheArmGradually) {
  const RobustFixture f;
  int low = 0;  // the arm at -y
  for (int i = 0; i < 4; ++i)
    if (f.arms[i].pivot[1] < f.arms[low].pivot[1]) low = i;
  const double weight = f.c.mass * f.c.g0, lever = -f.arms[low].pivot[1];
  ASSERT_GT(lever, 0.1);
  rt::ArmSetpoint<double> atan_sp[4] = {}, robust_sp[4], next[4];
  double u[6] = {0, 0, weight, 0, 0, 0}, t[12];
  f.thesis(u, atan_sp);
  for (int i = 0; i < 4; ++i) robust_sp[i] = atan_sp[i];
  double atan_step = 0, robust_step = 0;
  const int K = 2000, hold = 1000;
  for (int k = 1; k <= K + hold; ++k) {
    // From 0 to a roll torque of weight * lever: A^+ gives the arm at -y a quarter of the weight
    // minus half of it.
    u[3] = weight * lever * std::min(1.0, static_cast<double>(k) / K);
    rt::ArmSetpoint<double> before[4];
    for (int i = 0; i < 4; ++i) before[i] = atan_sp[i];
    f.thesis(u, atan_sp);
    rt::robust_allocation(f.a, f.arms, u, robust_sp, f.p, next, t);
    for (int i = 0; i < 4; ++i) {
      atan_step = std::max({atan_step, std::abs(atan_sp[i].alpha - before[i].alpha), std::abs(atan_sp[i].beta - before[i].beta)});
      robust_step = std::max({robust_step, std::abs(next[i].alpha - robust_sp[i].alpha), std::abs(next[i].beta - robust_sp[i].beta)});
      robust_sp[i] = next[i];
    }
  }
  double t_star[12];
  f.a.thrust_vectors(u, t_star);
  double p3[3];
  const double* t_low = t_star + 3 * low;
  rt::arm_thrust_direction(f.arms[low], robust_sp[low].alpha, robust_sp[low].beta, p3);
  const double along = rt::linalg::dot3(p3, t_low) / std::sqrt(rt::linalg::dot3(t_low, t_low));
  std::printf("largest angle step: atan2 %.3f rad, robust %.4f rad; the arm at -y at the end: 1 - p3 . t*/|t*| = %.2e, "
              "wrench error %.2e\n", atan_step, robust_step, 1.0 - along, f.wrench_error(t, u));
  EXPECT_LT(t_low[2], 0.0);  // the thesis's thrust of that arm did reverse
  EXPECT_LE(robust_step, f.p.max_step + 1e-12);
  EXPECT_GT(along, 1.0 - 1e-14);  // measured 1 - 0
  EXPECT_LT(f.wrench_error(t, u), 1e-15);  // measured 7e-17
}

// ---- Gains and controller ---------------------------------------------------------------------

TEST(AttitudeGains, ThesisWeightsGiveDecoupledPdGains) {
  const rt::AttitudeGains g = rt::design_attitude_gains(4);
  const double kp_b = std::sqrt(10.0), kd_b = std::sqrt(5.0 + 2.0 * kp_b);
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j)
      if (i != j) {
        EXPECT_NEAR(g.Kp(i, j), 0.0, 1e-6);
        EXPECT_NEAR(g.Kd(i, j), 0.0, 1e-6);
      }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(g.Kp(k, k), kp_b, 1e-6);
    EXPECT_NEAR(g.Kd(k, k), kd_b, 1e-6);
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(g.Kp(3 + 3 * i, 3 + 3 * i), 10.0, 1e-6);
    EXPECT_NEAR(g.Kd(3 + 3 * i, 3 + 3 * i), std::sqrt(21.0), 1e-6);
    EXPECT_NEAR(g.Kp(4 + 3 * i, 4 + 3 * i), 100.0, 1e-4);
    EXPECT_EQ(g.Kp(5 + 3 * i, 5 + 3 * i), 0.0);
    EXPECT_NEAR(g.Kd(5 + 3 * i, 5 + 3 * i), std::sqrt(1000.0 + 2.0 * std::sqrt(1e-3)), 1e-4);
  }
}

// At hover the mapper's wrench is the weight and the set-points are the hover state; compute() does
// not allocate; float agrees with double.
TEST(HierarchicalController, HoverHeapFreeFloatMatchesDouble) {
  const at::Copter c = copter();
  at::Controller<> ctrl;
  ASSERT_TRUE(ctrl.configure(at::controller_config(c, rt::AttitudeReference::Thesis)));
  at::Vec q, qd;
  at::initial_state(c, q, qd);
  at::Controller<>::BaseReference r;
  at::Controller<>::Output out{};
  const long before = g_allocations.load();
  for (int k = 0; k < 10; ++k) ctrl.compute(r, q.data(), qd.data(), out);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_NEAR(out.wrench[2], c.mass * c.g0, 1e-9);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(out.q_d[3 + 3 * i], 0.0, 1e-3);
    EXPECT_NEAR(out.qd_d[5 + 3 * i], qd(5 + 3 * i), 1e-3 * std::abs(qd(5 + 3 * i)));
  }
  // float
  using F = rt::HierarchicalController<at::ControlModel, 4, float>;
  const auto cd = at::controller_config(c, rt::AttitudeReference::Thesis);
  F::Config cf;
  for (int i = 0; i < 4; ++i)
    for (int r3 = 0; r3 < 3; ++r3) {
      cf.arms[i].twist_axis[r3] = static_cast<float>(cd.arms[i].twist_axis[r3]);
      cf.arms[i].tilt_axis[r3] = static_cast<float>(cd.arms[i].tilt_axis[r3]);
      cf.arms[i].pivot[r3] = static_cast<float>(cd.arms[i].pivot[r3]);
      cf.arms[i].spin = static_cast<float>(cd.arms[i].spin);
    }
  cf.c_p = static_cast<float>(cd.c_p), cf.c_t = static_cast<float>(cd.c_t), cf.weight = static_cast<float>(cd.weight);
  for (int k = 0; k < 15; ++k) cf.kp[k] = static_cast<float>(cd.kp[k]), cf.kd[k] = static_cast<float>(cd.kd[k]);
  F fc;
  ASSERT_TRUE(fc.configure(cf));
  float qf[15], qdf[15];
  for (int k = 0; k < 15; ++k) qf[k] = static_cast<float>(q(k) + 0.01 * k), qdf[k] = static_cast<float>(qd(k) + (k % 3 == 2 ? 0.0 : 0.02));
  at::Vec q2, qd2;
  for (int k = 0; k < 15; ++k) q2(k) = qf[k], qd2(k) = qdf[k];
  at::Controller<> ctrl2;
  ctrl2.configure(cd);
  F::BaseReference rf;
  F::Output of{};
  fc.compute(rf, qf, qdf, of);
  ctrl2.compute(r, q2.data(), qd2.data(), out);
  for (int k = 3; k < 15; ++k) EXPECT_NEAR(of.tau[k], out.tau[k], 1e-3 * (1.0 + std::abs(out.tau[k]))) << k;
  for (int k = 3; k < 15; ++k) EXPECT_NEAR(of.q_d[k], out.q_d[k], 1e-4) << k;
}

// The committed plant header is the model file's exact/cad derivation (as evaluated by the
// derivation's own program) at random states.
TEST(AttitudePlant, CommittedHeaderIsTheFilesExactCadModel) {
  const ttgen::Model m = ttgen::load_model(kSource + "/models/twist_tilt.yaml", "spherical", "cad");
  const ttgen::Derivation d = ttgen::derive(m, ttgen::parse_rule_set("exact"), false);
  const ttgen::NumericEquations eq(d);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    double q[15], qd[15], M[225], cqd[15], f[15], dr[15], g[15], M2[225], c2[15], f2[15], d2[15], g2[15];
    for (int k = 0; k < 15; ++k) q[k] = u(rng), qd[k] = (k % 3 == 2 && k > 2 ? 300.0 : 1.0) * u(rng);
    eq.evaluate(q, qd, M, cqd, f, dr, g);
    ttgen_generated::twist_tilt_spherical_exact_cad::Equations::mass_matrix(q, qd, M2);
    ttgen_generated::twist_tilt_spherical_exact_cad::Equations::coriolis_times_qd(q, qd, c2);
    ttgen_generated::twist_tilt_spherical_exact_cad::Equations::thrust(q, qd, f2);
    ttgen_generated::twist_tilt_spherical_exact_cad::Equations::drag(q, qd, d2);
    ttgen_generated::twist_tilt_spherical_exact_cad::Equations::gravity(q, qd, g2);
    for (int k = 0; k < 225; ++k) EXPECT_NEAR(M2[k], M[k], 1e-12);
    for (int k = 0; k < 15; ++k) {
      EXPECT_NEAR(c2[k], cqd[k], 1e-9 * (1.0 + std::abs(cqd[k])));
      EXPECT_NEAR(f2[k] + d2[k], f[k] + dr[k], 1e-12 * (1.0 + std::abs(f[k])));
      EXPECT_NEAR(g2[k], g[k], 1e-12);
    }
  }
}

// ---- Closed loop ------------------------------------------------------------------------------


template <class Gen = at::ControlModel>
at::Result run(const at::Copter& c, rt::AttitudeReference ref, bool mujoco, double seconds,
               const std::function<void(typename at::Controller<Gen>::Config&)>& tweak = {},
               const rt::HierarchicalAblation& ablation = {}) {
  at::Experiment e = at::make_experiment("yaw-pitch", true);
  e.duration = seconds;
  at::Controller<Gen> ctrl;
  auto cfg = at::controller_config<Gen>(c, ref);
  if (tweak) tweak(cfg);
  EXPECT_TRUE(ctrl.configure(cfg));
  ctrl.set_ablation(ablation);
  at::Options o;
  o.reference = ref;
  if (mujoco) {
    const ttgen::Model m = ttgen::load_model(kSource + "/models/twist_tilt.yaml", "spherical", "cad");
    return at::simulate(at::MujocoPlant(m, 1.0 / o.plant_hz), ctrl, e, c, o);
  }
  return at::simulate(at::ExactPlant{}, ctrl, e, c, o);
}

void print(const char* what, const at::Result& r) {
  std::printf("%s: %.3f s simulated, bounded %s, max attitude error %.4f deg, max arm error %.4f deg\n", what,
              r.simulated_s, r.metrics.bounded() ? "yes" : "no", r.metrics.max_attitude_error / kDeg,
              r.metrics.max_arm_error / kDeg);
}

// The shortened yaw-pitch experiment (hover, yaw 0 -> 180 deg, hold, pitch 0 -> 30 deg: 27.5 s; the
// first 4 s under the sanitizers) on the exact/cad plant: `full` on the thesis-ch3/cad model (the
// configuration of the 1 deg targets), `thesis` on the thesis/ideal one (like for like).
double scenario_s() { return ttgen::test::short_closed_loops() ? 4.0 : at::make_experiment("yaw-pitch", true).duration; }
using FullModel = at::ThesisCh3CadModel;

// Bounded over the whole scenario and within the limits (deg): what the two references must do,
// and what each negative control must not.
bool tracks(const at::Result& r, double attitude_deg, double arm_deg) {
  return r.metrics.bounded() && r.simulated_s == scenario_s() && r.metrics.max_attitude_error < attitude_deg * kDeg &&
         r.metrics.max_arm_error < arm_deg * kDeg;
}
void expect_tracks(const at::Result& r, double attitude_deg, double arm_deg) {
  EXPECT_TRUE(r.metrics.bounded());
  EXPECT_DOUBLE_EQ(r.simulated_s, scenario_s());
  EXPECT_LT(r.metrics.max_attitude_error, attitude_deg * kDeg);
  EXPECT_LT(r.metrics.max_arm_error, arm_deg * kDeg);
}

TEST(AttitudeClosedLoop, FullReferenceTracksTheShortenedYawPitch) {
  const at::Result r = run<FullModel>(copter(), rt::AttitudeReference::Full, false, scenario_s());
  print("full, exact/cad", r);
  expect_tracks(r, kFullAttitudeLimitDeg, kFullArmLimitDeg);
}

TEST(AttitudeClosedLoop, ThesisReferenceTracksTheShortenedYawPitch) {
  const at::Result r = run(copter(), rt::AttitudeReference::Thesis, false, scenario_s());
  print("thesis, exact/cad", r);
  expect_tracks(r, kThesisAttitudeLimitDeg, kThesisArmLimitDeg);
}

// Negative controls: the same scenario with the set-points' rates taken along the commanded base
// acceleration v_B instead of the model's (the positive feedback of docs/CONTROL.md), and with the
// gyroscopic and Coriolis terms left out of N. Each must break what the tests above assert.
TEST(AttitudeClosedLoop, NegativeControlCommandedBaseAccelerationFails) {
  if (ttgen::test::short_closed_loops()) GTEST_SKIP() << "the shortened-further scenario ends before the divergence (measured at 10.3 s)";
  const at::Result r = run<FullModel>(copter(), rt::AttitudeReference::Full, false, scenario_s(),
                                      {}, [] {
                                        rt::HierarchicalAblation a;
                                        a.base_accel_mode = 0;
                                        return a;
                                      }());
  print("full, rates along v_B (negative control)", r);
  EXPECT_FALSE(tracks(r, kFullAttitudeLimitDeg, kFullArmLimitDeg));
}

TEST(AttitudeClosedLoop, NegativeControlWithoutGyroscopicTermsFails) {
  if (ttgen::test::short_closed_loops()) GTEST_SKIP() << "the arm error grows in the pitch move, after the shortened-further scenario";
  const at::Result r = run<FullModel>(copter(), rt::AttitudeReference::Full, false, scenario_s(),
                                      {}, [] {
                                        rt::HierarchicalAblation a;
                                        a.drop_coriolis = true;
                                        return a;
                                      }());
  print("full, C qd left out of N (negative control)", r);
  EXPECT_FALSE(tracks(r, kFullAttitudeLimitDeg, kFullArmLimitDeg));
}

// MuJoCo stepping the MJCF of the same model with the same torques, thrusts and drags closes the
// same loop: over the hover and the start of the first yaw the attitudes agree.
TEST(AttitudeClosedLoop, MujocoPlantMatchesTheExactCadPlant) {
  const at::Copter c = copter();
  const double T = 3.0;
  const at::Result a = run<FullModel>(c, rt::AttitudeReference::Full, false, T);
  const at::Result b = run<FullModel>(c, rt::AttitudeReference::Full, true, T);
  ASSERT_EQ(a.log.size(), b.log.size());
  double worst = 0;
  for (size_t k = 0; k < a.log.size(); ++k)
    for (int i = 0; i < 15; ++i)
      if (i % 3 != 2 || i < 3) worst = std::max(worst, std::abs(a.log[k].q[i] - b.log[k].q[i]));
  std::printf("MuJoCo vs exact/cad, %g s: max angle difference %.3g deg\n", T, worst / kDeg);
  EXPECT_LT(worst, kMujocoLimitDeg * kDeg);
}

}  // namespace

// ---- Errata (docs/ERRATA.md) ----------------------------------------------------------------

namespace errata {

// 4.294 as printed has no q̈_d: on the base (the `thesis` reference) the computed-torque law lags a
// moving reference by about its acceleration over K_p; with q̈_d (`full`, the same controller
// model) the lag is a fraction of it. Measured on the shortened yaw-pitch: 3.63 deg against 0.86.
TEST(AttitudeClosedLoop, Erratum4_294WithoutAccelerationLags) {
  if (ttgen::test::short_closed_loops()) GTEST_SKIP() << "the shortened-further scenario ends in the first yaw's start";
  const at::Result printed = run(copter(), rt::AttitudeReference::Thesis, false, scenario_s());
  const at::Result with_acceleration = run(copter(), rt::AttitudeReference::Full, false, scenario_s());
  std::printf("max attitude error: 4.294 as printed %.3f deg, with qdd_d %.3f deg\n",
              printed.metrics.max_attitude_error / kDeg, with_acceleration.metrics.max_attitude_error / kDeg);
  EXPECT_GT(printed.metrics.max_attitude_error, 3.0 * with_acceleration.metrics.max_attitude_error);
}

// Fig. 4.7's trajectory (4.9: "yaws another 30°") yaws 180° again, as Fig. 4.5's does, and its
// motion at 40 s (5.3.1: "the negative pitch action") is the roll back to zero; the pitch stays 0.
TEST(AttitudeExperiments, ErratumYawRollYawsAnother180Degrees) {
  const at::Experiment e = at::make_experiment("yaw-roll");
  ASSERT_EQ(e.path.size(), 3u);  // psi, theta, phi
  const auto& yaw = e.path[0].moves;
  ASSERT_EQ(yaw.size(), 2u);
  EXPECT_NEAR(yaw[0].to / kDeg, 180.0, 1e-12);
  EXPECT_NEAR((yaw[1].to - yaw[0].to) / kDeg, 180.0, 1e-12);
  EXPECT_TRUE(e.path[1].moves.empty());  // no pitch
  const auto& roll = e.path[2].moves;
  ASSERT_EQ(roll.size(), 2u);
  EXPECT_NEAR(roll[1].t0, 40.0, 1e-12);
  EXPECT_NEAR(roll[1].to, 0.0, 1e-12);
}

}  // namespace errata
