// Sparse polynomials for the sums of stage 4. The Christoffel symbols and C qd only differentiate
// M, scale, multiply by a speed and add: on expanded GiNaC expressions each of those re-sorts and
// re-expands whole trees, here each is a pass over flat arrays of exponents. The coefficients stay
// exact (GiNaC numerics), so the expressions converted back are the ones GiNaC would have built.
//
// A Ring fixes the variables, ordered by name so that every run sums in the same order. A
// variable is a symbol, or a factor that is not one but has no coordinate in it (abs(qd), sqrt(3)).
#pragma once

#include "model.hpp"

#include <cstdint>

namespace ttgen {

class Ring;

// Terms sorted by their exponent vectors; no two alike, no zero coefficient.
class Polynomial {
 public:
  size_t size() const { return coefficients_.size(); }
  bool is_zero() const { return coefficients_.empty(); }

 private:
  friend class Ring;
  friend class PolynomialSum;
  std::vector<int8_t> exponents_;  // size() rows of Ring::size() exponents
  std::vector<GiNaC::numeric> coefficients_;
};

// Terms added in any order, merged into a Polynomial at the end.
class PolynomialSum {
 public:
  explicit PolynomialSum(const Ring& ring);
  // += scale * p * variable (variable < 0: no variable)
  void add(const Polynomial& p, const GiNaC::numeric& scale, int variable = -1);
  Polynomial finish();

 private:
  friend class Ring;
  void push(const int8_t* exponents, const GiNaC::numeric& coefficient);
  size_t width_;
  const std::vector<std::pair<int, int>>* cosines_;
  std::vector<int8_t> exponents_;
  std::vector<GiNaC::numeric> coefficients_;
};

class Ring {
 public:
  // The variables of the expressions and the model's speeds.
  Ring(const Model& model, const std::vector<const ex*>& expressions);

  size_t size() const { return variables_.size(); }
  int variable(const ex& symbol) const;  // -1 if not one

  // e expanded into trig-canonical form (as trig_canonical); throws std::logic_error for a factor
  // that is not a variable.
  Polynomial from_ex(const ex& e) const;
  ex to_ex(const Polynomial& p) const;

  // d p / d q_k (angles through s, c), trig-canonical.
  Polynomial d_dq(const Polynomial& p, const Coordinate& k) const;
  bool depends_on(const Polynomial& p, const Coordinate& k) const;

 private:
  friend class PolynomialSum;
  std::vector<ex> variables_;
  std::map<ex, int, GiNaC::ex_is_less> index_;
  std::vector<std::pair<int, int>> cosines_;  // (variable of c, variable of s) per angle
};

}  // namespace ttgen
