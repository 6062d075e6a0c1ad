// Stage 4's polynomial arithmetic (derive/polynomial.hpp) against GiNaC: the same derivatives, the
// same canonical form, the same Christoffel matrix as the expression-tree computation it replaced.
#include "polynomial.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

using GiNaC::ex;

bool same(const ex& a, const ex& b, const Model& m) { return trig_canonical(a - b, m).is_zero(); }

const Coordinate& coordinate(const Model& m, const std::string& name) {
  for (const auto& k : m.coordinates)
    if (k.name == name) return k;
  throw std::logic_error("no coordinate " + name);
}

TEST(Polynomial, FromExIsTrigCanonical) {
  const Model m = load_model(model_path(), "spherical", "ideal");
  const Coordinate& psi = coordinate(m, "psi");
  const Coordinate& beta = coordinate(m, "beta1");
  const ex e = GiNaC::pow(psi.c, 3) * beta.s + GiNaC::pow(psi.c, 2) * GiNaC::pow(beta.c, 4) + psi.qd * psi.s;
  const Ring ring(m, {&e});
  const ex converted = ring.to_ex(ring.from_ex(e));
  EXPECT_TRUE(same(converted, e, m));
  EXPECT_TRUE((converted - trig_canonical(e, m)).expand().is_zero()) << converted;
  // s^2 + c^2 - 1 is the zero polynomial.
  const ex one = GiNaC::pow(psi.s, 2) + GiNaC::pow(psi.c, 2) - 1;
  EXPECT_TRUE(Ring(m, {&one}).from_ex(one).is_zero());
}

TEST(Polynomial, DerivativesEqualGiNaCs) {
  const Model m = load_model(model_path(), "spherical", "cad");
  const Derivation d = derive(m, parse_rule_set("exact"), false);
  const Equations eq = euler_lagrange_reference(d);
  std::vector<const ex*> entries;
  for (const auto& row : eq.M)
    for (const ex& e : row) entries.push_back(&e);
  const Ring ring(m, entries);
  int nonzero = 0;
  for (const auto& row : eq.M)
    for (const ex& e : row)
      for (const auto& k : m.coordinates) {
        const ex ours = ring.to_ex(ring.d_dq(ring.from_ex(e), k));
        const ex theirs = trig_canonical(d_dq(e, k), m);
        EXPECT_TRUE((ours - theirs).expand().is_zero()) << k.name;
        nonzero += !theirs.is_zero();
      }
  EXPECT_GT(nonzero, 50);  // the comparison is not between zeros
}

TEST(Polynomial, PrismaticDerivative) {
  const Model m = load_model(model_path(), "full", "ideal");
  const Coordinate& x = coordinate(m, "x");
  const Coordinate& theta = coordinate(m, "theta");
  const ex e = GiNaC::pow(x.q, 3) * theta.s + x.q * theta.c;
  const Ring ring(m, {&e});
  EXPECT_TRUE((ring.to_ex(ring.d_dq(ring.from_ex(e), x)) - (3 * GiNaC::pow(x.q, 2) * theta.s + theta.c)).expand().is_zero());
}

// The Christoffel matrix of stage 4 equals the sums written out on GiNaC expressions.
TEST(Polynomial, ChristoffelMatrixEqualsTheExpressionTreeSums) {
  const Model m = load_model(model_path(), "spherical", "cad");
  const Derivation d = derive(m, parse_rule_set("exact"), false);
  const Equations eq = euler_lagrange_reference(d);
  const int n = m.size();
  const auto& M = eq.M;
  int nonzero = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      ex c = 0;
      for (int k = 0; k < n; ++k) {
        const auto& q = m.coordinates;
        c += (d_dq(M[i][j], q[k]) + d_dq(M[i][k], q[j]) - d_dq(M[j][k], q[i])) / 2 * q[k].qd;
      }
      EXPECT_TRUE(same(eq.C[i][j], c, m)) << i << "," << j;
      nonzero += !eq.C[i][j].is_zero();
    }
  EXPECT_GT(nonzero, 20);
}

// Terms added in another order give the same polynomial, term for term.
TEST(Polynomial, OrderOfAdditionDoesNotMatter) {
  const Model m = load_model(model_path(), "spherical", "ideal");
  const Coordinate& psi = coordinate(m, "psi");
  const Coordinate& alpha = coordinate(m, "alpha1");
  const ex a = psi.s * alpha.c + GiNaC::numeric(1, 3) * psi.qd, b = 2 * psi.s * alpha.c - alpha.qd;
  const Ring ring(m, {&a, &b});
  const Polynomial pa = ring.from_ex(a), pb = ring.from_ex(b);
  PolynomialSum ab(ring), ba(ring);
  ab.add(pa, GiNaC::numeric(1));
  ab.add(pb, GiNaC::numeric(-1, 2), ring.variable(psi.qd));
  ba.add(pb, GiNaC::numeric(-1, 2), ring.variable(psi.qd));
  ba.add(pa, GiNaC::numeric(1));
  const ex x = ring.to_ex(ab.finish()), y = ring.to_ex(ba.finish());
  EXPECT_TRUE(x.is_equal(y));
  EXPECT_TRUE((x - (a - b * psi.qd / 2)).expand().is_zero()) << x;
}

TEST(Polynomial, RefusesWhatIsNotAPolynomialInTheCoordinates) {
  const Model m = load_model(model_path(), "spherical", "ideal");
  const Coordinate& psi = coordinate(m, "psi");
  const ex inside = GiNaC::exp(psi.s);  // a coordinate inside a function
  EXPECT_THROW(Ring(m, {&inside}), std::logic_error);
  const ex speed_only = GiNaC::abs(psi.qd) * psi.s;  // |qd| has no coordinate: a variable
  const Ring ring(m, {&speed_only});
  EXPECT_TRUE((ring.to_ex(ring.from_ex(speed_only)) - speed_only).is_zero());
  const ex outside = psi.s * GiNaC::symbol("not_in_the_ring");
  EXPECT_THROW(ring.from_ex(outside), std::logic_error);
}

}  // namespace
}  // namespace ttgen::test
