// The fused functions of every committed header — dynamics (M and bias = C qd + g),
// inverse_dynamics (tau = M qdd + C qd + f + d + g) and forward_dynamics (M qdd = tau - h by the
// unrolled sparse L^T D L) — in double and float:
//   (1) against the header's own separate functions (mass_matrix, coriolis_times_qd, thrust,
//       drag, gravity) at random states, for every rule set;
//   (3) the stages behind the exact headers' fused functions, against the Euler-Lagrange
//       programs: the Newton-Euler pass (C qd and C qd + g) and the composite-rigid-body M;
//   (2) for the exact headers, against MuJoCo (libmujoco, the MJCF of the same model file):
//       M and qfrc_bias after mj_forward, mj_inverse's qfrc_inverse, and the qacc of mj_forward,
//       with the propellers' thrust and drag applied as the same wrenches (MujocoModel).
// Errors are relative to the largest absolute entry of the reference at that state.
#include "mujoco_model.hpp"
#include "newton_euler.hpp"
#include <set>
#include "test_support.hpp"

#include "double_pendulum_two_links_exact_offset.hpp"
#include "twist_tilt_full_exact_cad.hpp"
#include "twist_tilt_full_exact_ideal.hpp"
#include "twist_tilt_full_thesis_cad.hpp"
#include "twist_tilt_full_thesis_ideal.hpp"
#include "twist_tilt_quarter_exact_cad.hpp"
#include "twist_tilt_quarter_exact_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.hpp"
#include "twist_tilt_spherical_thesis_ideal.hpp"
// Derived at build time from other model files (tests/CMakeLists.txt).
#include "hexa_twist_tilt_full_exact_cad.hpp"
#include "x_twist_tilt_full_exact_cad.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <random>
#include <regex>
#include <vector>

namespace ttgen::test {
namespace {

namespace gen = ttgen_generated;

// Against the header's separate functions: the same equations, another CSE, so round-off apart.
// forward_dynamics loses what M's condition number costs (its smallest eigenvalue is 5e-4).
constexpr double kDoubleSame = 5e-15;       // measured 4.3e-16 (M, bias, tau)
constexpr double kDoubleForward = 1e-12;    // measured 1.1e-13
constexpr double kFloatSame = 4e-6;         // measured 3.7e-07
constexpr double kFloatForward = 7e-4;      // measured 6.2e-05
// The exact model's bias and inverse dynamics come from the Newton-Euler pass, another algorithm
// than the separate functions' Lagrange equations: the round-off of two different sums.
constexpr double kDoubleOtherAlgorithm = 6e-14;  // measured 6.0e-15 (quarter/exact/ideal bias)
constexpr double kFloatOtherAlgorithm = 4e-5;    // measured 4.1e-06
// Against MuJoCo: its RNE pass carries its own round-off (test_mujoco: 3.2e-12 for C qd + g).
constexpr double kMujocoM = 1.5e-14;        // measured 1.2e-15
constexpr double kMujocoBias = 5e-12;       // measured 4.1e-13
constexpr double kMujocoInverse = 6e-13;    // measured 5.4e-14
constexpr double kMujocoForward = 1e-10;    // measured 8.5e-12

template <typename A, typename B>
double rel(const std::vector<A>& ours, const std::vector<B>& ref) {
  double diff = 0, scale = 0;
  for (size_t k = 0; k < ref.size(); ++k) {
    diff = std::max(diff, std::abs(static_cast<double>(ours[k]) - static_cast<double>(ref[k])));
    scale = std::max(scale, std::abs(static_cast<double>(ref[k])));
  }
  return scale > 0 ? diff / scale : diff;
}

struct Errors {
  double M = 0, bias = 0, inverse = 0, forward = 0;
};

std::vector<double> random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

// (1): the fused functions against the separate ones, in the scalar T; P... is the Params struct.
template <class G, typename T, typename... P>
Errors against_separate(const Model& model, int count, const P&... p) {
  const int n = G::kSize;
  std::mt19937 rng(7u);
  Errors e;
  for (const State& s : sample_states(model, count, 11u)) {
    const std::vector<T> q(s.q.begin(), s.q.end()), qd(s.qd.begin(), s.qd.end());
    std::vector<T> M0(n * n), cqd(n), f(n), d(n), g(n), M(n * n), bias(n), tau(n), qdd_back(n);
    G::mass_matrix(q.data(), qd.data(), p..., M0.data());
    G::coriolis_times_qd(q.data(), qd.data(), p..., cqd.data());
    G::thrust(q.data(), qd.data(), p..., f.data());
    G::drag(q.data(), qd.data(), p..., d.data());
    G::gravity(q.data(), qd.data(), p..., g.data());
    G::dynamics(q.data(), qd.data(), p..., M.data(), bias.data());
    std::vector<double> bias0(n), tau0(n);
    for (int i = 0; i < n; ++i) bias0[i] = double(cqd[i]) + double(g[i]);
    e.M = std::max(e.M, rel(M, M0));
    e.bias = std::max(e.bias, rel(bias, bias0));

    const std::vector<double> qdd_d = random_vector(rng, n, 5.0);
    const std::vector<T> qdd(qdd_d.begin(), qdd_d.end());
    for (int i = 0; i < n; ++i) {
      tau0[i] = double(cqd[i]) + double(f[i]) + double(d[i]) + double(g[i]);
      for (int j = 0; j < n; ++j) tau0[i] += double(M0[i * n + j]) * double(qdd[j]);
    }
    G::inverse_dynamics(q.data(), qd.data(), qdd.data(), p..., tau.data());
    e.inverse = std::max(e.inverse, rel(tau, tau0));

    // forward_dynamics inverts inverse_dynamics: back to the qdd we started from.
    const std::vector<T> tau_t(tau0.begin(), tau0.end());
    G::forward_dynamics(q.data(), qd.data(), tau_t.data(), p..., qdd_back.data());
    e.forward = std::max(e.forward, rel(qdd_back, qdd_d));
  }
  return e;
}

template <class G, typename... P>
void check_separate(const std::string& file, const std::string& variant, const std::string& rules,
                    const std::string& params, const P&... p) {
  const Model model = load_model(model_path(file), variant, params);
  ASSERT_EQ(G::kSize, model.size());
  const Errors ed = against_separate<G, double>(model, 40, p.template as<double>()...);
  const Errors ef = against_separate<G, float>(model, 40, p.template as<float>()...);
  const bool newton_euler = rules == "exact";
  const double double_bias = newton_euler ? kDoubleOtherAlgorithm : kDoubleSame;
  const double float_bias = newton_euler ? kFloatOtherAlgorithm : kFloatSame;
  EXPECT_LT(ed.M, kDoubleSame);
  EXPECT_LT(ed.bias, double_bias);
  EXPECT_LT(ed.inverse, double_bias);
  EXPECT_LT(ed.forward, kDoubleForward);
  EXPECT_LT(ef.M, kFloatSame);
  EXPECT_LT(ef.bias, float_bias);
  EXPECT_LT(ef.inverse, float_bias);
  EXPECT_LT(ef.forward, kFloatForward);
  std::printf("  [%s/%s/%s/%s] double: M %.1e, bias %.1e, inverse %.1e, forward %.1e; float: %.1e, %.1e, %.1e, %.1e\n",
              file.c_str(), variant.c_str(), rules.c_str(), params.c_str(), ed.M, ed.bias, ed.inverse, ed.forward, ef.M,
              ef.bias, ef.inverse, ef.forward);
}

struct RuntimeParams {
  template <typename T>
  gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::Params<T> as() const {
    return gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::default_params<T>();
  }
};

TEST(FusedFunctions, QuarterExactIdeal) {
  check_separate<gen::twist_tilt_quarter_exact_ideal::Equations>("twist_tilt", "quarter", "exact", "ideal");
}
TEST(FusedFunctions, QuarterExactCad) {
  check_separate<gen::twist_tilt_quarter_exact_cad::Equations>("twist_tilt", "quarter", "exact", "cad");
}
TEST(FusedFunctions, QuarterThesisCh3Ideal) {
  check_separate<gen::twist_tilt_quarter_thesis_ch3_ideal::Equations>("twist_tilt", "quarter", "thesis-ch3", "ideal");
}
TEST(FusedFunctions, QuarterThesisCh3IdealRuntimeParams) {
  check_separate<gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::Equations>("twist_tilt", "quarter", "thesis-ch3",
                                                                              "ideal", RuntimeParams{});
}
TEST(FusedFunctions, SphericalThesisIdeal) {
  check_separate<gen::twist_tilt_spherical_thesis_ideal::Equations>("twist_tilt", "spherical", "thesis", "ideal");
}
TEST(FusedFunctions, FullThesisIdeal) {
  check_separate<gen::twist_tilt_full_thesis_ideal::Equations>("twist_tilt", "full", "thesis", "ideal");
}
TEST(FusedFunctions, FullThesisCad) {
  check_separate<gen::twist_tilt_full_thesis_cad::Equations>("twist_tilt", "full", "thesis", "cad");
}
TEST(FusedFunctions, FullExactIdeal) {
  check_separate<gen::twist_tilt_full_exact_ideal::Equations>("twist_tilt", "full", "exact", "ideal");
}
TEST(FusedFunctions, FullExactCad) {
  check_separate<gen::twist_tilt_full_exact_cad::Equations>("twist_tilt", "full", "exact", "cad");
}
TEST(FusedFunctions, XFullExactCad) {
  check_separate<gen::x_twist_tilt_full_exact_cad::Equations>("x_twist_tilt", "full", "exact", "cad");
}
TEST(FusedFunctions, HexaFullExactCad) {
  check_separate<gen::hexa_twist_tilt_full_exact_cad::Equations>("hexa_twist_tilt", "full", "exact", "cad");
}
TEST(FusedFunctions, DoublePendulumExactOffset) {
  check_separate<gen::double_pendulum_two_links_exact_offset::Equations>("double_pendulum", "two_links", "exact",
                                                                        "offset");
}

// Program::combine, which builds the fused functions: sums of outputs of other programs, their
// nodes shared (no re-expansion), signs carried through, missing outputs as structural zeros.
TEST(FusedFunctions, CombineSumsOutputsAndSharesNodes) {
  const GiNaC::realsymbol x("x"), y("y");
  const Program a({{0, x - y}, {1, pow(x - y, 2)}}), b({{0, 2 * y}, {1, -(x - y)}});
  const Program c = Program::combine({{0, {{&a, 0}, {&b, 0}}},      // x + y
                                      {1, {{&a, 1}, {&b, 1}}},      // (x - y)^2 - (x - y)
                                      {2, {{&a, 5}, {&b, 5}}},      // neither has it: skipped
                                      {3, {{&b, 1}}}});             // y - x
  const double in[2] = {3.0, 0.5};
  double v[4] = {0.0, 0.0, 7.0, 0.0};  // v[2] is no output: left as it is
  CompiledProgram(c, {{"x", 0}, {"y", 1}}).run(in, v);
  ASSERT_EQ(c.outputs().size(), 3u);
  EXPECT_EQ(c.outputs()[0].index, 0);
  EXPECT_EQ(c.outputs()[2].index, 3);
  EXPECT_DOUBLE_EQ(v[0], 3.5);
  EXPECT_DOUBLE_EQ(v[1], 2.5 * 2.5 - 2.5);
  EXPECT_DOUBLE_EQ(v[2], 7.0);
  EXPECT_DOUBLE_EQ(v[3], -2.5);
  // Shared: x, y and x - y are one node each, though both programs have them (the two new sums
  // are the only nodes added).
  EXPECT_LT(c.nodes().size(), a.nodes().size() + b.nodes().size());
}

// Program definitions, which keep the Newton-Euler pass's per-body quantities: a chain of
// squarings stays a chain (expanded, u_12 = (x + y)^4096 would have 4097 terms), with its value.
TEST(FusedFunctions, DefinitionsStayAChain) {
  const GiNaC::realsymbol x("x"), y("y");
  std::vector<Program::Definition> chain;
  GiNaC::symbol previous("__u0");
  chain.push_back({previous, (x + y) / 2});
  for (int k = 1; k <= 12; ++k) {
    GiNaC::symbol u("__u" + std::to_string(k));
    chain.push_back({u, previous * previous});
    previous = u;
  }
  const Program p(chain, {{0, previous - 1}, {1, chain[1].symbol + 3 * x}}, {});
  const double in[2] = {1.2, 0.8};  // (x + y) / 2 = 1: every u_k is 1
  double v[2] = {0, 0};
  CompiledProgram(p, {{"x", 0}, {"y", 1}}).run(in, v);
  EXPECT_DOUBLE_EQ(v[0], 0.0);
  EXPECT_DOUBLE_EQ(v[1], 1.0 + 3.6);
  EXPECT_EQ(p.op_count().total(), 18);  // 12 squarings, x/2 + y/2 (3 ops), -1, + 3 x (2 ops)
  EXPECT_EQ(p.inputs(), (std::vector<std::string>{"x", "y"}));  // no definition is an input
}

// (3): newton_euler and composite_mass_matrix against the Euler-Lagrange equations of the same
// derivation, for every exact model (other parameter sets and variants than the headers' too).
constexpr double kOtherAlgorithm = 3e-14;  // measured 2.9e-15 (relative to the largest entry)
constexpr double kOutlined = 6e-15;  // measured 6.0e-16 (relative to the largest entry)

TEST(NewtonEuler, EqualsEulerLagrangeOnEveryExactModel) {
  const std::vector<std::array<std::string, 3>> cases = {
      {"twist_tilt", "quarter", "ideal"}, {"twist_tilt", "quarter", "cad"}, {"twist_tilt", "spherical", "cad"},
      {"twist_tilt", "full", "ideal"},    {"twist_tilt", "full", "cad"},    {"double_pendulum", "two_links", "offset"},
      {"x_twist_tilt", "full", "cad"},  {"hexa_twist_tilt", "spherical", "ideal"}};
  for (const auto& [file, variant, params] : cases) {
    const Derived r = derive_model(variant, "exact", params, false, file);
    const Model& model = *r.model;
    const int n = model.size();
    const GiNaC::exmap values = model.parameter_values();
    const auto slots = state_slots(model);
    const CompiledProgram M_crb(composite_mass_matrix(model, r.d.kinematics, values), slots),
        Cqd_ne(newton_euler(model, r.d.kinematics, {false, false}, values), slots),
        bias_ne(newton_euler(model, r.d.kinematics, {false, true}, values), slots);
    // The Euler-Lagrange programs of the equations (the derivation itself compiles the tree ones).
    EXPECT_NE(r.d.methods[2].find("Newton-Euler"), std::string::npos);
    const auto outputs = equation_outputs(r.d, euler_lagrange_reference(r.d));
    const CompiledProgram M_lagrange(compile_output(outputs[0], values), slots),
        Cqd_lagrange(compile_output(outputs[2], values), slots), g_lagrange(compile_output(outputs[5], values), slots);
    double eM = 0, eC = 0, eb = 0;
    for (const State& s : sample_states(model, 20, 5u)) {
      const std::vector<double> in = state_array(model, s);
      std::vector<double> M(n * n, 0.0), Cqd(n, 0.0), bias(n, 0.0), M_ref(n * n, 0.0), Cqd_ref(n, 0.0), g_ref(n, 0.0);
      M_crb.run(in.data(), M.data());
      Cqd_ne.run(in.data(), Cqd.data());
      bias_ne.run(in.data(), bias.data());
      M_lagrange.run(in.data(), M_ref.data());  // the upper triangle, as output
      Cqd_lagrange.run(in.data(), Cqd_ref.data());
      g_lagrange.run(in.data(), g_ref.data());
      std::vector<double> bias_ref(n);
      for (int i = 0; i < n; ++i) bias_ref[i] = Cqd_ref[i] + g_ref[i];
      eM = std::max(eM, rel(M, M_ref));
      eC = std::max(eC, rel(Cqd, Cqd_ref));
      eb = std::max(eb, rel(bias, bias_ref));
    }
    EXPECT_LT(eM, kOtherAlgorithm) << file << "/" << variant << "/" << params;
    EXPECT_LT(eC, kOtherAlgorithm) << file << "/" << variant << "/" << params;
    EXPECT_LT(eb, kOtherAlgorithm) << file << "/" << variant << "/" << params;
    std::printf("  [%s/%s/%s] composite M %.1e, Newton-Euler C qd %.1e, C qd + g %.1e\n", file.c_str(),
                variant.c_str(), params.c_str(), eM, eC, eb);
  }
}

// An outlined program (newton_euler.hpp), interpreted: main once for the calls' inputs (they do
// not read the calls' outputs), each call's helper, then main again with their outputs. Returns
// main's outputs below first_call_input.
std::vector<double> run_outlined(const OutlinedProgram& p, std::map<std::string, int> slots, const std::vector<double>& state) {
  const int base = static_cast<int>(slots.size());
  for (const auto& call : p.calls)
    for (const auto& out : call.outputs) slots.emplace(out.get_name(), static_cast<int>(slots.size()));
  const CompiledProgram main(p.main, slots);
  int outputs = p.first_call_input;
  for (const auto& call : p.calls) outputs += static_cast<int>(call.inputs.size());
  std::vector<double> in = state, first(outputs, 0.0), result(outputs, 0.0);
  in.resize(slots.size(), 0.0);
  main.run(in.data(), first.data());
  int next_in = p.first_call_input, next_out = base;
  for (const auto& call : p.calls) {
    std::map<std::string, int> helper_slots;
    for (size_t i = 0; i < call.inputs.size(); ++i) helper_slots.emplace(helper_input(static_cast<int>(i)), static_cast<int>(i));
    const CompiledProgram helper(p.subtrees[call.subtree].program, helper_slots);
    std::vector<double> out(call.outputs.size(), 0.0);
    helper.run(first.data() + next_in, out.data());
    next_in += static_cast<int>(call.inputs.size());
    for (double v : out) in[next_out++] = v;
  }
  main.run(in.data(), result.data());
  result.resize(p.first_call_input);
  return result;
}

std::set<int> output_indices(const Program& p, int below) {
  std::set<int> s;
  for (const auto& o : p.outputs())
    if (o.index < below) s.insert(o.index);
  return s;
}

// The Newton-Euler pass and the composite-rigid-body M with repeated subtrees outlined (what the
// headers' dynamics and forward_dynamics run) against the flat ones: the same values, and the
// same structural zeros. The models with arms at other mounts (45 deg, a hexacopter's 60 deg)
// are included.
TEST(NewtonEuler, OutlinedSubtreesEqualTheFlatPass) {
  const std::vector<std::array<std::string, 3>> cases = {{"twist_tilt", "full", "cad"}, {"twist_tilt", "full", "ideal"},
                                                         {"twist_tilt", "spherical", "ideal"}, {"twist_tilt", "quarter", "cad"},
                                                         {"double_pendulum", "two_links", "offset"}, {"x_twist_tilt", "full", "cad"},
                                                         {"hexa_twist_tilt", "spherical", "ideal"}};
  for (const auto& [file, variant, params] : cases) {
    const Derived r = derive_model(variant, "exact", params, false, file);
    const Model& model = *r.model;
    const int n = model.size();
    const GiNaC::exmap values = model.parameter_values();
    const OutlinedProgram ne = newton_euler_outlined(model, r.d.kinematics, {false, true}, values),
                          crb = composite_mass_matrix_outlined(model, r.d.kinematics, values);
    const bool arms = variant != "quarter" && file != "double_pendulum";
    const size_t expected_calls = !arms ? 0u : file == "hexa_twist_tilt" ? 6u : 4u;
    EXPECT_EQ(ne.calls.size(), expected_calls) << file << "/" << variant;
    EXPECT_EQ(crb.calls.size(), expected_calls) << file << "/" << variant;
    const Program flat_bias = newton_euler(model, r.d.kinematics, {false, true}, values),
                  flat_M = composite_mass_matrix(model, r.d.kinematics, values);
    // A zero the helper finds is a zero of main (name_call_outputs), so M keeps the flat pattern.
    EXPECT_EQ(output_indices(crb.main, n * n), output_indices(flat_M, n * n)) << file << "/" << variant;
    // The inverse dynamics too (the helpers then take each coordinate's acceleration): the state's
    // slots, then the accelerations'.
    const OutlinedProgram ne_tau = newton_euler_outlined(model, r.d.kinematics, {true, true}, values);
    std::map<std::string, int> slots = state_slots(model);
    const int first_qdd = static_cast<int>(slots.size());
    for (int i = 0; i < n; ++i) slots.emplace(model.coordinates[i].qdd.get_name(), first_qdd + i);
    const CompiledProgram bias(flat_bias, slots), M(flat_M, slots),
        tau(newton_euler(model, r.d.kinematics, {true, true}, values), slots);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-5, 5);
    double worst_bias = 0, worst_M = 0, worst_tau = 0;
    for (const State& s : sample_states(model, 10, 7u)) {
      std::vector<double> in = state_array(model, s);
      for (int i = 0; i < n; ++i) in.push_back(u(rng));
      std::vector<double> bias_ref(n, 0.0), M_ref(n * n, 0.0), tau_ref(n, 0.0);
      bias.run(in.data(), bias_ref.data());
      M.run(in.data(), M_ref.data());
      tau.run(in.data(), tau_ref.data());
      worst_bias = std::max(worst_bias, rel(run_outlined(ne, slots, in), bias_ref));
      worst_M = std::max(worst_M, rel(run_outlined(crb, slots, in), M_ref));
      worst_tau = std::max(worst_tau, rel(run_outlined(ne_tau, slots, in), tau_ref));
    }
    EXPECT_LT(worst_bias, kOutlined) << file << "/" << variant << "/" << params;
    EXPECT_LT(worst_M, kOutlined) << file << "/" << variant << "/" << params;
    EXPECT_LT(worst_tau, kOutlined) << file << "/" << variant << "/" << params;
    std::printf("  [%s/%s/%s] %zu calls, C qd + g within %.1e, M within %.1e, tau within %.1e of the flat passes\n",
                file.c_str(), variant.c_str(), params.c_str(), ne.calls.size(), worst_bias, worst_M, worst_tau);
  }
}

// (2): the exact headers against MuJoCo.
template <class G>
void check_mujoco(const std::string& file, const std::string& variant, const std::string& params) {
  const Model model = load_model(model_path(file), variant, params);
  const int n = model.size();
  ASSERT_EQ(G::kSize, n);
  const experiments::MujocoModel mujoco(model);
  mjModel* m = mujoco.m;
  mjData* d = mujoco.d;
  std::mt19937 rng(3u);
  double eM = 0, eb = 0, ei = 0, ef = 0;
  std::vector<double> M(n * n), bias(n), tau(n), qdd(n), M_mj(n * n), prop(n), tau_mj(n), qacc_mj(n);
  for (const State& s : sample_states(model, 40, 20211216u)) {
    const std::vector<double> qacc = random_vector(rng, n, 5.0);
    mj_resetData(m, d);
    for (int i = 0; i < n; ++i) {
      d->qpos[i] = s.q[i];
      d->qvel[i] = s.qd[i];
    }
    mj_forward(m, d);
    mj_fullM(m, M_mj.data(), d->qM);
    G::dynamics(s.q.data(), s.qd.data(), M.data(), bias.data());
    eM = std::max(eM, rel(M, M_mj));
    eb = std::max(eb, rel(bias, std::vector<double>(d->qfrc_bias, d->qfrc_bias + n)));

    // Inverse: MuJoCo's qfrc_inverse = M qacc + qfrc_bias; our tau also balances f + d, i.e.
    // tau = qfrc_inverse - (generalized force of the propeller wrenches).
    for (int i = 0; i < n; ++i) d->qacc[i] = qacc[i];
    mj_inverse(m, d);
    mujoco.propeller_forces(prop.data());
    for (int i = 0; i < n; ++i) tau_mj[i] = d->qfrc_inverse[i] - prop[i];
    G::inverse_dynamics(s.q.data(), s.qd.data(), qacc.data(), tau.data());
    ei = std::max(ei, rel(tau, tau_mj));

    // Forward: the same tau as qfrc_applied plus the propeller wrenches; MuJoCo's qacc.
    for (int i = 0; i < n; ++i) d->qfrc_applied[i] = tau_mj[i] + prop[i];
    mj_forward(m, d);
    for (int i = 0; i < n; ++i) qacc_mj[i] = d->qacc[i];
    G::forward_dynamics(s.q.data(), s.qd.data(), tau_mj.data(), qdd.data());
    ef = std::max(ef, rel(qdd, qacc_mj));
  }
  EXPECT_LT(eM, kMujocoM);
  EXPECT_LT(eb, kMujocoBias);
  EXPECT_LT(ei, kMujocoInverse);
  EXPECT_LT(ef, kMujocoForward);
  std::printf("  [%s/%s/%s] vs MuJoCo: M %.1e, bias %.1e, inverse_dynamics %.1e, forward_dynamics %.1e\n",
              file.c_str(), variant.c_str(), params.c_str(), eM, eb, ei, ef);
  testing::Test::RecordProperty("max_rel_error_inverse", std::to_string(ei));
  testing::Test::RecordProperty("max_rel_error_forward", std::to_string(ef));
}

TEST(FusedMujoco, QuarterExactIdeal) {
  check_mujoco<gen::twist_tilt_quarter_exact_ideal::Equations>("twist_tilt", "quarter", "ideal");
}
TEST(FusedMujoco, QuarterExactCad) { check_mujoco<gen::twist_tilt_quarter_exact_cad::Equations>("twist_tilt", "quarter", "cad"); }
TEST(FusedMujoco, FullExactIdeal) { check_mujoco<gen::twist_tilt_full_exact_ideal::Equations>("twist_tilt", "full", "ideal"); }
TEST(FusedMujoco, FullExactCad) { check_mujoco<gen::twist_tilt_full_exact_cad::Equations>("twist_tilt", "full", "cad"); }
TEST(FusedMujoco, XFullExactCad) { check_mujoco<gen::x_twist_tilt_full_exact_cad::Equations>("x_twist_tilt", "full", "cad"); }
TEST(FusedMujoco, HexaFullExactCad) {
  check_mujoco<gen::hexa_twist_tilt_full_exact_cad::Equations>("hexa_twist_tilt", "full", "cad");
}
TEST(FusedMujoco, DoublePendulumExactOffset) {
  check_mujoco<gen::double_pendulum_two_links_exact_offset::Equations>("double_pendulum", "two_links", "offset");
}

// The factorization works on M's structural nonzeros only: the emitted factor has one entry per
// nonzero below M's diagonal, plus the fill-in, which stays inside the base's 6 x 6 block (its
// x-y-z entries are zero in M but the arms couple them); the arms' blocks never touch each other.
// A dense factorization would have n (n - 1) / 2 entries.
TEST(FusedFunctions, ForwardDynamicsFactorsOnlyTheNonzeros) {
  namespace h = gen::twist_tilt_full_exact_cad;
  const int n = h::kSize;
  std::vector<double> q(n), qd(n, 0.5), M(n * n), bias(n);
  for (int k = 0; k < n; ++k) q[k] = 0.1 * (k + 1);
  h::dynamics(q.data(), qd.data(), M.data(), bias.data());
  int below = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) below += M[i * n + j] != 0.0;
  EXPECT_EQ(M[h::k_alpha1 * n + h::k_alpha2], 0.0);
  EXPECT_NE(M[h::k_alpha1 * n + h::k_beta1], 0.0);

  std::ifstream in(TTGEN_SOURCE_DIR "/generated/twist_tilt_full_exact_cad.hpp");
  std::stringstream text;
  text << in.rdbuf();
  std::smatch match;
  const std::string header = text.str();
  ASSERT_TRUE(std::regex_search(header, match, std::regex("([0-9]+) off-diagonal factor entries, ([0-9]+) fill-in")));
  const int entries = std::stoi(match[1]), fill = std::stoi(match[2]);
  EXPECT_EQ(entries, below + fill);
  // The arms' blocks are eliminated side by side, one lane each.
  EXPECT_NE(header.find("the blocks of 4 lanes of 3 coordinates side by side"), std::string::npos);
  EXPECT_LE(fill, 6 * 5 / 2);
  EXPECT_LT(entries, n * (n - 1) / 2);
  std::printf("  full/exact/cad: %d off-diagonal factor entries (%d fill-in) of %d dense\n", entries, fill, n * (n - 1) / 2);
}

}  // namespace
}  // namespace ttgen::test
