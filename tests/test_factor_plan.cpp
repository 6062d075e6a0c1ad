// The plan of forward_dynamics's factorization M = L^T D L (derive/factor_plan.hpp) on patterns
// worked out by hand: a tree's has no fill-in, an arrow eliminated from its hub fills everything,
// the free base's x-y entry is filled, the operations are those of the statements written out, and
// a block of lanes leaves the root its Schur terms with the flat factorization's entries. On the
// copter the plan is the committed header's: its comment's counts, the operations of its
// statements, and L only between a coordinate and its ancestors (as MuJoCo's mj_factorM).
#include "factor_plan.hpp"
#include "kinematics.hpp"
#include "newton_euler.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <tuple>

namespace ttgen::test {
namespace {

using Pattern = std::vector<std::vector<bool>>;
using Entries = std::vector<std::pair<int, int>>;

// A symmetric pattern of n coordinates: the diagonal and the lower entries listed.
Pattern pattern(int n, const Entries& lower) {
  Pattern nz(n, std::vector<bool>(n, false));
  for (int i = 0; i < n; ++i) nz[i][i] = true;
  for (const auto& [i, j] : lower) nz[i][j] = nz[j][i] = true;
  return nz;
}

// L's entries off the diagonal, (k, c) ascending.
Entries l_entries(const FactorPlan& plan) {
  Entries entries;
  for (size_t k = 0; k < plan.l.size(); ++k)
    for (size_t c = 0; c < plan.l[k].size(); ++c)
      if (plan.l[k][c]) entries.push_back({static_cast<int>(k), static_cast<int>(c)});
  return entries;
}

Entries sorted(Entries e) {
  std::sort(e.begin(), e.end());
  return e;
}

void expect_ops(const OpCount& ops, long adds, long muls, long divs, const std::string& what) {
  EXPECT_EQ(ops.adds, adds) << what;
  EXPECT_EQ(ops.muls, muls) << what;
  EXPECT_EQ(ops.divs, divs) << what;
  EXPECT_EQ(ops.other, 0) << what;
}

std::vector<bool> no_h(int n) { return std::vector<bool>(n, false); }

// Parents before children: 1 and 3 under 0, 2 under 1, 4 under 3. M couples a coordinate to its
// ancestors only, and eliminating the last first lands every update on an entry of M.
TEST(FactorPlan, TreeHasNoFill) {
  const Entries lower = {{1, 0}, {2, 0}, {2, 1}, {3, 0}, {4, 0}, {4, 3}};
  const FactorPlan plan = plan_factorization(pattern(5, lower), no_h(5), {});
  EXPECT_TRUE(plan.fill.empty());
  EXPECT_EQ(plan.l_count(), 6);
  EXPECT_EQ(l_entries(plan), lower);
  EXPECT_EQ(plan.root, (std::vector<int>{0, 1, 2, 3, 4}));
  ASSERT_EQ(plan.root_steps.size(), 5u);
  for (int s = 0; s < 5; ++s) EXPECT_EQ(plan.root_steps[s].pivot, 4 - s);
  for (const auto& step : plan.root_steps)
    for (const auto& u : step.updates) EXPECT_FALSE(u.fill) << step.pivot << ": " << u.i << "_" << u.j;
}

// An arrow: every coordinate coupled to one hub only. With the hub first (eliminated last) nothing
// fills; with the hub last (eliminated first) everything below the hub does.
TEST(FactorPlan, ArrowFillsOnlyWhenItsHubIsEliminatedFirst) {
  const FactorPlan hub_first = plan_factorization(pattern(4, {{1, 0}, {2, 0}, {3, 0}}), no_h(4), {});
  EXPECT_TRUE(hub_first.fill.empty());
  EXPECT_EQ(hub_first.l_count(), 3);
  const FactorPlan hub_last = plan_factorization(pattern(4, {{3, 0}, {3, 1}, {3, 2}}), no_h(4), {});
  EXPECT_EQ(sorted(hub_last.fill), (Entries{{1, 0}, {2, 0}, {2, 1}}));
  EXPECT_EQ(hub_last.l_count(), 6);  // dense
}

// The free base's pattern in small: x (0) and y (1) uncoupled in M, both coupled to a rotation (3)
// eliminated before them; z (2) coupled to y. Eliminating 3 fills x-y:
//   inv_d_3 = 1/a_3_3; l_3_0 = a_3_0*inv_d_3; l_3_1 = a_3_1*inv_d_3;
//   a_0_0 -= l_3_0*a_3_0; a_1_0 = -l_3_1*a_3_0 (the fill-in); a_1_1 -= l_3_1*a_3_1;
//   inv_d_2 = 1/a_2_2; l_2_1 = a_2_1*inv_d_2; a_1_1 -= l_2_1*a_2_1;
//   inv_d_1 = 1/a_1_1; l_1_0 = a_1_0*inv_d_1; a_0_0 -= l_1_0*a_1_0; inv_d_0 = 1/a_0_0
// 4 div, 9 mul, 4 add. The solves, h nonzero but for coordinate 1:
//   z_3 = tau[3] - h_3; z_2 = tau[2] - h_2; z_1 = tau[1] - l_2_1*z_2 - l_3_1*z_3;
//   z_0 = tau[0] - h_0 - l_1_0*z_1 - l_3_0*z_3;
//   qdd[0] = z_0*inv_d_0; qdd[1] = z_1*inv_d_1 - l_1_0*qdd[0]; qdd[2] = z_2*inv_d_2 - l_2_1*qdd[1];
//   qdd[3] = z_3*inv_d_3 - l_3_0*qdd[0] - l_3_1*qdd[1]
// 12 mul, 11 add.
TEST(FactorPlan, FreeBaseFillsXY) {
  const FactorPlan plan = plan_factorization(pattern(4, {{2, 1}, {3, 0}, {3, 1}}), {true, false, true, true}, {});
  EXPECT_EQ(plan.fill, (Entries{{1, 0}}));
  EXPECT_EQ(l_entries(plan), (Entries{{1, 0}, {2, 1}, {3, 0}, {3, 1}}));
  ASSERT_EQ(plan.root_steps.size(), 4u);
  const FactorPlan::Step& first = plan.root_steps[0];
  EXPECT_EQ(first.pivot, 3);
  EXPECT_EQ(first.columns, (std::vector<int>{0, 1}));
  ASSERT_EQ(first.updates.size(), 3u);
  const std::vector<std::tuple<int, int, bool>> expected = {{0, 0, false}, {1, 0, true}, {1, 1, false}};
  for (size_t u = 0; u < 3; ++u)
    EXPECT_EQ(std::make_tuple(first.updates[u].i, first.updates[u].j, first.updates[u].fill), expected[u]) << u;
  EXPECT_EQ(plan.root_steps[2].columns, (std::vector<int>{0}));  // coordinate 1's row: the fill-in
  expect_ops(plan.factorization, 4, 9, 4, "factorization");
  expect_ops(plan.solves, 11, 12, 0, "solves");
}

// A root of two coordinates, 0 and 1 (uncoupled in M), and two lanes {2, 3} and {4, 5}: a lane's
// first coordinate couples to 0, its second to the first and to 1. Eliminating 3 fills 2-1 (and 5
// fills 4-1 in the other lane); the lanes' Schur terms then fill the root's 1-0.
TEST(FactorPlan, LanesLeaveTheRootTheirSchurTerms) {
  const Pattern nz = pattern(6, {{2, 0}, {3, 2}, {3, 1}, {4, 0}, {5, 4}, {5, 1}});
  const std::vector<bool> has_h(6, true);
  const FactorPlan plan = plan_factorization(nz, has_h, {{{2, 3}, {4, 5}}});
  EXPECT_EQ(plan.root, (std::vector<int>{0, 1}));
  EXPECT_EQ(plan.in_first_lane(5), 3);
  EXPECT_EQ(plan.in_first_lane(1), 1);
  ASSERT_EQ(plan.blocks.size(), 1u);
  const FactorPlan::Block& b = plan.blocks[0];
  EXPECT_EQ(b.root, (std::vector<int>{0, 1}));
  EXPECT_EQ(b.entries, (Entries{{2, 2}, {2, 0}, {3, 2}, {3, 3}, {3, 1}}));  // the first lane's, by rows
  ASSERT_EQ(b.steps.size(), 2u);
  EXPECT_EQ(b.steps[0].pivot, 3);
  EXPECT_EQ(b.steps[0].columns, (std::vector<int>{2, 1}));  // the lane's, then the root's
  ASSERT_EQ(b.steps[0].updates.size(), 2u);                 // a_1_1 is the root's: a Schur term
  EXPECT_TRUE(!b.steps[0].updates[0].fill && b.steps[0].updates[0].i == 2 && b.steps[0].updates[0].j == 2);
  EXPECT_TRUE(b.steps[0].updates[1].fill && b.steps[0].updates[1].i == 2 && b.steps[0].updates[1].j == 1);
  EXPECT_EQ(b.steps[1].pivot, 2);
  EXPECT_EQ(b.steps[1].columns, (std::vector<int>{0, 1}));
  EXPECT_TRUE(b.steps[1].updates.empty());
  ASSERT_EQ(b.schur.size(), 3u);
  EXPECT_TRUE(b.schur[0].i == 0 && b.schur[0].j == 0 && b.schur[0].pivots == std::vector<int>{2} && !b.schur[0].fill);
  EXPECT_TRUE(b.schur[1].i == 1 && b.schur[1].j == 0 && b.schur[1].pivots == std::vector<int>{2} && b.schur[1].fill);
  EXPECT_TRUE(b.schur[2].i == 1 && b.schur[2].j == 1 && (b.schur[2].pivots == std::vector<int>{3, 2}) && !b.schur[2].fill);
  ASSERT_EQ(plan.root_steps.size(), 2u);
  EXPECT_EQ(plan.root_steps[0].columns, (std::vector<int>{0}));
  EXPECT_EQ(sorted(plan.fill), (Entries{{1, 0}, {2, 1}, {4, 1}}));
  EXPECT_EQ(l_entries(plan), (Entries{{1, 0}, {2, 0}, {2, 1}, {3, 1}, {3, 2}, {4, 0}, {4, 1}, {5, 1}, {5, 4}}));
  // Per lane: l_3_2, l_3_1, l_2_0, l_2_1 (4 mul); a_2_2 -= l_3_2*a_3_2 (mul, add), a_2_1 = -l_3_2*a_3_1
  // (mul); the Schur terms l_3_1*a_3_1, l_2_0*a_2_0, l_2_1*a_2_0, l_2_1*a_2_1 (4 mul), the sum of
  // slot (1, 1)'s two (add). The root: its three entries less the two lanes' sums (2 + 1 + 2 add,
  // 1-0 a fill-in), l_1_0 (mul), a_0_0 -= l_1_0*a_1_0 (mul, add). 6 div, 2 * 10 + 2 mul, 2 * 2 + 6 add.
  expect_ops(plan.factorization, 10, 22, 6, "factorization");
  // Per lane: tau - h into the block (2 add), z_2 = ... - l_3_2*z_3 (mul, add), the root's right-hand
  // side l_2_0*z_2 and l_2_1*z_2 + l_3_1*z_3 (3 mul, add), qdd (2 + 4 mul, 4 add). The root: z_1
  // and z_0 less h and the lanes' sums (3 + 3 add), less l_1_0*z_1 (mul, add), qdd (3 mul, add).
  // 2 * 10 + 4 mul, 2 * 8 + 8 add.
  expect_ops(plan.solves, 24, 24, 0, "solves");

  // The flat factorization of the same pattern has the same entries, fill-in and operations.
  const FactorPlan flat = plan_factorization(nz, has_h, {});
  EXPECT_EQ(l_entries(flat), l_entries(plan));
  EXPECT_EQ(sorted(flat.fill), sorted(plan.fill));
  expect_ops(flat.factorization, 10, 22, 6, "flat factorization");
  expect_ops(flat.solves, 24, 24, 0, "flat solves");
}

TEST(FactorPlan, ZeroOnTheDiagonalIsRefused) {
  Pattern nz = pattern(3, {{1, 0}});
  nz[2][2] = false;
  EXPECT_THROW(plan_factorization(nz, no_h(3), {}), std::logic_error);
}

// The operations of the plan's statements in forward_dynamics's body: from its first loop over the
// lanes on (before it M's entries and h are stored), a loop's body once per lane, h's
// subtractions aside.
OpCount printed_operations(const std::string& body) {
  OpCount ops;
  std::istringstream lines(body.substr(body.find("  for (int lane")));
  const std::regex loop(R"(^  for \(int lane = 0; lane < (\d+); \+\+lane\))");
  long lanes = 1;
  const auto count = [](const std::string& line, const std::string& what) {
    long k = 0;
    for (size_t at = line.find(what); at != std::string::npos; at = line.find(what, at + 1)) ++k;
    return k;
  };
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, loop)) {
      lanes = std::stol(m[1]);
      continue;
    }
    if (line == "  }") lanes = 1;
    if (line.find("//") != std::string::npos) continue;
    ops.muls += lanes * count(line, "*");
    ops.divs += lanes * count(line, "/");
    ops.adds += lanes * (count(line, " + ") + count(line, " - ") + count(line, " -= ") - count(line, " - h_"));
  }
  return ops;
}

TEST(FactorPlan, CopterIsItsHeaders) {
  const Model model = load_model(model_path("twist_tilt"), "full", "cad");
  const int n = model.size();
  const OutlinedProgram mass = composite_mass_matrix_outlined(model, compute_kinematics(model), model.parameter_values());
  Pattern nz(n, std::vector<bool>(n, false));
  for (const auto& o : mass.main.outputs())
    if (o.index < n * n) nz[o.index / n][o.index % n] = nz[o.index % n][o.index / n] = true;
  std::vector<Lanes> lanes(mass.subtrees.size());
  for (size_t g = 0; g < lanes.size(); ++g) lanes[g].resize(mass.subtrees[g].lanes);
  for (const auto& call : mass.calls) lanes[call.subtree][call.lane] = call.coordinates;
  const FactorPlan plan = plan_factorization(nz, no_h(n), lanes);
  ASSERT_EQ(plan.blocks.size(), 1u);
  EXPECT_EQ(plan.blocks[0].lane_count(), 4);

  std::ifstream in(std::string(TTGEN_SOURCE_DIR) + "/generated/twist_tilt_full_exact_cad.hpp");
  std::stringstream text;
  text << in.rdbuf();
  const std::string header = text.str();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(header, m, std::regex(R"((\d+) off-diagonal factor entries, (\d+) fill-in)")));
  EXPECT_EQ(plan.l_count(), std::stoi(m[1]));
  EXPECT_EQ(static_cast<int>(plan.fill.size()), std::stoi(m[2]));
  const size_t start = header.find("inline void forward_dynamics(");
  ASSERT_NE(start, std::string::npos);
  const OpCount printed = printed_operations(header.substr(start, header.find("\n}\n", start) - start));
  expect_ops(printed, plan.factorization.adds + plan.solves.adds, plan.factorization.muls + plan.solves.muls, n,
             "forward_dynamics's statements");

  // L couples a coordinate only to its ancestors, so the fill-in lands only between them.
  std::vector<int> body_of(n);
  for (size_t b = 0; b < model.bodies.size(); ++b)
    if (model.bodies[b].coordinate >= 0) body_of[model.bodies[b].coordinate] = static_cast<int>(b);
  const auto is_ancestor = [&](int a, int c) {
    for (int b = model.bodies[body_of[c]].parent; b >= 0; b = model.bodies[b].parent)
      if (b == body_of[a]) return true;
    return false;
  };
  for (const auto& [k, c] : l_entries(plan))
    EXPECT_TRUE(is_ancestor(c, k)) << model.coordinates[c].name << " is not an ancestor of " << model.coordinates[k].name;
  for (const auto& [k, c] : plan.fill) {
    EXPECT_TRUE(plan.l[k][c]);
    EXPECT_FALSE(nz[k][c]) << model.coordinates[k].name << "-" << model.coordinates[c].name;
  }

  // The lanes side by side run the flat factorization's operations.
  const FactorPlan flat = plan_factorization(nz, no_h(n), {});
  EXPECT_EQ(l_entries(flat), l_entries(plan));
  EXPECT_EQ(sorted(flat.fill), sorted(plan.fill));
  expect_ops(flat.factorization, plan.factorization.adds, plan.factorization.muls, plan.factorization.divs, "flat");
  expect_ops(flat.solves, plan.solves.adds, plan.solves.muls, plan.solves.divs, "flat solves");
}

}  // namespace
}  // namespace ttgen::test
