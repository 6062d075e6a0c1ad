// The free copter's 6-DOF flight (thesis 5.3): the LQI gains (position_gains.hpp), the hierarchical
// controller with the base free (hierarchical_controller.hpp), and its closed loop on the exact/cad
// and MuJoCo plants (attitude.hpp) against the targets.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "attitude.hpp"
#pragma GCC diagnostic pop
#include "mujoco_model.hpp"

#include "heap_counter.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>

namespace {

namespace rt = ttgen::runtime;
namespace at = ttgen::experiments::attitude;
using ttgen::experiments::kDeg;
constexpr int kN = at::kNFull;

const std::string kSource = TTGEN_SOURCE_DIR;

// Closed-loop limits on the shortened experiments (27.5 s: the first two moves), the
// targets: on the spot 2 cm / 1 deg and the level square 2 cm / 0.5 cm / 0.3 deg with `full` (on
// the thesis-ch3/cad model), the square 1 cm (z) / 0.6 deg with `thesis` (thesis/ideal, like for
// like with Figs. 5.9-5.11). Measured (Release) in the comments of the tests.
constexpr double kPositionLimit = 0.02, kZLimit = 0.005, kSquareAttitudeLimitDeg = 0.3;
constexpr double kOnPointAttitudeLimitDeg = 1.0;
constexpr double kThesisZLimit = 0.01, kThesisAttitudeLimitDeg = 0.6;
// On the spot the arms also follow their set-points within 1 deg (measured 0.53 deg), which is what
// the negative control breaks first (2.3 deg).
constexpr double kOnPointArmLimitDeg = 1.0;
constexpr double kMujocoLimit = 1e-14;  // rad or m; measured 1.3e-15

ttgen::Model model() { return ttgen::load_model(kSource + "/models/twist_tilt.yaml", "full", "cad"); }
at::Copter copter() { return at::copter_from_model(model()); }

double scenario_s(const std::string& name) {
  return ttgen::test::short_closed_loops() ? 4.0 : at::make_experiment(name, true, true).duration;
}

template <class Gen>
at::ResultN<kN> run(const std::string& experiment, rt::AttitudeReference ref, bool mujoco, double seconds,
                    const std::function<void(typename at::Controller<Gen>::Config&)>& tweak = {},
                    const rt::HierarchicalAblation& ablation = {}) {
  at::Experiment e = at::make_experiment(experiment, true, true);
  e.duration = seconds;
  const at::Copter c = copter();
  at::Controller<Gen> ctrl;
  auto cfg = at::controller_config<Gen>(c, ref);
  if (tweak) tweak(cfg);
  EXPECT_TRUE(ctrl.configure(cfg));
  ctrl.set_ablation(ablation);
  at::Options o;
  o.reference = ref;
  if (mujoco) return at::simulate(at::MujocoPlant(model(), 1.0 / o.plant_hz), ctrl, e, c, o);
  return at::simulate(at::FullExactPlant{}, ctrl, e, c, o);
}
using FullModel = at::FullThesisCh3CadModel;
using ThesisModel = at::FullControlModel;

void print(const char* what, const at::ResultN<kN>& r) {
  std::printf("%s: %.3f s simulated, bounded %s, max position error %.5f m, z %.5f m, attitude %.4f deg, arm %.4f deg\n",
              what, r.simulated_s, r.metrics.bounded() ? "yes" : "no", r.metrics.max_position_error,
              r.metrics.max_z_error, r.metrics.max_attitude_error / kDeg, r.metrics.max_arm_error / kDeg);
}

struct Limits {
  double position = 1e9, z = 1e9, attitude_deg = 1e9, arm_deg = 1e9;
};
bool tracks(const at::ResultN<kN>& r, double seconds, const Limits& l) {
  return r.metrics.bounded() && r.simulated_s == seconds && r.metrics.max_position_error < l.position &&
         r.metrics.max_z_error < l.z && r.metrics.max_attitude_error < l.attitude_deg * kDeg &&
         r.metrics.max_arm_error < l.arm_deg * kDeg;
}
void expect_tracks(const at::ResultN<kN>& r, double seconds, const Limits& l) {
  EXPECT_TRUE(r.metrics.bounded());
  EXPECT_DOUBLE_EQ(r.simulated_s, seconds);
  EXPECT_LT(r.metrics.max_position_error, l.position);
  EXPECT_LT(r.metrics.max_z_error, l.z);
  EXPECT_LT(r.metrics.max_attitude_error, l.attitude_deg * kDeg);
  EXPECT_LT(r.metrics.max_arm_error, l.arm_deg * kDeg);
}

// ---- The LQI gains ----------------------------------------------------------------------------

// 5.22 per axis with 5.3's weights: the closed loop is stable, and the integral gain is
// sqrt(Q_i / R) (the LQR of an integrator chain's last state), sqrt(5 / 0.1).
TEST(PositionGains, StableAndIntegralGainAnalytic) {
  const double m = copter().mass;
  const rt::PositionGains g = rt::design_position_gains(m);
  EXPECT_NEAR(g.K3, std::sqrt(50.0), 1e-9);
  EXPECT_GT(g.K1, 0.0);
  EXPECT_GT(g.K2, 0.0);
  // m e''' + K2 e'' + K1 e' + K3 e = 0 for e = the integrated error: Routh for a cubic.
  EXPECT_GT(g.K2 * g.K1, m * g.K3);
  // A dearer force (R doubled) must lower every gain: a softer loop.
  rt::PositionWeights w;
  w.R = 0.2;
  const rt::PositionGains soft = rt::design_position_gains(m, w);
  EXPECT_LT(soft.K1, g.K1);
  EXPECT_LT(soft.K2, g.K2);
  EXPECT_LT(soft.K3, g.K3);
}

// ---- The controller with the base free --------------------------------------------------------

// At hover the inertial force is the weight, vertical, and the mapper gets it in B; compute() does
// not allocate, with either allocation.
TEST(FlightController, HoverIsTheWeightAndHeapFree) {
  const at::Copter c = copter();
  for (const rt::ArmIk ik : {rt::ArmIk::Atan, rt::ArmIk::Robust}) {
    at::Controller<ThesisModel> ctrl;
    ASSERT_TRUE(ctrl.configure(at::controller_config<ThesisModel>(c, rt::AttitudeReference::Full, 1000.0, ik)));
    at::VecN<kN> q, qd;
    at::initial_state<kN>(c, q, qd);
    at::Controller<ThesisModel>::BaseReference r;
    at::Controller<ThesisModel>::Output out{};
    const long before = g_allocations.load();
    for (int k = 0; k < 10; ++k) ctrl.compute(r, q.data(), qd.data(), out);
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_NEAR(out.tau[0], 0.0, 1e-12);
    EXPECT_NEAR(out.tau[1], 0.0, 1e-12);
    EXPECT_NEAR(out.tau[2], c.mass * c.g0, 1e-12);
    EXPECT_NEAR(out.wrench[2], c.mass * c.g0, 1e-12);
    double lift = 0;  // the thrusts the set-points make carry the weight
    for (int i = 0; i < at::kArms; ++i) lift += c.c_p * out.thrust[3 * i + 2];
    std::printf("hover, %s allocation: lift - weight %.2e N\n", ik == rt::ArmIk::Robust ? "robust" : "thesis",
                lift - c.mass * c.g0);
    EXPECT_NEAR(lift, c.mass * c.g0, 4e-14);  // measured 3.6e-15 N
  }
}

// The mapper's force is R_NB^T Xi with the model's own R_NB: at a tilted, yawed attitude and away
// from the reference, MuJoCo's base orientation (xmat) takes the wrench's force back to Xi.
TEST(FlightController, MapperForceIsXiInTheBaseFrame) {
  const at::Copter c = copter();
  at::Controller<ThesisModel> ctrl;
  ASSERT_TRUE(ctrl.configure(at::controller_config<ThesisModel>(c, rt::AttitudeReference::Thesis)));
  at::VecN<kN> q, qd;
  at::initial_state<kN>(c, q, qd);
  q(0) = 0.3, q(1) = -0.2, q(2) = 0.1, q(3) = 0.7, q(4) = 0.2, q(5) = -0.3;
  qd(0) = 0.1, qd(1) = 0.2, qd(2) = -0.1;
  at::Controller<ThesisModel>::BaseReference r;
  at::Controller<ThesisModel>::Output out{};
  ctrl.compute(r, q.data(), qd.data(), out);
  EXPECT_GT(std::abs(out.tau[0]), 1.0);  // a horizontal Xi, so that R_NB's yaw matters
  ttgen::experiments::MujocoModel mj(model());
  for (int i = 0; i < kN; ++i) mj.d->qpos[i] = q(i);
  mj_kinematics(mj.m, mj.d);
  const double* R = mj.d->xmat + 9 * 1;  // the base, MuJoCo's first body
  for (int row = 0; row < 3; ++row) {
    double xi = 0;
    for (int k = 0; k < 3; ++k) xi += R[3 * row + k] * out.wrench[k];
    EXPECT_NEAR(xi, out.tau[row], 1e-12) << row;
  }
}

// ---- The Monte Carlo plant --------------------------------------------------------------------

// With every factor 1 the run-time-parameter plant is the baked exact/cad one (so the names map to
// the header's fields), and a scaled parameter reaches the equations: m_B times 1.2 adds 0.2 m_B to
// M's x-x entry (the base's translation carries every mass).
TEST(ScaledPlant, NominalIsTheBakedModelAndScalingReachesIt) {
  const at::ScaledFullCadModel scaled;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double q[kN], qd[kN], M[kN * kN], M2[kN * kN], n[kN], n2[kN], tmp[kN];
  for (int k = 0; k < kN; ++k) q[k] = u(rng), qd[k] = (at::Layout<kN>::arm_angle(k) || k < 6 ? 1.0 : 300.0) * u(rng);
  const auto bias = [&](const auto& model, double* out) {
    model.coriolis_times_qd(q, qd, out);
    model.thrust(q, qd, tmp);
    for (int k = 0; k < kN; ++k) out[k] += tmp[k];
    model.drag(q, qd, tmp);
    for (int k = 0; k < kN; ++k) out[k] += tmp[k];
    model.gravity(q, qd, tmp);
    for (int k = 0; k < kN; ++k) out[k] += tmp[k];
  };
  scaled.mass_matrix(q, qd, M);
  at::FullExactCadModel::mass_matrix(q, qd, M2);
  bias(scaled, n);
  bias(at::FullExactCadModel{}, n2);
  for (int k = 0; k < kN * kN; ++k) EXPECT_NEAR(M[k], M2[k], 1e-12) << k;
  for (int k = 0; k < kN; ++k) EXPECT_NEAR(n[k], n2[k], 1e-9 * (1.0 + std::abs(n2[k]))) << k;
  const auto& names = at::ScaledFullCadModel::parameter_names();
  const size_t m_B = static_cast<size_t>(std::find(names.begin(), names.end(), "m_B") - names.begin());
  ASSERT_LT(m_B, names.size());
  at::ScaledFullCadModel heavier;
  heavier.values[m_B] *= 1.2;
  heavier.mass_matrix(q, qd, M2);
  EXPECT_NEAR(M2[0] - M[0], 0.2 * scaled.values[m_B], 1e-12);
}

// ---- Closed loop ------------------------------------------------------------------------------

// Measured: 0.387 cm, z 0.002 cm, 0.265 deg.
TEST(FlightClosedLoop, FullReferenceFliesTheLevelSquare) {
  const double T = scenario_s("level-square");
  const at::ResultN<kN> r = run<FullModel>("level-square", rt::AttitudeReference::Full, false, T);
  print("level-square, full, exact/cad", r);
  expect_tracks(r, T, {kPositionLimit, kZLimit, kSquareAttitudeLimitDeg});
}

// Measured: z 0.022 cm, 0.321 deg (position 5.9 cm: no feedforward of p''_d).
TEST(FlightClosedLoop, ThesisReferenceFliesTheLevelSquare) {
  const double T = scenario_s("level-square");
  const at::ResultN<kN> r = run<ThesisModel>("level-square", rt::AttitudeReference::Thesis, false, T);
  print("level-square, thesis, exact/cad", r);
  expect_tracks(r, T, {1e9, kThesisZLimit, kThesisAttitudeLimitDeg});
}

// Measured: 0.24 cm, 0.473 deg, arms 0.53 deg.
TEST(FlightClosedLoop, FullReferenceHoldsPositionThroughYawAndPitch) {
  const double T = scenario_s("yaw-pitch");
  const at::ResultN<kN> r = run<FullModel>("yaw-pitch", rt::AttitudeReference::Full, false, T);
  print("yaw-pitch, full, exact/cad", r);
  expect_tracks(r, T, {kPositionLimit, 1e9, kOnPointAttitudeLimitDeg, kOnPointArmLimitDeg});
}

// Negative control: Xi's feedback derivatives on the set-points' path (the loop through the arms'
// lag of docs/CONTROL.md) must break what the test above asserts (measured: arms 2.27 deg by 27.5 s).
TEST(FlightClosedLoop, NegativeControlPositionFeedbackRatesFails) {
  if (ttgen::test::short_closed_loops()) GTEST_SKIP() << "the divergence comes in the pitch move, after the shortened-further scenario";
  const double T = scenario_s("yaw-pitch");
  const at::ResultN<kN> r = run<FullModel>("yaw-pitch", rt::AttitudeReference::Full, false, T,
                                           {}, [] {
                                        rt::HierarchicalAblation a;
                                        a.position_feedback_rates = true;
                                        return a;
                                      }());
  print("yaw-pitch, full, with Xi's feedback rates (negative control)", r);
  EXPECT_FALSE(tracks(r, T, {kPositionLimit, 1e9, kOnPointAttitudeLimitDeg, kOnPointArmLimitDeg}));
}

// ---- Monte Carlo -------------------------------------------------------------------------------

// One Monte Carlo run as `ttgen simulate --monte-carlo 1 --perturb 0.2 --seed S` makes it: the
// exact/cad plant with seed S's scaled parameters, the 10 s hover, then the shortened level square
// with `full` on the thesis-ch3/cad model.
at::ResultN<kN> monte_carlo_run(unsigned seed, double seconds,
                                const std::function<void(at::Controller<FullModel>::Config&)>& tweak = {}) {
  at::Experiment e = at::make_experiment("level-square", true, true);
  e.duration = seconds;
  const at::Copter c = copter();
  at::Controller<FullModel> ctrl;
  auto cfg = at::controller_config<FullModel>(c, rt::AttitudeReference::Full);
  if (tweak) tweak(cfg);
  EXPECT_TRUE(ctrl.configure(cfg));
  at::ScaledFullPlant plant;
  at::perturb_plant(plant, seed, 0.2);
  at::Options o;
  o.reference = rt::AttitudeReference::Full;
  o.noise_seed = seed;
  o.settle_s = at::kMonteCarloSettleS;
  return at::simulate(plant, ctrl, e, c, o);
}

// Seed 14 of the Monte Carlo (+-20 %) combines a heavier twist (I_A_xx 1.19), a stronger propeller
// (c_p 1.17) and a shorter shaft (l_S 0.86): the base's 0.8 Hz pitch and roll against the arms'
// twists, which the critically damped twist of `full` carries (measured: bounded, 1.02 cm, 0.359 deg, arms 1.49 deg
// in the first two edges). With ch. 3's twist damping (zeta 0.72) it grows until the arms leave the
// envelope at 11.7 s of the square (the negative control).
TEST(FlightMonteCarlo, Seed14IsBoundedWithTheCriticallyDampedTwist) {
  if (ttgen::test::short_closed_loops()) GTEST_SKIP() << "the divergence comes at 11.7 s, after the shortened-further scenario";
  const double T = scenario_s("level-square");
  const at::ResultN<kN> r = monte_carlo_run(14, T);
  print("level-square, full, Monte Carlo seed 14", r);
  expect_tracks(r, T, {0.05});
  const at::ResultN<kN> thesis_damping = monte_carlo_run(14, T, [](auto& cfg) {
    const rt::AttitudeGains g = rt::design_attitude_gains(at::kArms);  // ch. 3's arm weights
    for (int i = 0; i < at::kArms; ++i) cfg.kd[6 + 3 * i] = g.Kd(3 + 3 * i, 3 + 3 * i);
  });
  print("level-square, full, Monte Carlo seed 14, ch. 3's twist damping (negative control)", thesis_damping);
  EXPECT_FALSE(tracks(thesis_damping, T, {0.05}));
}

// Through 90 deg of roll (roll-90, 26 s): arms 2 and 4 (twist axes along y) tilt to 90 deg, where
// the twist no longer moves the thrust. The robust allocation stays bounded (measured 0.85 cm,
// 1.94 deg, arms 4.53 deg); A^+ and atan2 do not (the arms leave the envelope at 8.3 s), nor does
// the robust allocation with ch. 3's tilt gains (12.3 s: a 1.7 Hz oscillation of those tilts, which
// carry the roll there), the negative control of the stiffer tilts under `full`.
TEST(FlightClosedLoop, RobustAllocationFliesThroughNinetyDegreesOfRoll) {
  if (ttgen::test::short_closed_loops()) GTEST_SKIP() << "the singularity comes at 8-12 s";
  const double T = at::make_experiment("roll-90", false, true).duration;
  const auto robust = [](auto& cfg) { cfg.ik_method = rt::ArmIk::Robust; };
  const at::ResultN<kN> r = run<FullModel>("roll-90", rt::AttitudeReference::Full, false, T, robust);
  print("roll-90, full, robust allocation", r);
  expect_tracks(r, T, {0.015, 0.005, 2.5, 6.0});
  const at::ResultN<kN> thesis = run<FullModel>("roll-90", rt::AttitudeReference::Full, false, T);
  print("roll-90, full, A+ and atan2", thesis);
  EXPECT_FALSE(thesis.metrics.bounded());
  const at::ResultN<kN> soft = run<FullModel>("roll-90", rt::AttitudeReference::Full, false, T, [&](auto& cfg) {
    robust(cfg);
    const rt::AttitudeGains g = rt::design_attitude_gains(at::kArms);  // ch. 3's arm weights
    for (int i = 0; i < at::kArms; ++i) {
      cfg.kp[7 + 3 * i] = g.Kp(4 + 3 * i, 4 + 3 * i);
      cfg.kd[7 + 3 * i] = g.Kd(4 + 3 * i, 4 + 3 * i);
    }
  });
  print("roll-90, full, robust allocation, ch. 3's tilt gains (negative control)", soft);
  EXPECT_FALSE(soft.metrics.bounded());
}

// MuJoCo stepping the MJCF of the same model closes the same loop: over the hover and the start of
// the first edge the states agree.
TEST(FlightClosedLoop, MujocoPlantMatchesTheExactCadPlant) {
  const double T = 3.0;
  const at::ResultN<kN> a = run<FullModel>("level-square", rt::AttitudeReference::Full, false, T);
  const at::ResultN<kN> b = run<FullModel>("level-square", rt::AttitudeReference::Full, true, T);
  ASSERT_EQ(a.log.size(), b.log.size());
  double worst = 0;
  for (size_t k = 0; k < a.log.size(); ++k)
    for (int i = 0; i < kN; ++i)
      if (at::Layout<kN>::arm_angle(i) || i < at::Layout<kN>::kBase)
        worst = std::max(worst, std::abs(a.log[k].q[i] - b.log[k].q[i]));
  std::printf("MuJoCo vs exact/cad, %g s: max coordinate difference %.3g (rad or m)\n", T, worst);
  EXPECT_LT(worst, kMujocoLimit);
}

}  // namespace

// ---- Equations compiled at run time ---------------------------------------------------------

namespace run_time {

using ttgen::experiments::CompiledEquations;
using ttgen::experiments::EquationsRequest;

// The exact/cad equations compiled from the model file when the test runs (the cache of the build
// tree) are the committed header's: the same code through the same compiler and flags, so equal to
// the last bit. With run-time parameters at the set's values they agree to rounding (the baked
// header's constants are folded), and a changed value reaches them.
TEST(RunTimeEquations, AreTheCommittedHeaders) {
  const ttgen::Model m = model();
  const auto eqs = ttgen::experiments::load_compiled_equations({{&m, "exact", false}, {&m, "exact", true}});
  ASSERT_EQ(eqs.size(), 2u);
  const CompiledEquations& baked = *eqs[0];
  const CompiledEquations& scaled = *eqs[1];
  EXPECT_EQ(baked.size, kN);
  EXPECT_TRUE(baked.parameter_names.empty());
  EXPECT_EQ(scaled.parameter_names, m.free_parameters());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    double q[kN], qd[kN], M[kN * kN], M2[kN * kN], M3[kN * kN], c[kN], c2[kN], g[kN], g2[kN];
    for (int k = 0; k < kN; ++k) q[k] = u(rng), qd[k] = (at::Layout<kN>::arm_angle(k) || k < 6 ? 1.0 : 300.0) * u(rng);
    baked.mass_matrix(nullptr, q, qd, M);
    at::FullExactCadModel::mass_matrix(q, qd, M2);
    for (int k = 0; k < kN * kN; ++k) ASSERT_EQ(M[k], M2[k]) << k;
    baked.coriolis_times_qd(nullptr, q, qd, c);
    at::FullExactCadModel::coriolis_times_qd(q, qd, c2);
    baked.thrust(nullptr, q, qd, g);
    at::FullExactCadModel::thrust(q, qd, g2);
    for (int k = 0; k < kN; ++k) {
      ASSERT_EQ(c[k], c2[k]) << k;
      ASSERT_EQ(g[k], g2[k]) << k;
    }
    scaled.mass_matrix(scaled.parameter_values.data(), q, qd, M3);
    for (int k = 0; k < kN * kN; ++k) EXPECT_NEAR(M3[k], M[k], 1e-13 * (1.0 + std::abs(M[k]))) << k;
  }
  // m_B times 1.2 adds 0.2 m_B to M's x-x entry.
  std::vector<double> values = scaled.parameter_values;
  const size_t m_B = static_cast<size_t>(std::find(scaled.parameter_names.begin(), scaled.parameter_names.end(), "m_B") -
                                         scaled.parameter_names.begin());
  ASSERT_LT(m_B, values.size());
  double q[kN] = {}, qd[kN] = {}, M[kN * kN], M2[kN * kN];
  scaled.mass_matrix(values.data(), q, qd, M);
  values[m_B] *= 1.2;
  scaled.mass_matrix(values.data(), q, qd, M2);
  EXPECT_NEAR(M2[0] - M[0], 0.2 * scaled.parameter_values[m_B], 1e-15);
}

// A second load finds the entries in the cache; an edited copy of the file is another entry.
TEST(RunTimeEquations, CachedByTheFilesContent) {
  const ttgen::Model m = model();
  const auto first = ttgen::experiments::load_compiled_equations({{&m, "exact", false}});
  const auto again = ttgen::experiments::load_compiled_equations({{&m, "exact", false}});
  EXPECT_FALSE(again[0]->compiled_now);
  EXPECT_EQ(again[0]->library, first[0]->library);
  std::ifstream in(kSource + "/models/twist_tilt.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at_mass = text.find("m_P: 0.049");
  ASSERT_NE(at_mass, std::string::npos);
  text.replace(at_mass, 10, "m_P: 0.0735");
  const ttgen::Model heavier = ttgen::load_model_text(text, "heavier.yaml", "full", "cad");
  const auto edited = ttgen::experiments::load_compiled_equations({{&heavier, "exact", false}});
  EXPECT_NE(edited[0]->library, first[0]->library);
  double q[kN] = {}, qd[kN] = {}, M[kN * kN], M2[kN * kN];
  first[0]->mass_matrix(nullptr, q, qd, M);
  edited[0]->mass_matrix(nullptr, q, qd, M2);
  EXPECT_NEAR(M2[0] - M[0], 4 * 0.0245, 1e-12);  // four propellers, 0.0245 kg heavier each
}

// The closed loop on the run-time compiled plant and controller's model is the one on the
// committed headers, sample for sample.
TEST(RunTimeEquations, FlyAsTheCommittedHeaders) {
  const ttgen::Model m = model();
  const auto eqs = ttgen::experiments::load_compiled_equations({{&m, "thesis-ch3", false}, {&m, "exact", false}});
  at::LoadedModel<kN> control, exact;
  control.eq = eqs[0];
  exact.eq = eqs[1];
  at::Experiment e = at::make_experiment("level-square", true, true);
  e.duration = ttgen::test::short_closed_loops() ? 2.0 : 8.0;
  const at::Copter c = copter();
  at::Options o;
  o.reference = rt::AttitudeReference::Full;
  at::Controller<at::LoadedModel<kN>> loaded_controller(control);
  ASSERT_TRUE(loaded_controller.configure(at::controller_config<at::LoadedModel<kN>>(c, o.reference)));
  at::RigidPlant<at::LoadedModel<kN>> plant{exact};
  const at::ResultN<kN> a = at::simulate(plant, loaded_controller, e, c, o);
  const at::ResultN<kN> b = run<FullModel>("level-square", o.reference, false, e.duration);
  ASSERT_EQ(a.log.size(), b.log.size());
  for (size_t k = 0; k < a.log.size(); k += 97)
    for (int i = 0; i < kN; ++i) ASSERT_EQ(a.log[k].q[i], b.log[k].q[i]) << "sample " << k << ", coordinate " << i;
  EXPECT_EQ(a.metrics.max_position_error, b.metrics.max_position_error);
}

}  // namespace run_time
