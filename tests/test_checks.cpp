// The structural checks (derive/checks.hpp) on fixtures with known answers: each verdict is shown
// to fail where it should, and the attribution of a skew residual to the terms
// gyro-dominant-coupling dropped is shown to tell dropped terms from any other error.
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

std::vector<std::pair<int, GiNaC::ex>> entries(const ExMatrix& m) {
  std::vector<std::pair<int, GiNaC::ex>> e;
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t j = 0; j < m.size(); ++j) e.emplace_back(static_cast<int>(i * m.size() + j), m[i][j]);
  return e;
}

// The double pendulum's exact equations (the Euler-Lagrange reference, whose entries can be
// edited), whose Mdot - 2C is skew (2 DOF: settled symbolically).
struct Fixture {
  Derived r = derive_model("two_links", "exact", "offset", false, "double_pendulum");
  Equations eq = euler_lagrange_reference(r.d);
  int n = r.model->size();

  CheckReport check() const {
    std::vector<std::pair<int, GiNaC::ex>> M_upper, C;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (j >= i) M_upper.emplace_back(i * n + j, eq.M[i][j]);
        C.emplace_back(i * n + j, eq.C[i][j]);
      }
    const GiNaC::exmap values = r.model->parameter_values();
    const Program M(M_upper, values), C_baked(C, values), M_symbolic(M_upper), C_symbolic(C),
        dropped(entries(eq.C_dropped), values);
    return run_checks(*r.model, {&M, &C_baked, &M_symbolic, &C_symbolic, &dropped});
  }
};

// The derivation's own programs (the tree passes) pass, proved symbolically on a small model and
// numerically on a deep one.
TEST(Checks, TreeProgramsPass) {
  const Derived small = derive_model("two_links", "exact", "offset", true, "double_pendulum");
  EXPECT_TRUE(small.d.checks.skew);
  EXPECT_EQ(small.d.checks.skew_method, "symbolic");
  const Derived deep = derive_model("full", "exact", "cad", true);
  EXPECT_TRUE(deep.d.checks.M_positive_definite);
  EXPECT_TRUE(deep.d.checks.skew);
  EXPECT_EQ(deep.d.checks.skew_method, "numeric, 20 states");
  EXPECT_LT(deep.d.checks.skew_residual, 2e-14);  // measured 1.8e-15
}

TEST(Checks, ExactPendulumPasses) {
  const CheckReport c = Fixture().check();
  EXPECT_TRUE(c.M_positive_definite);
  EXPECT_GT(c.M_min_eigenvalue, 0.0);
  EXPECT_TRUE(c.skew);
  EXPECT_EQ(c.skew_method, "symbolic");
  EXPECT_LT(c.skew_residual, 1e-14);  // measured 8.6e-16
}

// M with a negative eigenvalue: the first link's inertia term with its sign flipped.
TEST(Checks, NonPositiveDefiniteMassMatrixFails) {
  Fixture f;
  f.eq.M[0][0] = -f.eq.M[0][0];
  const CheckReport c = f.check();
  EXPECT_FALSE(c.M_positive_definite);
  EXPECT_LT(c.M_min_eigenvalue, 0.0);
}

// C doubled: Mdot - 4C is not skew, and nothing was dropped to explain it. (C^T in place of C
// would pass: the symmetric part 2 Mdot - 2 (C + C^T) does not see a transposition.)
TEST(Checks, NonSkewCoriolisFailsUnattributed) {
  Fixture f;
  for (auto& row : f.eq.C)
    for (auto& e : row) e = 2 * e;
  const CheckReport c = f.check();
  EXPECT_FALSE(c.skew);
  EXPECT_EQ(c.skew_method, "symbolic");
  EXPECT_GT(c.skew_residual, 0.1);
  EXPECT_FALSE(c.residual_from_dropped_terms);
  EXPECT_FALSE(c.skew_worst_entry.empty());
}

// The Coriolis terms of q2's speed moved from C to C_dropped, as gyro-dominant-coupling does: the
// residual is exactly twice the symmetric part of what was dropped, and the largest entry is named.
TEST(Checks, DroppedTermsAreNamedAsTheResidualsOrigin) {
  Fixture f;
  for (int i = 0; i < f.n; ++i)
    for (int j = 0; j < f.n; ++j) {
      f.eq.C_dropped[i][j] = f.eq.C[i][j];
      f.eq.C[i][j] = 0;
    }
  const CheckReport c = f.check();
  EXPECT_FALSE(c.skew);
  EXPECT_TRUE(c.residual_from_dropped_terms);
  // Mdot's only entry is (q1, q1), so the symmetric part 2 Mdot is largest there.
  EXPECT_EQ(c.skew_worst_entry, "q1,q1");
  // Dropped terms that do not account for the whole residual are not named as its origin.
  f.eq.C_dropped[0][0] = 2 * f.eq.C_dropped[0][0];
  EXPECT_FALSE(f.check().residual_from_dropped_terms);
}

// Above 6 DOF the verdict is numeric: the same fixture on the 15-DOF copter.
TEST(Checks, NumericVerdictFailsForANonSkewCoriolisMatrix) {
  Derived r = derive_model("spherical", "thesis-ch3", "ideal");
  Equations eq = euler_lagrange_reference(r.d);
  const int n = r.model->size();
  const GiNaC::exmap values = r.model->parameter_values();
  const auto programs = [&] {
    std::vector<std::pair<int, GiNaC::ex>> M_upper, C;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (j >= i) M_upper.emplace_back(i * n + j, eq.M[i][j]);
        C.emplace_back(i * n + j, eq.C[i][j]);
      }
    return std::make_pair(Program(M_upper, values), Program(C, values));
  };
  auto [M0, C0] = programs();
  const Program dropped(entries(eq.C_dropped), values);
  const CheckReport good = run_checks(*r.model, {&M0, &C0, nullptr, nullptr, &dropped});
  EXPECT_TRUE(good.skew);
  EXPECT_EQ(good.skew_method, "numeric, 20 states");
  eq.C[0][1] = eq.C[0][1] + 2 * eq.C[0][1];  // (psi, theta) tripled
  auto [M1, C1] = programs();
  const CheckReport bad = run_checks(*r.model, {&M1, &C1, nullptr, nullptr, &dropped});
  EXPECT_FALSE(bad.skew);
  EXPECT_FALSE(bad.residual_from_dropped_terms);
}

}  // namespace
}  // namespace ttgen::test
