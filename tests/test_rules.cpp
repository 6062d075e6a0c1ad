// Each rule does what it says, alone and combined; any subset derives.
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

bool depends_on_angle(const ExMatrix& m, const Coordinate& k) {
  for (const auto& row : m)
    for (const auto& e : row)
      if (e.has(k.s) || e.has(k.c)) return true;
  return false;
}
bool depends_on_angle(const ExVector& v, const Coordinate& k) { return depends_on_angle(ExMatrix{v}, k); }

TEST(Rules, ParsingNamesAndCanonicalOrder) {
  EXPECT_EQ(parse_rule_set("symmetric-shaft,spin-dominant-propeller").name, "thesis-ch3");
  EXPECT_EQ(parse_rule_set("drop-propeller-translation,gyro-dominant-coupling,symmetric-shaft,spin-dominant-propeller").name,
            "thesis");
  EXPECT_EQ(parse_rule_set("averaged-rotor,symmetric-shaft").name, "symmetric-shaft,averaged-rotor");
  EXPECT_EQ(parse_rule_set("thesis-ch3").identifier(), "thesis_ch3");
  EXPECT_THROW(parse_rule_set("spin-dominant"), InputError);
  EXPECT_THROW(parse_rule_set("symmetric-shaft,symmetric-shaft"), InputError);
}

// With averaged-rotor the propeller angles vanish from every equation (gamma cannot be measured
// on the craft); without it, the two-bladed propeller puts them in M and C.
TEST(Rules, AveragedRotorRemovesThePropellerAngles) {
  for (const char* params : {"ideal", "cad"}) {
    const Derived exact = derive_model("spherical", "exact", params);
    const Equations exact_eq = euler_lagrange_reference(exact.d);
    const Derived averaged = derive_model("spherical", "averaged-rotor", params);
    for (const auto& k : exact.model->coordinates) {
      if (!k.fast) continue;
      EXPECT_TRUE(depends_on_angle(exact_eq.M, k)) << k.name << " " << params;
      const Equations eq = euler_lagrange_reference(averaged.d);
      EXPECT_FALSE(depends_on_angle(eq.M, k) || depends_on_angle(eq.C, k) || depends_on_angle(eq.g, k) ||
                   depends_on_angle(eq.f, k) || depends_on_angle(eq.d, k))
          << k.name << " " << params;
    }
  }
}

// The averaged rotor keeps the mean: averaging the exact M over a revolution of gamma1
// (numerically, at fixed other coordinates) gives the averaged-rotor M.
TEST(Rules, AveragedRotorIsTheMeanOverARevolution) {
  const Derived exact = derive_model("quarter", "exact", "cad");
  const Derived averaged = derive_model("quarter", "averaged-rotor", "cad");
  const Evaluator e_exact(exact), e_avg(averaged);
  State s = sample_states(*exact.model, 1, 3u)[0];
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(3, 3);
  const int steps = 64;  // exact for the 2nd harmonics of gamma that M contains
  for (int k = 0; k < steps; ++k) {
    s.q[2] = 2 * M_PI * k / steps;
    mean += e_exact(s).M / steps;
  }
  EXPECT_LT(relative_error(e_avg(s).M, mean), 1e-12);
}

TEST(Rules, SpinDominantPropellerKeepsOnlyTheSpinEnergyAndAddsTheGyroscope) {
  const Derived r = derive_model("spherical", "spin-dominant-propeller", "ideal");
  const Model& m = *r.model;
  const Equations eq = euler_lagrange_reference(r.d);
  for (int i = 0; i < m.size(); ++i) {
    if (!m.coordinates[i].fast) continue;
    EXPECT_TRUE((eq.M[i][i] - m.parameters.at("I_P_zz")).is_zero()) << eq.M[i][i];
    for (int j = 0; j < m.size(); ++j) {
      if (j != i) EXPECT_TRUE(eq.M[i][j].is_zero()) << m.coordinates[i].name << "," << m.coordinates[j].name;
      // The gyroscope acts on the joints above the propeller, never on its own axis.
      EXPECT_TRUE(eq.C[i][j].is_zero() && eq.C[j][i].is_zero()) << m.coordinates[i].name << "," << m.coordinates[j].name;
    }
  }
  // ...and it is there: the twist row carries I_P^z c_beta gd in the tilt column (eq. 3.55).
  const int alpha1 = m.coordinate_index("alpha1"), beta1 = m.coordinate_index("beta1");
  EXPECT_TRUE(eq.C[alpha1][beta1].has(m.coordinates[m.coordinate_index("gamma1")].qd));
}

// gyro-dominant-coupling: every velocity product left in C qd contains a propeller speed.
TEST(Rules, GyroDominantCouplingKeepsOnlyProductsWithAPropellerSpeed) {
  const Derived r = derive_model("spherical", "gyro-dominant-coupling", "ideal");
  const Equations r_eq = euler_lagrange_reference(r.d);
  const Model& m = *r.model;
  GiNaC::exmap slow_only;
  for (const auto& k : m.coordinates)
    if (k.fast) slow_only[k.qd] = 0;
  for (const auto& e : r_eq.Cqd) EXPECT_TRUE(trig_canonical(e.subs(slow_only), m).is_zero());
  // ...while the exact model has such products.
  const Derived exact = derive_model("spherical", "exact", "ideal");
  const Equations exact_eq = euler_lagrange_reference(exact.d);
  bool any = false;
  for (const auto& e : exact_eq.Cqd) any = any || !trig_canonical(e.subs(slow_only), m).is_zero();
  EXPECT_TRUE(any);
}

// symmetric-shaft: I_S^z gone, and I_S^x in its place: M is the exact M with I_S^z := I_S^x.
TEST(Rules, SymmetricShaftReplacesIszzByIsxx) {
  const Derived r = derive_model("spherical", "symmetric-shaft", "cad");
  const Equations r_eq = euler_lagrange_reference(r.d);
  const Derived exact = derive_model("spherical", "exact", "cad");
  const Equations exact_eq = euler_lagrange_reference(exact.d);
  const GiNaC::realsymbol& I_S_zz = r.model->parameters.at("I_S_zz");
  const GiNaC::realsymbol& I_S_xx = r.model->parameters.at("I_S_xx");
  const GiNaC::realsymbol& I_S_zz_exact = exact.model->parameters.at("I_S_zz");
  const GiNaC::realsymbol& I_S_xx_exact = exact.model->parameters.at("I_S_xx");
  const int n = r.model->size();
  int entries_with_I_S_zz = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const GiNaC::ex& e = r_eq.M[i][j];
      EXPECT_FALSE(e.has(I_S_zz));
      const GiNaC::ex& x = exact_eq.M[i][j];
      if (!x.has(I_S_zz_exact)) continue;
      ++entries_with_I_S_zz;
      // The two derivations have their own symbols: compare in the exact one's.
      GiNaC::exmap to_exact;
      for (const auto& [name, sym] : r.model->parameters) to_exact[sym] = exact.model->parameters.at(name);
      for (size_t k = 0; k < r.model->coordinates.size(); ++k) {
        const auto &a = r.model->coordinates[k], &b = exact.model->coordinates[k];
        to_exact[a.q] = b.q, to_exact[a.qd] = b.qd, to_exact[a.s] = b.s, to_exact[a.c] = b.c;
      }
      const GiNaC::ex diff = e.subs(to_exact) - x.subs(I_S_zz_exact == I_S_xx_exact);
      EXPECT_TRUE(trig_canonical(diff, *exact.model).is_zero()) << "M(" << i << "," << j << ")";
    }
  EXPECT_GT(entries_with_I_S_zz, 0);  // the rule had something to replace
}

// drop-propeller-translation: the propellers' mass still moves with the base (eq. 5.17) but
// their motion relative to it is gone: in the ideal set, M's translational block is m_total E
// and its translation-rotation coupling vanishes (arcs and shafts cancel in pairs, 5.10-5.12).
TEST(Rules, DropPropellerTranslationKeepsThePropellerMassInTranslation) {
  const Derived r = derive_model("full", "drop-propeller-translation", "ideal");
  const Equations r_eq = euler_lagrange_reference(r.d);
  const Model& m = *r.model;
  const auto P = [&](const char* n) -> GiNaC::ex { return m.parameters.at(n); };
  const GiNaC::ex total = P("m_B") + 4 * (P("m_A") + P("m_S") + P("m_P"));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < m.size(); ++j)
      EXPECT_TRUE(trig_canonical(r_eq.M[i][j] - (i == j ? total : GiNaC::ex(0)), m).is_zero())
          << "M(" << i << "," << j << ") = " << r_eq.M[i][j];
  // Exact: the propellers' relative motion couples translation and rotation.
  const Derived exact = derive_model("full", "exact", "ideal");
  const Equations exact_eq = euler_lagrange_reference(exact.d);
  bool coupled = false;
  for (int j = 3; j < m.size(); ++j) coupled = coupled || !exact_eq.M[0][j].is_zero();
  EXPECT_TRUE(coupled);
}

// Every subset of the five rules derives, for the quarter copter, with M positive definite.
TEST(Rules, EverySubsetDerives) {
  const auto& rules = all_rules();
  for (unsigned mask = 1; mask < (1u << rules.size()); ++mask) {
    std::string list;
    for (size_t k = 0; k < rules.size(); ++k)
      if (mask & (1u << k)) list += (list.empty() ? "" : ",") + std::string(rules[k].name);
    const Derived r = derive_model("quarter", list, "cad", /*checks=*/true);
    EXPECT_TRUE(r.d.checks.M_positive_definite) << list;
    // Without gyro-dominant-coupling, every rule set keeps Mdot - 2C skew.
    if (!parse_rule_set(list).has(Rule::GyroDominantCoupling)) EXPECT_TRUE(r.d.checks.skew) << list;
  }
}

}  // namespace
}  // namespace ttgen::test
