// The exact model's programs come from recursive passes over the body tree (derive/coriolis.hpp,
// derive/newton_euler.hpp), never from expanded entries. Here they are held to the Euler-Lagrange
// reference (euler_lagrange_reference: the Christoffel symbols of the expanded M, g = dU/dq, f and
// d by virtual work) on models small enough for it, and their cost is held to the tree's size:
//   (1) C, C qd, f, d, g and M equal the reference's at random states;
//   (2) a 30-link spatial chain derives, M positive definite and Mdot - 2C skew;
//   (3) the Newton-Euler program (what dynamics and inverse_dynamics emit) grows linearly with the
//       links, and C's with the entries it has (n d for a chain).
#include "newton_euler.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

struct Case {
  std::string file, variant, params;
};

std::string path_of(const Case& c) {
  return c.file.front() == '/' ? c.file : model_path(c.file);
}

// Per output of a derivation: max |tree - reference| and max |reference| over its entries at 20
// random states, the reference being the Euler-Lagrange programs of the expanded entries.
std::vector<std::pair<double, double>> differences(const Derived& r, unsigned seed) {
  const Model& model = *r.model;
  const auto outputs = equation_outputs(r.d, euler_lagrange_reference(r.d));
  const GiNaC::exmap values = model.parameter_values();
  const auto slots = state_slots(model);
  std::vector<std::pair<double, double>> result;
  for (size_t k = 0; k < outputs.size(); ++k) {
    const CompiledProgram tree(r.d.compiled[k], slots), lagrange(compile_output(outputs[k], values), slots);
    double worst = 0, scale = 0;
    for (const State& s : sample_states(model, 20, seed)) {
      const std::vector<double> in = state_array(model, s);
      const std::vector<double> a = evaluate_output(outputs[k], tree, in), b = evaluate_output(outputs[k], lagrange, in);
      for (size_t e = 0; e < a.size(); ++e) {
        worst = std::max(worst, std::abs(a[e] - b[e]));
        scale = std::max(scale, std::abs(b[e]));
      }
    }
    result.emplace_back(worst, scale);
  }
  return result;
}

// Entry by entry, max |tree - reference| / max |reference| over each output: measured at most 5.8e-16.
TEST(Tree, EqualsTheEulerLagrangeReference) {
  const std::vector<Case> cases = {{"double_pendulum", "two_links", "offset"}, {"twist_tilt", "quarter", "cad"},
                                   {"twist_tilt", "full", "cad"},           {"iiwa_arm", "wrist_locked", "urdf"},
                                   {"iiwa_arm", "full", "urdf"},            {"quadruped", "fixed_base", "nominal"},
                                   {TTGEN_CHAIN_DIR "/chain5.yaml", "", ""}};
  for (const Case& c : cases) {
    Derived r;
    r.model = std::make_unique<Model>(load_model(path_of(c), c.variant, c.params));
    r.d = derive(*r.model, parse_rule_set("exact"), false);
    const Model& model = *r.model;
    const auto outputs = equation_outputs(r.d);
    const auto diff = differences(r, 7u);
    for (size_t k = 0; k < outputs.size(); ++k) {
      const auto [worst, scale] = diff[k];
      EXPECT_LE(worst, 6e-15 * scale) << model.name << "/" << model.variant << " " << outputs[k].name;
      std::printf("  [%s/%s] %-18s max |tree - reference| %.2e (max |reference| %.2e)\n", model.name.c_str(),
                  model.variant.c_str(), outputs[k].name.c_str(), worst, scale);
      if (outputs[k].name == "coriolis_matrix") EXPECT_GT(scale, 0.0) << model.name;  // not a comparison of zeros
    }
  }
}

// The rules act on the bodies (rules.hpp: apply_rules_to_bodies) and the same passes run on them;
// the reference applies them to the energies and the expanded equations. Every rule alone and both
// named sets, on the one-arm and the spherical copter, agree entry by entry.
TEST(Tree, RuleRewrittenModelsEqualTheReference) {
  std::vector<std::string> rule_sets = {"thesis-ch3", "thesis"};
  for (const RuleInfo& info : all_rules()) rule_sets.push_back(info.name);
  for (const char* variant : {"quarter", "spherical"})
    for (const std::string& rules : rule_sets) {
      const Derived r = derive_model(variant, rules, "cad");
      const auto outputs = equation_outputs(r.d);
      const auto diff = differences(r, 11u);
      for (size_t k = 0; k < outputs.size(); ++k) {
        const auto [worst, scale] = diff[k];
        EXPECT_LE(worst, 6e-15 * scale) << variant << " " << rules << " " << outputs[k].name;
        if (worst > 1e-16 * scale)
          std::printf("  [%s %s] %-18s max |tree - reference| / max |reference| %.2e\n", variant, rules.c_str(),
                      outputs[k].name.c_str(), worst / scale);
      }
    }
}

// A propeller on the world itself: no joint above it, so its gyroscope couples nothing (the
// passes must not look for a parent there); every rule set still equals the reference.
TEST(Tree, PropellerOnTheWorld) {
  const std::string text = R"(name: rotor_alone
gravity: g0
bodies:
  - name: rotor
    parent: world
    origin: [0.1, 0, 0]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: gamma, actuated: true, fast: true}
    mass: m
    com: [0.01, 0, 0.02]
    inertia: [[I_x, 0, 0], [0, I_y, 0], [0, 0, I_z]]
    propeller: {thrust: c_p, drag: c_t}
variants:
  only: {}
parameter_sets:
  nominal: {g0: 9.81, m: 0.1, I_x: 0.001, I_y: 0.0015, I_z: 0.0012, c_p: 1e-5, c_t: 1e-6}
)";
  for (const char* rules : {"exact", "thesis-ch3", "thesis"}) {
    Derived r;
    r.model = std::make_unique<Model>(load_model_text(text, "rotor_alone.yaml"));
    r.d = derive(*r.model, parse_rule_set(rules), true);
    EXPECT_TRUE(r.d.checks.M_positive_definite) << rules;
    const auto outputs = equation_outputs(r.d);
    const auto diff = differences(r, 3u);
    for (size_t k = 0; k < outputs.size(); ++k)
      EXPECT_LE(diff[k].first, 6e-15 * diff[k].second) << rules << " " << outputs[k].name;
  }
}

// A 30-link spatial chain with full inertias: derived with its checks, which it passes.
TEST(Tree, ThirtyLinkChainDerivesAndPassesItsChecks) {
  const Model model = load_model(TTGEN_CHAIN_DIR "/chain30.yaml");
  ASSERT_EQ(model.size(), 30);
  const Derivation d = derive(model, parse_rule_set("exact"), true);
  EXPECT_TRUE(d.checks.M_positive_definite);
  EXPECT_TRUE(d.checks.skew);
  EXPECT_EQ(d.checks.skew_method, "numeric, 20 states");
  EXPECT_LT(d.checks.skew_residual, 3e-14);  // measured 3.2e-15
}

// Operations per link of the emitted Newton-Euler program (inverse dynamics) stay flat from 12 to
// 30 links; C's grow with its n d entries (n (n + 1) / 2 pairs of a joint and one above it, each
// entry O(1)): per entry, flat too.
TEST(Tree, ProgramsGrowWithTheTree) {
  const Model short_chain = load_model(TTGEN_CHAIN_DIR "/chain12.yaml"), long_chain = load_model(TTGEN_CHAIN_DIR "/chain30.yaml");
  const auto ops = [](const Model& m) {
    const Kinematics kin = compute_kinematics(m);
    const GiNaC::exmap values = m.parameter_values();
    return std::make_pair(newton_euler(m, kin, {true, true}, values).op_count().total(),
                          derive(m, parse_rule_set("exact"), false).compiled[1].op_count().total());
  };
  const auto [ne12, c12] = ops(short_chain);
  const auto [ne30, c30] = ops(long_chain);
  const double per_link12 = ne12 / 12.0, per_link30 = ne30 / 30.0;
  std::printf("  Newton-Euler: %.1f ops a link (12 links), %.1f (30); C: %.1f ops an entry, %.1f\n", per_link12, per_link30,
              c12 / (12.0 * 13), c30 / (30.0 * 31));
  EXPECT_LT(per_link30, 1.1 * per_link12);
  EXPECT_LT(c30 / (30.0 * 31), 1.2 * c12 / (12.0 * 13));
}

}  // namespace
}  // namespace ttgen::test
