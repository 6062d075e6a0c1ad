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


// ---- Errata (docs/ERRATA.md) ----------------------------------------------------------------

// d/dq of an expression in our symbols: q itself, and its sine and cosine symbols.
ex partial(const ex& e, const Coordinate& c) { return e.diff(c.q) + c.c * e.diff(c.s) - c.s * e.diff(c.c); }

// 3.19 prints dT/dbeta in the alpha row. With the thesis's M (3.54), T = qd' M qd / 2 does not depend
// on alpha but does on beta: the printed row would add -dT/dbeta, an alpha-dot-squared term, to the
// alpha equation, and the thesis's own C qd (3.55) has none there; the alpha partial (zero) gives it.
TEST(ThesisChapter3, Erratum3_19AlphaRowTakesTheAlphaPartial) {
  const Model m = load_model(model_path("twist_tilt"), "quarter", "ideal");
  const Thesis t = thesis_equations(m);
  const auto& q = m.coordinates;
  ex T = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T += t.M[i][j] * q[i].qd * q[j].qd / 2;
  EXPECT_TRUE(trig_canonical(partial(T, q[0]), m).is_zero());
  const ex printed_term = -partial(T, q[1]);
  EXPECT_FALSE(trig_canonical(printed_term, m).is_zero());
  ex Cqd_alpha = 0;
  for (int j = 0; j < 3; ++j) Cqd_alpha += t.C[0][j] * q[j].qd;
  EXPECT_TRUE(Cqd_alpha.expand().coeff(q[0].qd, 2).is_zero());
  EXPECT_FALSE(printed_term.expand().coeff(q[0].qd, 2).is_zero());
}

// 3.43 prints U_P = r^{P/B} . b3 = m_P g0 l_P c_alpha c_beta: the middle is a length (our kinematics:
// l_P c_alpha c_beta), and the thesis's own g (3.57) is the gradient of the weight times it.
TEST(ThesisChapter3, Erratum3_43PotentialCarriesTheWeight) {
  const Derived r = derive_model("quarter", "thesis-ch3", "ideal");
  const Model& m = *r.model;
  const auto P = [&](const char* name) -> ex { return m.parameters.at(name); };
  const auto& q = m.coordinates;
  int propeller = -1;
  for (size_t b = 0; b < m.bodies.size(); ++b)
    if (m.bodies[b].propeller) propeller = static_cast<int>(b);
  ASSERT_GE(propeller, 0);
  const ex height = r.d.kinematics.bodies[static_cast<size_t>(propeller)].p_NB[2];  // r^{P/B} . b3 (B = N)
  const ex length = P("l_P") * q[0].c * q[1].c;
  EXPECT_TRUE(trig_canonical(height - length, m).is_zero()) << height;
  const Thesis t = thesis_equations(m);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(trig_canonical(partial(P("m_P") * P("g0") * height, q[static_cast<size_t>(i)]) - t.g[i], m).is_zero()) << i;
    EXPECT_FALSE(trig_canonical(partial(height, q[static_cast<size_t>(i)]) - t.g[i], m).is_zero()) << i;
  }
}

}  // namespace
}  // namespace ttgen::test
