// Chapters 4 and 5: with rules `thesis` and the ideal parameters, our M, C, f, d, g equal the
// thesis's printed equations (4.225-4.291, 5.16) at 100 random states, except where the thesis
// is wrong. Each disagreement is settled by an independent computation and recorded in
// docs/ERRATA.md; the corrected entries are what we must match exactly.
#include "reference_dynamics.hpp"
#include "test_support.hpp"
#include "thesis_ch4_equations.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

thesis_ch4::Params thesis_params(const Model& m) {
  const auto& v = m.parameter_set.values;
  return {v.at("g0"),     v.at("c_p"),    v.at("c_t"),    v.at("l_A"),    v.at("l_S"),    v.at("l_P"),
          v.at("m_B"),    v.at("m_A"),    v.at("m_S"),    v.at("m_P"),    v.at("I_B_xx"), v.at("I_B_yy"),
          v.at("I_B_zz"), v.at("I_A_xx"), v.at("I_A_yy"), v.at("I_A_zz"), v.at("I_S_xx"), v.at("I_S_yy"),
          v.at("I_S_zz"), v.at("I_P_xx"), v.at("I_P_yy"), v.at("I_P_zz")};
}

// Entries (row, col) where printed and ours differ by more than tol, relative to the matrix.
std::vector<std::pair<int, int>> differing(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol) {
  std::vector<std::pair<int, int>> out;
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < a.cols(); ++j)
      if (std::abs(a(i, j) - b(i, j)) > tol * scale) out.emplace_back(i, j);
  return out;
}

class ThesisChapter4 : public ::testing::TestWithParam<std::string> {};

TEST_P(ThesisChapter4, CorrectedPrintedEquationsEqualOursAt100States) {
  const std::string variant = GetParam();
  const Derived r = derive_model(variant, "thesis", "ideal");
  const Evaluator eval(r);
  const thesis_ch4::Params p = thesis_params(*r.model);
  const int base = variant == "full" ? 3 : 0;  // index of psi
  for (const State& s : sample_states(*r.model, 100, 4224u)) {
    const Numeric ours = eval(s);
    const Eigen::VectorXd q = to_eigen(s.q), qd = to_eigen(s.qd);
    const auto t = variant == "full" ? thesis_ch4::full_corrected(p, q, qd) : thesis_ch4::spherical_corrected(p, q, qd);
    ASSERT_LT(relative_error(ours.M, t.M), 1e-12) << "M";
    ASSERT_LT(relative_error(ours.C, t.C), 1e-12) << "C";
    ASSERT_LT(relative_error(ours.f, t.f), 1e-12) << "f";
    ASSERT_LT(relative_error(ours.d, t.d), 1e-12) << "d";
    ASSERT_LT(relative_error(ours.g, t.g), 1e-12) << "g";

    // As printed, exactly two things differ (docs/ERRATA.md):
    const auto printed = variant == "full" ? thesis_ch4::full(p, q, qd) : thesis_ch4::spherical(p, q, qd);
    // E1: eq. 4.283, theta row of d_1 has the wrong sign...
    EXPECT_EQ(differing(printed.d, ours.d, 1e-12), (std::vector<std::pair<int, int>>{{base + 1, 0}}));
    // ...which the independent Newton-Euler computation settles: drag is exact under every rule.
    const auto ref = reference::compute(variant, reference::load_parameter_set(model_path(), "ideal"), q, qd);
    EXPECT_LT(std::abs(ours.d[base + 1] - ref.d[base + 1]), 1e-12 * ref.d.cwiseAbs().maxCoeff());
    // E2: eq. 4.227-4.232, the base block of M prints I_S^z where symmetric-shaft (4.33) set
    // I_S^z := I_S^x; with the ideal set's I_S^z != I_S^x only the base block differs.
    for (const auto& [i, j] : differing(printed.M, ours.M, 1e-12)) {
      EXPECT_TRUE(i >= base && i < base + 3 && j >= base && j < base + 3) << "M(" << i << "," << j << ")";
    }
    EXPECT_EQ(differing(printed.C, ours.C, 1e-12).size(), 0u);
    EXPECT_EQ(differing(printed.f, ours.f, 1e-12).size(), 0u);
    EXPECT_EQ(differing(printed.g, ours.g, 1e-12).size(), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, ThesisChapter4, ::testing::Values("spherical", "full"));

// The printed base block of M, read with I_S^z = I_S^x, is ours: so E2 is the symbol, not a
// different mass distribution.
TEST(ThesisChapter4, PrintedBaseBlockWithSymmetricShaftParametersIsOurs) {
  const Derived r = derive_model("spherical", "thesis", "ideal");
  const Evaluator eval(r);
  thesis_ch4::Params p = thesis_params(*r.model);
  p.I_S_z = p.I_S_x;
  for (const State& s : sample_states(*r.model, 20, 7u)) {
    const auto printed = thesis_ch4::spherical(p, to_eigen(s.q), to_eigen(s.qd));
    EXPECT_LT(relative_error(eval(s).M, printed.M), 1e-12);
  }
}

}  // namespace
}  // namespace ttgen::test
