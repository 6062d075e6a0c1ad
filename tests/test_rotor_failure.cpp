// Flying on after a rotor failure: the allocation without the failed arm (allocation.hpp), the
// robust allocation likewise (robust_allocation.hpp), and the hierarchical controller told which
// arm failed (hierarchical_controller.hpp, set_arm_failed). The hexacopter's geometry is the model
// file's (models/hexa_twist_tilt.yaml; no hexacopter header is committed, so its controller is not
// built here); the controller is the free quad's on the committed thesis/ideal header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "attitude.hpp"
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

namespace {

namespace rt = ttgen::runtime;
namespace at = ttgen::experiments::attitude;

const std::string kSource = TTGEN_SOURCE_DIR;

at::Copter copter(const std::string& file) {
  return at::copter_from_model(ttgen::load_model(kSource + "/" + file, "full", "cad"));
}
const at::Copter& quad() {
  static const at::Copter c = copter("models/twist_tilt.yaml");
  return c;
}
const at::Copter& hexacopter() {
  static const at::Copter c = copter("models/hexa_twist_tilt.yaml");
  return c;
}

template <int N>
void arms_of(const at::Copter& c, rt::ArmGeometry<double> (&arms)[N]) {
  EXPECT_EQ(c.arms.size(), static_cast<size_t>(N));
  for (int i = 0; i < N; ++i) arms[i] = c.arms[static_cast<size_t>(i)];
}

// 2.26 written out again, independently of Allocation: the columns of arm i are
// [c_p E3; c_p [r_i]x - spin_i c_t E3].
Eigen::MatrixXd allocation_matrix(const at::Copter& c) {
  const int n = static_cast<int>(c.arms.size());
  Eigen::MatrixXd A(6, 3 * n);
  for (int i = 0; i < n; ++i) {
    const auto& g = c.arms[static_cast<size_t>(i)];
    const Eigen::Vector3d r(g.pivot[0], g.pivot[1], g.pivot[2]);
    Eigen::Matrix3d rx;
    rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    A.block<3, 3>(0, 3 * i) = c.c_p * Eigen::Matrix3d::Identity();
    A.block<3, 3>(3, 3 * i) = c.c_p * rx - g.spin * c.c_t * Eigen::Matrix3d::Identity();
  }
  return A;
}

// A wrench about hover: the weight along b3 give or take, lateral forces and torques of a manoeuvre.
Eigen::Matrix<double, 6, 1> random_wrench(std::mt19937& rng, double weight) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 6, 1> w;
  w << 3.0 * u(rng), 3.0 * u(rng), weight * (1.0 + 0.3 * u(rng)), u(rng), u(rng), 0.3 * u(rng);
  return w;
}

// ---- The allocation -----------------------------------------------------------------------------

// With arm k failed: A t = u to round-off, t_k = 0 exactly, and the other arms' t is the least-norm
// solution of the reduced A (Eigen's complete orthogonal decomposition, from 2.26 written out again).
template <int N>
void check_allocation_without_each_arm(const at::Copter& c, const char* name) {
  rt::ArmGeometry<double> arms[N];
  arms_of<N>(c, arms);
  const Eigen::MatrixXd A = allocation_matrix(c);
  const double weight = c.mass * c.g0;
  std::mt19937 rng(7);
  double worst_wrench = 0, worst_least_norm = 0;
  for (int k = 0; k < N; ++k) {
    rt::Allocation<double, N> a;
    ASSERT_TRUE(a.configure(arms, c.c_p, c.c_t, 1u << k)) << name << " without arm " << k;
    EXPECT_TRUE(a.failed(k));
    Eigen::MatrixXd reduced(6, 3 * (N - 1));
    for (int i = 0, col = 0; i < N; ++i)
      if (i != k) reduced.middleCols<3>(3 * col++) = A.middleCols<3>(3 * i);
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(reduced);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Matrix<double, 6, 1> u = random_wrench(rng, weight);
      double t[3 * N];
      a.thrust_vectors(u.data(), t);
      for (int j = 0; j < 3; ++j) EXPECT_EQ(t[3 * k + j], 0.0);
      const Eigen::Map<const Eigen::VectorXd> all(t, 3 * N);
      Eigen::VectorXd others(3 * (N - 1));
      for (int i = 0, col = 0; i < N; ++i)
        if (i != k) others.segment<3>(3 * col++) = all.segment<3>(3 * i);
      const Eigen::VectorXd least_norm = cod.solve(u);
      worst_wrench = std::max(worst_wrench, (A * all - u).norm() / u.norm());
      worst_least_norm = std::max(worst_least_norm, (others - least_norm).norm() / least_norm.norm());
    }
  }
  std::printf("%s without one arm: |A t - u| / |u| %.2e, |t - t_least_norm| / |t_least_norm| %.2e\n", name,
              worst_wrench, worst_least_norm);
  EXPECT_LT(worst_wrench, 7e-15);      // measured 4.7e-16 (hexacopter), 7.1e-16 (quad)
  EXPECT_LT(worst_least_norm, 2e-14);  // measured 1.0e-15 (hexacopter), 2.0e-15 (quad)
}

TEST(RotorFailure, HexacopterAllocationWithoutEachArmIsTheReducedLeastNorm) {
  check_allocation_without_each_arm<6>(hexacopter(), "hexacopter");
}
TEST(RotorFailure, QuadAllocationWithoutEachArmIsTheReducedLeastNorm) {
  check_allocation_without_each_arm<4>(quad(), "quad");
}

// Which arms the copters can lose and still make every wrench (rank 6). Forces at three pivots not
// on one line make any wrench (the drags' torques, c_t / c_p = 0.044 m against 0.41 m arms, do not
// undo that here): the hexacopter without any one or two arms and the quad without any one keep
// rank 6. Two arms make no thrust torque about the line through their pivots, only drag torques,
// -spin_i c_t / c_p times arm i's force along the line: for the quad's neighbours, spinning opposite
// ways, that is independent of their total force along it (rank 6); for its opposite arms, spinning
// the same way, it is -c_t / c_p times it (rank 5). configure() says so, and A^+ is then zero.
TEST(RotorFailure, RankWithoutArms) {
  rt::ArmGeometry<double> hexa[6], four[4];
  arms_of<6>(hexacopter(), hexa);
  arms_of<4>(quad(), four);
  rt::Allocation<double, 6> six;
  for (int k = 0; k < 6; ++k)
    for (int l = k; l < 6; ++l)
      EXPECT_TRUE(six.configure(hexa, hexacopter().c_p, hexacopter().c_t, (1u << k) | (1u << l)))
          << "hexacopter without arms " << k << ", " << l;
  rt::Allocation<double, 4> a;
  for (int k = 0; k < 4; ++k) {
    const int neighbour = (k + 1) % 4;
    EXPECT_TRUE(a.configure(four, quad().c_p, quad().c_t, 1u << k)) << "quad without arm " << k;
    EXPECT_TRUE(a.configure(four, quad().c_p, quad().c_t, (1u << k) | (1u << neighbour))) << k << ", " << neighbour;
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_FALSE(a.configure(four, quad().c_p, quad().c_t, (1u << k) | (1u << (k + 2)))) << k << ", " << k + 2;
    EXPECT_FALSE(a.ok());
    for (int c = 0; c < 12; ++c)
      for (int r = 0; r < 6; ++r) EXPECT_EQ(a.pinv(c, r), 0.0);
  }
  const Eigen::MatrixXd A = allocation_matrix(quad());
  Eigen::MatrixXd opposite(6, 6);
  opposite << A.middleCols<3>(0), A.middleCols<3>(6);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(opposite);
  std::printf("quad: rank %ld without the opposite arms 0 and 2 (Eigen's LU), 6 without any one arm\n",
              static_cast<long>(lu.rank()));
  EXPECT_EQ(lu.rank(), 5);
}

// ---- The robust allocation --------------------------------------------------------------------

// From hover with arm k failed (and tilted, to see that it stays so), calls of the robust
// allocation each from the last: the failed arm's set-points never move and it never has thrust,
// and the others converge on the wrench (the reduced least-norm thrusts are its fixed point).
TEST(RotorFailure, RobustAllocationMakesTheWrenchWithoutTheFailedArm) {
  const at::Copter& c = hexacopter();
  rt::ArmGeometry<double> arms[6];
  arms_of<6>(c, arms);
  const Eigen::MatrixXd A = allocation_matrix(c);
  const double weight = c.mass * c.g0, hover = std::sqrt(weight / (6.0 * c.c_p));
  rt::RobustAllocationParameters<double> p;
  p.w_scale = hover * hover;
  p.w_floor = 0.1 * p.w_scale;
  std::mt19937 rng(3);
  double worst_wrench = 0, worst_least_norm = 0;
  for (int k = 0; k < 6; ++k) {
    rt::Allocation<double, 6> a;
    ASSERT_TRUE(a.configure(arms, c.c_p, c.c_t, 1u << k));
    const Eigen::Matrix<double, 6, 1> u = random_wrench(rng, weight);
    rt::ArmSetpoint<double> from[6], to[6];
    for (int i = 0; i < 6; ++i) from[i] = {0.0, 0.0, arms[i].spin * hover};
    from[k] = {0.3, -0.2, arms[k].spin * hover};
    double t[18], t_star[18];
    for (int call = 0; call < 1000; ++call) {
      rt::robust_allocation(a, arms, u.data(), from, p, to, t);
      EXPECT_EQ(to[k].alpha, 0.3);
      EXPECT_EQ(to[k].beta, -0.2);
      EXPECT_EQ(to[k].gamma_dot, 0.0);
      for (int j = 0; j < 3; ++j) EXPECT_EQ(t[3 * k + j], 0.0);
      std::copy(to, to + 6, from);
    }
    a.thrust_vectors(u.data(), t_star);
    const Eigen::Map<const Eigen::VectorXd> tv(t, 18), least_norm(t_star, 18);
    worst_wrench = std::max(worst_wrench, (A * tv - u).norm() / u.norm());
    worst_least_norm = std::max(worst_least_norm, (tv - least_norm).norm() / least_norm.norm());
  }
  std::printf("robust allocation, hexacopter without one arm, 1000 calls: |A t - u| / |u| %.2e, "
              "|t - A^+ u| / |A^+ u| %.2e\n",
              worst_wrench, worst_least_norm);
  EXPECT_LT(worst_wrench, 2e-15);      // measured 2.1e-16
  EXPECT_LT(worst_least_norm, 4e-15);  // measured 3.8e-16
}

// ---- The controller ---------------------------------------------------------------------------

using Model = at::FullControlModel;  // the committed thesis/ideal header, 4 arms
constexpr int kN = Model::kSize, kArms = 4;
using Controller = at::Controller<Model, kArms>;
constexpr int arm(int i) { return 6 + 3 * i; }

// A state about hover (the propellers near their hover speed) and a reference near it.
struct RandomStates {
  std::mt19937 rng{17};
  std::uniform_real_distribution<double> u{-1.0, 1.0};
  template <class Reference>
  void next(const at::Copter& c, Reference& r, double* q, double* qd) {
    const double hover = std::sqrt(c.mass * c.g0 / (kArms * c.c_p));
    for (int k = 0; k < 6; ++k) {
      q[k] = (k < 3 ? 0.3 : 0.2) * u(rng);
      qd[k] = 0.2 * u(rng);
      r.q[k] = q[k] + 0.1 * u(rng);
      r.qd[k] = 0.1 * u(rng);
      r.qdd[k] = 0.1 * u(rng);
      r.qddd[k] = 0.1 * u(rng);
      r.qdddd[k] = 0.1 * u(rng);
    }
    for (int i = 0; i < kArms; ++i) {
      q[arm(i)] = 0.2 * u(rng);
      q[arm(i) + 1] = 0.2 * u(rng);
      q[arm(i) + 2] = 3.0 * u(rng);
      qd[arm(i)] = 0.2 * u(rng);
      qd[arm(i) + 1] = 0.2 * u(rng);
      qd[arm(i) + 2] = c.arms[static_cast<size_t>(i)].spin * (hover + 20.0 * u(rng));
    }
  }
};

Controller::Config config(rt::AttitudeReference ref, rt::ArmIk ik) {
  return at::controller_config<Model, kArms>(quad(), ref, 1000.0, ik);
}

// The wrench the set-points make, every arm's thrust vector gd_d^2 p3(alpha_d, beta_d) through the
// whole copter's A (the failed arm's gd_d is 0).
Eigen::Matrix<double, 6, 1> setpoints_wrench(const Controller::Output& out) {
  Eigen::VectorXd t(3 * kArms);
  for (int i = 0; i < kArms; ++i) {
    double p3[3];
    rt::arm_thrust_direction(quad().arms[static_cast<size_t>(i)], out.q_d[arm(i)], out.q_d[arm(i) + 1], p3);
    const double w = out.qd_d[arm(i) + 2] * out.qd_d[arm(i) + 2];
    for (int r = 0; r < 3; ++r) t[3 * i + r] = w * p3[r];
  }
  return allocation_matrix(quad()) * t;
}
double relative_error(const Eigen::Matrix<double, 6, 1>& x, const double* u) {
  const Eigen::Map<const Eigen::Matrix<double, 6, 1>> w(u);
  return (x - w).norm() / w.norm();
}

// The API: a failure is per arm, survives configure(), and an arm out of range changes nothing.
TEST(RotorFailure, SetArmFailedMarksOneArmAndSurvivesConfigure) {
  Controller c;
  const Controller::Config cfg = config(rt::AttitudeReference::Thesis, rt::ArmIk::Atan);
  ASSERT_TRUE(c.configure(cfg));
  EXPECT_TRUE(c.set_arm_failed(2, true));
  for (int i = 0; i < kArms; ++i) EXPECT_EQ(c.arm_failed(i), i == 2);
  ASSERT_TRUE(c.configure(cfg));
  EXPECT_TRUE(c.arm_failed(2));
  for (int r = 0; r < 6; ++r)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(c.allocation().A(r, 3 * 2 + j), 0.0);
  EXPECT_FALSE(c.set_arm_failed(4, true));
  EXPECT_FALSE(c.set_arm_failed(-1, true));
  EXPECT_FALSE(c.set_arm_failed(0, true));  // arms 0 and 2 are opposite: rank 5
  EXPECT_TRUE(c.set_arm_failed(0, false));
  EXPECT_TRUE(c.set_arm_failed(2, false));
  for (int i = 0; i < kArms; ++i) EXPECT_FALSE(c.arm_failed(i));
}

// With no arm failed the controller is the one without the failure logic, bit for bit: one that
// never heard of it and one whose arm failed and recovered before the first call, over 300 random
// states, with both allocations and references.
TEST(RotorFailure, NoFailureIsBitIdentical) {
  for (const rt::ArmIk ik : {rt::ArmIk::Atan, rt::ArmIk::Robust})
    for (const rt::AttitudeReference ref : {rt::AttitudeReference::Thesis, rt::AttitudeReference::Full}) {
      Controller plain, recovered;
      ASSERT_TRUE(plain.configure(config(ref, ik)));
      ASSERT_TRUE(recovered.configure(config(ref, ik)));
      ASSERT_TRUE(recovered.set_arm_failed(1, true));
      ASSERT_TRUE(recovered.set_arm_failed(1, false));
      RandomStates states;
      int differing = 0;
      for (int call = 0; call < 300; ++call) {
        Controller::BaseReference r;
        double q[kN], qd[kN];
        states.next(quad(), r, q, qd);
        Controller::Output a{}, b{};
        plain.compute(r, q, qd, a);
        recovered.compute(r, q, qd, b);
        differing += std::memcmp(&a, &b, sizeof a) != 0;
      }
      EXPECT_EQ(differing, 0);
    }
}

// 300 random states, arm k failing after 50 calls; from then on, at every call: its propeller's
// torque is 0 and its set-point speed 0, it has no thrust, and its twist and tilt set-points hold
// their last values with zero rates and accelerations. `check` sees each of those outputs.
template <class Check>
void fly_with_arm_failing(rt::AttitudeReference ref, rt::ArmIk ik, int k, Check check) {
  Controller c;
  ASSERT_TRUE(c.configure(config(ref, ik)));
  RandomStates states;
  Controller::Output out{};
  double held_alpha = 0, held_beta = 0;
  for (int call = 0; call < 300; ++call) {
    if (call == 50) {
      ASSERT_TRUE(c.set_arm_failed(k, true));
      held_alpha = out.q_d[arm(k)];
      held_beta = out.q_d[arm(k) + 1];
    }
    Controller::BaseReference r;
    double q[kN], qd[kN];
    states.next(quad(), r, q, qd);
    c.compute(r, q, qd, out);
    if (call < 50) continue;
    EXPECT_EQ(out.tau[arm(k) + 2], 0.0);
    EXPECT_EQ(out.qd_d[arm(k) + 2], 0.0);
    EXPECT_EQ(out.qdd_d[arm(k) + 2], 0.0);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(out.thrust[3 * k + j], 0.0);
    EXPECT_EQ(out.q_d[arm(k)], held_alpha);
    EXPECT_EQ(out.q_d[arm(k) + 1], held_beta);
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(out.qd_d[arm(k) + j], 0.0);
      EXPECT_EQ(out.qdd_d[arm(k) + j], 0.0);
    }
    Eigen::Matrix<double, 6, 1> from_thrust;
    c.allocation().wrench(out.thrust, from_thrust.data());
    check(out, from_thrust);
  }
}

// With the thesis's allocation the others' thrusts and set-points (through the whole copter's A)
// make the demanded wrench, and the failed arm's twist and tilt servos hold it (nonzero torques).
TEST(RotorFailure, ControllerFliesOnWithoutTheFailedArm) {
  double worst_thrust = 0, worst_setpoints = 0;
  for (const rt::AttitudeReference ref : {rt::AttitudeReference::Thesis, rt::AttitudeReference::Full})
    for (int k = 0; k < kArms; ++k) {
      double servo_torque = 0;
      fly_with_arm_failing(ref, rt::ArmIk::Atan, k, [&](const Controller::Output& out, const auto& from_thrust) {
        worst_thrust = std::max(worst_thrust, relative_error(from_thrust, out.wrench));
        worst_setpoints = std::max(worst_setpoints, relative_error(setpoints_wrench(out), out.wrench));
        for (int j = 0; j < 2; ++j) {
          EXPECT_TRUE(std::isfinite(out.tau[arm(k) + j]));
          servo_torque = std::max(servo_torque, std::abs(out.tau[arm(k) + j]));
        }
      });
      EXPECT_GT(servo_torque, 0.0);
    }
  std::printf("controller without one arm: |A t - u| / |u| %.2e from Output::thrust, %.2e from the set-points\n",
              worst_thrust, worst_setpoints);
  EXPECT_LT(worst_thrust, 1.5e-14);   // measured 1.3e-15
  EXPECT_LT(worst_setpoints, 8e-14);  // measured 7.9e-15
}

// With the robust allocation Output::thrust is what the set-points make. That they meet the wrench
// is the robust allocation's convergence over calls, tested above on the hexacopter; the quad
// without an arm is a poor case for it (it hovers with the opposite arm's thrust 78 deg off b3; at
// one fixed state that arm's twist cycles by max_step, 3% off the wrench).
TEST(RotorFailure, ControllerWithRobustAllocationWithoutTheFailedArm) {
  double worst = 0;
  for (int k = 0; k < kArms; ++k)
    fly_with_arm_failing(rt::AttitudeReference::Thesis, rt::ArmIk::Robust, k,
                         [&](const Controller::Output& out, const auto& from_thrust) {
                           worst = std::max(worst, relative_error(setpoints_wrench(out), from_thrust.data()));
                         });
  std::printf("controller, robust allocation, without one arm: |A t(set-points) - A t| / |A t| %.2e\n", worst);
  EXPECT_LT(worst, 4e-15);  // measured 3.9e-16
}

// The controller's model counts no thrust or drag of the failed propeller although it still turns:
// its f and d are evaluated with that speed 0 and every other as measured (C qd, M and g see the
// measured speeds).
struct PropulsionSpy {
  static constexpr int kSize = Model::kSize;
  static constexpr bool kRuntimeParams = false;
  double* thrust_qd;  // the qd the last thrust() and drag() were given
  double* drag_qd;
  void mass_matrix(const double* q, const double* qd, double* out) const { Model::mass_matrix(q, qd, out); }
  void coriolis_times_qd(const double* q, const double* qd, double* out) const { Model::coriolis_times_qd(q, qd, out); }
  void gravity(const double* q, const double* qd, double* out) const { Model::gravity(q, qd, out); }
  void thrust(const double* q, const double* qd, double* out) const {
    std::copy(qd, qd + kSize, thrust_qd);
    Model::thrust(q, qd, out);
  }
  void drag(const double* q, const double* qd, double* out) const {
    std::copy(qd, qd + kSize, drag_qd);
    Model::drag(q, qd, out);
  }
};

TEST(RotorFailure, ModelThrustAndDragWithoutTheFailedPropeller) {
  using SpyController = at::Controller<PropulsionSpy, kArms>;
  double thrust_qd[kN], drag_qd[kN];
  SpyController c(PropulsionSpy{thrust_qd, drag_qd});
  ASSERT_TRUE(c.configure(at::controller_config<PropulsionSpy, kArms>(quad(), rt::AttitudeReference::Thesis)));
  RandomStates states;
  SpyController::BaseReference r;
  double q[kN], qd[kN];
  states.next(quad(), r, q, qd);
  SpyController::Output out{};
  c.compute(r, q, qd, out);
  for (int k = 0; k < kN; ++k) {
    EXPECT_EQ(thrust_qd[k], qd[k]);
    EXPECT_EQ(drag_qd[k], qd[k]);
  }
  ASSERT_TRUE(c.set_arm_failed(3, true));
  c.compute(r, q, qd, out);
  for (int k = 0; k < kN; ++k) {
    const double expected = k == arm(3) + 2 ? 0.0 : qd[k];
    EXPECT_EQ(thrust_qd[k], expected) << k;
    EXPECT_EQ(drag_qd[k], expected) << k;
  }
}

}  // namespace
