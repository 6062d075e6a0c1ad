// Tests of the quarter copter's controllers and closed loop (runtime/controllers.hpp,
// experiments/quarter.hpp; thesis 3.1.2 and 3.3), on the plant compiled in from generated/.
// The simulation functions are called directly.
#include "controllers.hpp"
#include "quarter.hpp"
#include "twist_tilt_quarter_exact_cad.hpp"

#include "heap_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace {

using namespace ttgen::runtime;
namespace sim = ttgen::experiments::quarter;
using ttgen::experiments::kDeg;
using ttgen::experiments::kRpm;
using sim::Vec3;
using ThesisModel = ttgen_generated::twist_tilt_quarter_thesis_ch3_ideal::Equations;
using ExactCad = ttgen_generated::twist_tilt_quarter_exact_cad::Equations;
using ExactCadPlant = sim::GeneratedPlant<ExactCad>;

// ---- Gains ----------------------------------------------------------------------------------

// Closed form of the double-integrator LQR: kp = sqrt(q1/r), kd = sqrt(q2/r + 2 kp).
TEST(Gains, SisoGainsAreTheDoubleIntegratorClosedForm) {
  const SisoWeights w;
  const AxisWeights axes[3] = {w.alpha, w.beta, w.gamma};
  const auto c = sim::thesis_siso_controller();
  for (int i = 0; i < 3; ++i) {
    const double kp = std::sqrt(axes[i].q_pos / axes[i].r), kd = std::sqrt(axes[i].q_vel / axes[i].r + 2.0 * kp);
    const Eigen::RowVector2d k = design_axis(axes[i]);
    EXPECT_NEAR(k(0), kp, 1e-9 * kp) << "axis " << i;
    EXPECT_NEAR(k(1), kd, 1e-9 * kd) << "axis " << i;
    EXPECT_NEAR(c.kd(i), kd, 1e-9 * kd) << "axis " << i;
    if (i < 2) {
      EXPECT_NEAR(c.kp(i), kp, 1e-9 * kp) << "axis " << i;
    }
  }
  EXPECT_EQ(c.kp(2), 0.0);  // 3.10: the propeller's position gain is dropped
  // The thesis's weights: alpha kp = 10, kd = sqrt(21); beta kp = 100, kd = sqrt(300).
  EXPECT_NEAR(c.kp(0), 10.0, 1e-9);
  EXPECT_NEAR(c.kd(0), std::sqrt(21.0), 1e-9);
  EXPECT_NEAR(c.kp(1), 100.0, 1e-7);
  EXPECT_NEAR(c.kd(1), std::sqrt(300.0), 1e-8);
}

// The 6-state error system and the weights are block-diagonal, so the MIMO design equals the
// three SISO designs.
TEST(Gains, MimoDesignEqualsTheSisoDesigns) {
  const PdGains<double> m = design_mimo_gains(), s = design_siso_gains();
  EXPECT_LT((m.Kp - s.Kp).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((m.Kd - s.Kd).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_EQ(m.Kp.col(2).cwiseAbs().maxCoeff(), 0.0);
}

// ---- The control laws -------------------------------------------------------------------------

// With plant = the controller's model, 3.65 makes the error obey e_ddot = -Kp e - Kd e_dot exactly
// (3.63-3.64): checked algebraically at random states and references.
TEST(ComputedTorque, LinearizesItsOwnModelExactly) {
  const auto c = sim::thesis_mimo_controller();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0, worst_mismatch = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 q(u(gen), u(gen), 10.0 * u(gen)), qd(2.0 * u(gen), 2.0 * u(gen), 300.0 + 50.0 * u(gen));
    JointReference<double> r;
    for (int i = 0; i < 3; ++i) {
      r.q[i] = q(i) + 0.3 * u(gen);
      r.qd[i] = qd(i) + 0.5 * u(gen);
      r.qdd[i] = 5.0 * u(gen);
    }
    ControlOutput<double> out{};
    c.compute(r, q.data(), qd.data(), out);
    const Vec3 tau(out.tau[0], out.tau[1], out.tau[2]);
    const Eigen::Map<const Vec3> q_d(r.q), qd_d(r.qd), qdd_d(r.qdd);
    const Vec3 e = q_d - q, ed = qd_d - qd;
    const Vec3 expected = -c.Kp() * e - c.Kd() * ed;  // e_ddot
    const Vec3 edd = qdd_d - EquationsOfMotion<ThesisModel>::forward_dynamics(q, qd, tau);
    worst = std::max(worst, (edd - expected).cwiseAbs().maxCoeff() / (1.0 + expected.cwiseAbs().maxCoeff()));
    // The same law on the exact CAD model does not linearize it (so this test can fail).
    const Vec3 edd_cad = qdd_d - EquationsOfMotion<ExactCad>::forward_dynamics(q, qd, tau);
    worst_mismatch = std::max(worst_mismatch, (edd_cad - expected).cwiseAbs().maxCoeff());
  }
  std::printf("  max relative error-dynamics residual %.2e (on the CAD plant: %.2e rad/s^2)\n", worst, worst_mismatch);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(worst_mismatch, 1.0);
}

// The SISO law linearizes the simplified models 3.1-3.3 the same way.
TEST(Siso, LinearizesTheSimplifiedModelsExactly) {
  const auto c = sim::thesis_siso_controller();
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Vec3 q(u(gen), u(gen), 0.0), qd(u(gen), u(gen), 300.0 + 50.0 * u(gen));
    JointReference<double> r;
    for (int i = 0; i < 3; ++i) r.q[i] = q(i) + 0.3 * u(gen), r.qd[i] = qd(i) + u(gen), r.qdd[i] = 5.0 * u(gen);
    ControlOutput<double> out{};
    c.compute(r, q.data(), qd.data(), out);
    const Vec3 qdd = sim::SimplifiedPlant{}.acceleration(q, qd, Vec3(out.tau[0], out.tau[1], out.tau[2]));
    for (int i = 0; i < 3; ++i) {
      const double expected = -c.kp(i) * (r.q[i] - q(i)) - c.kd(i) * (r.qd[i] - qd(i));
      EXPECT_NEAR(r.qdd[i] - qdd(i), expected, 1e-9 * (1.0 + std::abs(expected))) << "axis " << i;
    }
  }
}

// compute() is heap-free (fixed-size storage only) and works in float as in double.
TEST(ControlLaw, HeapFreeAndFloat) {
  const auto sd = sim::thesis_siso_controller();
  const auto md = sim::thesis_mimo_controller();
  const auto sf = sim::thesis_siso_controller<float>();
  const auto mf = sim::thesis_mimo_controller<float>();
  JointReference<double> rd;
  JointReference<float> rf;
  rd.q[0] = 0.3, rd.q[1] = -0.2, rd.qd[2] = 3000.0 * kRpm;
  for (int i = 0; i < 3; ++i) rf.q[i] = float(rd.q[i]), rf.qd[i] = float(rd.qd[i]);
  const double q[3] = {0.1, 0.2, 5.0}, qd[3] = {0.3, -0.4, 2800.0 * kRpm};
  const float qf[3] = {0.1f, 0.2f, 5.0f}, qdf[3] = {0.3f, -0.4f, float(2800.0 * kRpm)};
  ControlOutput<double> a{}, b{};
  ControlOutput<float> af{}, bf{};
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    sd.compute(rd, q, qd, a);
    md.compute(rd, q, qd, b);
    sf.compute(rf, qf, qdf, af);
    mf.compute(rf, qf, qdf, bf);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(af.tau[i], a.tau[i], 1e-4 * (1.0 + std::abs(a.tau[i]))) << "SISO float, motor " << i;
    EXPECT_NEAR(bf.tau[i], b.tau[i], 1e-4 * (1.0 + std::abs(b.tau[i]))) << "MIMO float, motor " << i;
  }
}

// ---- Closed loop ------------------------------------------------------------------------------

// Plant = controller model, no saturation, full reference, controller at the plant rate: the
// simulated tracking error follows the linear error dynamics e_ddot = -Kp e - Kd e_dot from an
// initial error. (The residual is the zero-order hold over one 0.1 ms step.) On the CAD plant the
// same run departs from it, which is what the test would see if the law were wrong.
TEST(ClosedLoop, MimoTrackingErrorObeysTheLinearErrorDynamics) {
  const auto c = sim::thesis_mimo_controller();
  sim::Experiment e = sim::square_experiment();
  e.duration = 8.0;  // covers the first twist and tilt moves
  e.q0 = Vec3(5.0 * kDeg, -5.0 * kDeg, 0.0);
  e.qd0 = Vec3(0.0, 0.0, 2400.0 * kRpm);
  sim::Options o;
  o.controller_hz = o.plant_hz;
  o.saturate = false;
  o.full_reference = true;

  auto max_departure = [&](const sim::Result& r) {
    // Linear prediction, integrated by RK4 at the same step from the same initial error.
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    A.topRightCorner<3, 3>().setIdentity();
    A.bottomLeftCorner<3, 3>() = -c.Kp();
    A.bottomRightCorner<3, 3>() = -c.Kd();
    const sim::Sample& s0 = r.log.front();
    Eigen::Matrix<double, 6, 1> x;
    for (int i = 0; i < 3; ++i) x(i) = s0.ref.q[i] - s0.q[i], x(3 + i) = s0.ref.qd[i] - s0.qd[i];
    const double h = 1.0 / o.plant_hz;
    double worst = 0.0;
    for (const sim::Sample& s : r.log) {
      // Compare alpha, beta and the propeller speed (gamma itself is not controlled).
      const double err[3] = {s.ref.q[0] - s.q[0], s.ref.q[1] - s.q[1], s.ref.qd[2] - s.qd[2]};
      const double lin[3] = {x(0), x(1), x(5)};
      const double scale[3] = {5.0 * kDeg, 5.0 * kDeg, 200.0 * kRpm};  // the initial errors
      for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(err[i] - lin[i]) / scale[i]);
      using V6 = Eigen::Matrix<double, 6, 1>;
      const V6 k1 = A * x, k2 = A * (x + 0.5 * h * k1), k3 = A * (x + 0.5 * h * k2), k4 = A * (x + h * k3);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return worst;
  };
  const double own = max_departure(sim::simulate<sim::GeneratedPlant<ThesisModel>>(c, e, o));
  const double cad = max_departure(sim::simulate<ExactCadPlant>(c, e, o));
  std::printf("  max departure from the linear error dynamics, relative to the initial error: own model %.2e, "
              "CAD plant %.2e\n",
              own, cad);
  EXPECT_LT(own, 2e-3);
  EXPECT_GT(cad, 2e-2);
}

struct SquareRuns {
  sim::Result siso, mimo;
};
const SquareRuns& square_runs() {
  static const SquareRuns r = [] {
    const sim::Experiment e = sim::square_experiment();
    return SquareRuns{sim::simulate<ExactCadPlant>(sim::thesis_siso_controller(), e),
                      sim::simulate<ExactCadPlant>(sim::thesis_mimo_controller(), e)};
  }();
  return r;
}

// The thesis (3.3): MIMO "almost completely eliminated" the deviation of beta during alpha
// motion; here it must be below one fifth of SISO's.
TEST(ClosedLoop, SquareMimoCutsTheBetaDeviationDuringAlphaMotionFivefold) {
  const auto& r = square_runs();
  ASSERT_TRUE(r.siso.metrics.max_beta_dev_during_alpha && r.mimo.metrics.max_beta_dev_during_alpha);
  const double siso = *r.siso.metrics.max_beta_dev_during_alpha, mimo = *r.mimo.metrics.max_beta_dev_during_alpha;
  std::printf("  max |beta - beta_d| while alpha moves: SISO %.3f deg, MIMO %.3f deg\n", siso / kDeg, mimo / kDeg);
  EXPECT_GT(siso, 2.0 * kDeg);  // the coupling is there to be removed
  EXPECT_LT(mimo, siso / 5.0);
  EXPECT_TRUE(r.siso.metrics.bounded());
}

TEST(ClosedLoop, SquareMimoStaysBoundedAndWithinTorqueLimits) {
  const auto& m = square_runs().mimo;
  const auto lim = torque_limits_of<sim::ThesisCh3Ideal>();
  EXPECT_TRUE(m.metrics.bounded());
  EXPECT_DOUBLE_EQ(m.simulated_s, sim::square_experiment().duration);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(m.metrics.peak_torque_cmd[i], lim.max[i]) << "motor " << i;
    EXPECT_EQ(m.metrics.saturated_s[i], 0.0) << "motor " << i;
  }
  // The tracking is good once the moves are over: back at (0, 0) within the static offset of the
  // unmodelled CoM offsets (below 1 deg).
  const sim::Sample& last = m.log.back();
  EXPECT_LT(std::abs(last.q[0]), 1.0 * kDeg);
  EXPECT_LT(std::abs(last.q[1]), 1.0 * kDeg);
}

// RK4 at 10 kHz is converged: 20 kHz changes the square run by far less than the effects measured.
TEST(ClosedLoop, IntegrationIsConverged) {
  const auto c = sim::thesis_mimo_controller();
  const sim::Experiment e = sim::square_experiment();
  sim::Options fine;
  fine.plant_hz = 20000.0;
  const sim::Result a = square_runs().mimo, b = sim::simulate<ExactCadPlant>(c, e, fine);
  ASSERT_EQ(a.log.size(), b.log.size());
  double dq = 0.0, dw = 0.0;
  for (size_t k = 0; k < a.log.size(); ++k) {
    dq = std::max({dq, std::abs(a.log[k].q[0] - b.log[k].q[0]), std::abs(a.log[k].q[1] - b.log[k].q[1])});
    dw = std::max(dw, std::abs(a.log[k].qd[2] - b.log[k].qd[2]));
  }
  std::printf("  10 kHz vs 20 kHz: max |d alpha|, |d beta| = %.2e rad, max |d gamma_dot| = %.2e rad/s\n", dq, dw);
  EXPECT_LT(dq, 1e-6);
  EXPECT_LT(dw, 1e-6);
}

// ---- Step responses (Figs. 3.4-3.6) -----------------------------------------------------------

// Steady state of a stepped angle under a PD law without integral action: the error is the
// unmodelled static torque over the position gain, e = (g + d of the plant - what the law
// compensates) / (I kp), at the mean final state (the CAD plant's Coriolis terms at rest are
// gamma_dot^2 terms of the propeller's CoM offset and average out over a revolution).
double static_offset(const sim::Result& r, int c, bool mimo, double inertia_kp) {
  const size_t tail = r.log.size() / 10;
  Vec3 q = Vec3::Zero(), qd = Vec3::Zero();
  for (size_t k = r.log.size() - tail; k < r.log.size(); ++k) {
    q.head<2>() += Eigen::Vector2d(r.log[k].q[0], r.log[k].q[1]) / double(tail);
    qd(2) += r.log[k].qd[2] / double(tail);
  }
  using Cad = EquationsOfMotion<ExactCad>;
  using Thesis = EquationsOfMotion<ThesisModel>;
  const double plant = Cad::gravity(q)(c) + Cad::drag(q, qd)(c);
  const double compensated = mimo ? Thesis::gravity(q)(c) + Thesis::drag(q, qd)(c) : 0.0;
  return (plant - compensated) / inertia_kp;
}

TEST(StepResponse, SettlesToTheSetPoint) {
  const auto siso = sim::thesis_siso_controller();
  const auto mimo = sim::thesis_mimo_controller();
  const auto simplified = simplified_model_of<sim::ThesisCh3Ideal>();
  for (const char* name : {"step-propeller", "step-tilt", "step-twist"}) {
    const sim::Experiment e = sim::make_experiment(name);
    const int c = e.step_coordinate;
    const double unit = c == 2 ? kRpm : kDeg;
    // The thesis's plant (3.1-3.3) with the SISO law: settles exactly.
    const sim::Result t = sim::simulate<sim::SimplifiedPlant>(siso, e);
    ASSERT_TRUE(t.metrics.step && t.metrics.bounded()) << name;
    EXPECT_LT(std::abs(t.metrics.step->final_error), 1e-3 * unit) << name << ", simplified plant";
    EXPECT_LT(t.metrics.step->settling_time_s, 0.8 * e.duration) << name;
    // The CAD plant: settles, to within the static offset of the unmodelled gravity torques.
    for (int k = 0; k < 2; ++k) {
      const sim::Result r = k == 0 ? sim::simulate<ExactCadPlant>(siso, e) : sim::simulate<ExactCadPlant>(mimo, e);
      const char* ctrl = k == 0 ? "SISO" : "MIMO";
      ASSERT_TRUE(r.metrics.step && r.metrics.bounded()) << name << " " << ctrl;
      const sim::StepMetrics& s = *r.metrics.step;
      std::printf("  %-14s %s: final error %.4f %s, rise %.3f s, overshoot %.1f%%, settling %.3f s\n", name, ctrl,
                  s.final_error / unit, c == 2 ? "rpm" : "deg", s.rise_time_s, 100.0 * s.overshoot, s.settling_time_s);
      EXPECT_LT(s.settling_time_s, 0.8 * e.duration) << name << " " << ctrl;
      if (c == 2) {
        EXPECT_LT(std::abs(s.final_error), 0.05 * kRpm) << name << " " << ctrl;  // drag compensated exactly
      } else {
        // I kp of the axis in the law: SISO's constant inertia, MIMO's M_ii(q) of the thesis model.
        double ikp = simplified.inertia[c] * siso.kp(c);
        if (k == 1) {
          double M[9];
          const double q[3] = {r.log.back().q[0], r.log.back().q[1], 0.0};
          ThesisModel::mass_matrix(q, static_cast<const double*>(nullptr), M);
          ikp = M[4 * c] * mimo.Kp()(c, c);
        }
        const double predicted = static_offset(r, c, k == 1, ikp);
        std::printf("  %-14s %s: static offset of the unmodelled gravity torque %.4f deg\n", name, ctrl, predicted / kDeg);
        EXPECT_NEAR(s.final_error, predicted, 0.05 * kDeg) << name << " " << ctrl;
        EXPECT_LT(std::abs(s.final_error), 1.5 * kDeg) << name << " " << ctrl;
      }
    }
  }
}

}  // namespace
