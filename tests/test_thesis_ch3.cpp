// Chapter 3: with rules thesis-ch3 and the ideal parameters, the derived M, C, C qd, d, g are the
// thesis's eqs. 3.54-3.57 — proved symbolically (trigonometric canonical form, parameters kept as
// symbols) and checked numerically at 100 random states.
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

using GiNaC::ex;

struct Thesis {
  ExMatrix M, C;
  ExVector d, g;
};

// Eqs. 3.54-3.57 transcribed, in our symbols.
Thesis thesis_equations(const Model& m) {
  const auto P = [&](const char* name) -> ex { return m.parameters.at(name); };
  const auto& q = m.coordinates;
  const ex sb = q[1].s, cb = q[1].c, sa = q[0].s, ca = q[0].c;
  const ex ad = q[0].qd, bd = q[1].qd, gd = q[2].qd;
  const ex mPl2 = P("m_P") * GiNaC::pow(P("l_P"), 2);
  Thesis t;
  t.M = {{P("I_A_xx") + P("I_S_xx") + mPl2 * cb * cb, 0, 0}, {0, P("I_S_yy") + mPl2, 0}, {0, 0, P("I_P_zz")}};  // 3.54
  const ex Ct = mPl2 * sb * cb, Cb = P("I_P_zz") * cb;                                                       // 3.55
  t.C = {{-Ct * bd, -Ct * ad + Cb * gd, 0}, {Ct * ad - Cb * gd, 0, 0}, {0, 0, 0}};
  t.d = {P("c_t") * gd * gd * sb, 0, P("c_t") * gd * gd};                                                    // 3.56
  t.g = {-P("m_P") * P("g0") * P("l_P") * sa * cb, -P("m_P") * P("g0") * P("l_P") * ca * sb, 0};             // 3.57
  return t;
}

TEST(ThesisChapter3, QuarterCopterEquationsAreEqs3_54To3_57Symbolically) {
  const Derived r = derive_model("quarter", "thesis-ch3", "ideal");
  const Model& m = *r.model;
  const Equations eq = euler_lagrange_reference(r.d);
  const Thesis t = thesis_equations(m);
  // Eq. 3.56 is written for arm 1's positive spin: there gd |gd| = gd^2.
  const GiNaC::exmap positive_spin = {{GiNaC::abs(m.coordinates[2].qd), m.coordinates[2].qd}};
  const auto same = [&](const ex& ours, const ex& theirs) {
    return trig_canonical((ours.subs(positive_spin) - theirs), m).is_zero();
  };
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(same(eq.M[i][j], t.M[i][j])) << "M(" << i << "," << j << ") = " << eq.M[i][j];
      EXPECT_TRUE(same(eq.C[i][j], t.C[i][j])) << "C(" << i << "," << j << ") = " << eq.C[i][j];
    }
    ex Cqd = 0;
    for (int j = 0; j < 3; ++j) Cqd += t.C[i][j] * m.coordinates[j].qd;
    EXPECT_TRUE(same(eq.Cqd[i], Cqd)) << "Cqd(" << i << ")";
    EXPECT_TRUE(same(eq.d[i], t.d[i])) << "d(" << i << ") = " << eq.d[i];
    EXPECT_TRUE(same(eq.g[i], t.g[i])) << "g(" << i << ") = " << eq.g[i];
    // The thrust line meets all three axes: the derivation itself must produce f = 0.
    EXPECT_TRUE(eq.f[i].is_zero()) << "f(" << i << ") = " << eq.f[i];
  }
}

TEST(ThesisChapter3, QuarterCopterEquationsMatchNumericallyAt100States) {
  const Derived r = derive_model("quarter", "thesis-ch3", "ideal");
  const Model& m = *r.model;
  const Evaluator eval(r);
  const Thesis t = thesis_equations(m);
  const GiNaC::exmap values = m.parameter_values();
  for (const State& s : sample_states(m, 100, 7u)) {
    const Numeric ours = eval(s);
    GiNaC::exmap at = values;
    for (const auto& [name, v] : state_inputs(m, s))
      for (const auto& k : m.coordinates)
        for (const GiNaC::realsymbol* sym : {&k.q, &k.qd, &k.s, &k.c})
          if (sym->get_name() == name) at[*sym] = v;
    const auto num = [&](const ex& e) { return GiNaC::ex_to<GiNaC::numeric>(e.subs(at).evalf()).to_double(); };
    Eigen::Matrix3d M, C;
    Eigen::Vector3d d, g;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        M(i, j) = num(t.M[i][j]);
        C(i, j) = num(t.C[i][j]);
      }
      d[i] = num(t.d[i]);
      g[i] = num(t.g[i]);
    }
    EXPECT_LT(relative_error(ours.M, M), 1e-12);
    EXPECT_LT(relative_error(ours.C, C), 1e-12);
    EXPECT_LT(relative_error(ours.Cqd, Eigen::Vector3d(C * to_eigen(s.qd))), 1e-12);
    EXPECT_LT(relative_error(ours.d, d), 1e-12);
    EXPECT_LT(relative_error(ours.g, g), 1e-12);
  }
}

// The thesis's skew-symmetry result below eq. 3.55, and the checks the derive command reports.
TEST(ThesisChapter3, ChecksHoldForExactAndThesisCh3) {
  for (const char* rules : {"exact", "thesis-ch3"})
    for (const char* params : {"ideal", "cad"}) {
      const Derived r = derive_model("quarter", rules, params, /*checks=*/true);
      EXPECT_TRUE(r.d.checks.M_positive_definite) << rules << "/" << params;
      EXPECT_TRUE(r.d.checks.skew) << rules << "/" << params;
      EXPECT_EQ(r.d.checks.skew_method, "symbolic");
    }
}

}  // namespace
}  // namespace ttgen::test
