#include "polynomial.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ttgen {

using GiNaC::is_a;
using GiNaC::is_exactly_a;
using GiNaC::numeric;

namespace {

std::string name_of(const ex& v) {
  if (is_a<GiNaC::symbol>(v)) return GiNaC::ex_to<GiNaC::symbol>(v).get_name();
  std::ostringstream s;
  s << v;
  return s.str();
}

// Splits a factor into base^exponent with an integer exponent (a power with another exponent,
// such as sqrt(3), is a base of its own).
std::pair<ex, int> base_and_exponent(const ex& f) {
  if (is_exactly_a<GiNaC::power>(f) && is_exactly_a<numeric>(f.op(1)) && GiNaC::ex_to<numeric>(f.op(1)).is_integer())
    return {f.op(0), GiNaC::ex_to<numeric>(f.op(1)).to_int()};
  return {f, 1};
}

template <typename F>
void for_each_factor(const ex& term, F&& f) {
  if (is_exactly_a<GiNaC::mul>(term))
    for (size_t i = 0; i < term.nops(); ++i) f(term.op(i));
  else
    f(term);
}

template <typename F>
void for_each_term(const ex& e, F&& f) {
  if (is_exactly_a<GiNaC::add>(e))
    for (size_t i = 0; i < e.nops(); ++i) f(e.op(i));
  else if (!e.is_zero())
    f(e);
}

}  // namespace

// --- PolynomialSum -------------------------------------------------------------------------------

PolynomialSum::PolynomialSum(const Ring& ring) : width_(ring.size()), cosines_(&ring.cosines_) {}

void PolynomialSum::push(const int8_t* exponents, const numeric& coefficient) {
  // c^k with k >= 2 becomes c^(k-2) (1 - s^2): the trig-canonical form, one cosine at a time.
  for (const auto& [c, s] : *cosines_)
    if (exponents[c] >= 2) {
      std::vector<int8_t> m(exponents, exponents + width_);
      m[c] = static_cast<int8_t>(m[c] - 2);
      push(m.data(), coefficient);
      m[s] = static_cast<int8_t>(m[s] + 2);
      push(m.data(), -coefficient);
      return;
    }
  exponents_.insert(exponents_.end(), exponents, exponents + width_);
  coefficients_.push_back(coefficient);
}

void PolynomialSum::add(const Polynomial& p, const numeric& scale, int variable) {
  const size_t begin = coefficients_.size();
  exponents_.insert(exponents_.end(), p.exponents_.begin(), p.exponents_.end());
  for (const numeric& c : p.coefficients_) coefficients_.push_back(scale * c);
  if (variable >= 0)
    for (size_t t = begin; t < coefficients_.size(); ++t) {
      int8_t& k = exponents_[t * width_ + variable];
      if (k >= 100) throw std::logic_error("exponent out of range in a polynomial sum");
      ++k;
    }
}

Polynomial PolynomialSum::finish() {
  const size_t n = coefficients_.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  const int8_t* e = exponents_.data();
  const size_t w = width_;
  // Equal monomials in the order they were added, so that they are summed the same in every run.
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const int c = std::memcmp(e + a * w, e + b * w, w);
    return c != 0 ? c < 0 : a < b;
  });
  Polynomial p;
  for (size_t i = 0; i < n;) {
    numeric sum = coefficients_[order[i]];
    size_t j = i + 1;
    for (; j < n && std::memcmp(e + order[i] * w, e + order[j] * w, w) == 0; ++j) sum += coefficients_[order[j]];
    if (!sum.is_zero()) {
      p.exponents_.insert(p.exponents_.end(), e + order[i] * w, e + order[i] * w + w);
      p.coefficients_.push_back(sum);
    }
    i = j;
  }
  exponents_.clear();
  coefficients_.clear();
  return p;
}

// --- Ring ----------------------------------------------------------------------------------------

Ring::Ring(const Model& model, const std::vector<const ex*>& expressions) {
  std::vector<ex> coordinate_symbols;  // q, s, c of every coordinate: not allowed inside a variable
  for (const auto& k : model.coordinates) coordinate_symbols.insert(coordinate_symbols.end(), {k.q, k.s, k.c});
  std::set<ex, GiNaC::ex_is_less> found;
  for (const auto& k : model.coordinates) {
    found.insert(k.qd);
    if (k.type == JointType::Prismatic) found.insert(k.q);
    else found.insert({k.s, k.c});
  }
  for (const ex* e : expressions)
    for_each_term(*e, [&](const ex& term) {
      for_each_factor(term, [&](const ex& f) {
        if (!is_exactly_a<numeric>(f)) found.insert(base_and_exponent(f).first);
      });
    });
  std::vector<std::pair<std::string, ex>> named;
  for (const ex& v : found) named.emplace_back(name_of(v), v);
  std::sort(named.begin(), named.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (size_t i = 0; i < named.size(); ++i) {
    if (i > 0 && named[i].first == named[i - 1].first)
      throw std::logic_error("two different symbols are both named '" + named[i].first + "'");
    if (!is_a<GiNaC::symbol>(named[i].second))
      for (const ex& q : coordinate_symbols)
        if (named[i].second.has(q)) throw std::logic_error("not a polynomial in the coordinates: " + named[i].first);
    index_.emplace(named[i].second, static_cast<int>(i));
    variables_.push_back(named[i].second);
  }
  for (const auto& k : model.coordinates)
    if (k.type == JointType::Revolute) cosines_.emplace_back(variable(k.c), variable(k.s));
}

int Ring::variable(const ex& symbol) const {
  const auto it = index_.find(symbol);
  return it == index_.end() ? -1 : it->second;
}

Polynomial Ring::from_ex(const ex& e) const {
  PolynomialSum sum(*this);
  std::vector<int8_t> exponents(size());
  const ex expanded = e.expand();
  for_each_term(expanded, [&](const ex& term) {
    std::fill(exponents.begin(), exponents.end(), 0);
    numeric coefficient(1);
    for_each_factor(term, [&](const ex& f) {
      if (is_exactly_a<numeric>(f)) {
        coefficient *= GiNaC::ex_to<numeric>(f);
        return;
      }
      const auto [base, k] = base_and_exponent(f);
      const int v = variable(base);
      if (v < 0) throw std::logic_error("a factor outside the polynomial ring: " + name_of(base));
      const int total = exponents[v] + k;
      if (total > 100 || total < -100) throw std::logic_error("exponent out of range: " + name_of(base));
      exponents[v] = static_cast<int8_t>(total);
    });
    sum.push(exponents.data(), coefficient);
  });
  return sum.finish();
}

ex Ring::to_ex(const Polynomial& p) const {
  GiNaC::exvector terms;
  terms.reserve(p.size());
  const size_t w = size();
  for (size_t t = 0; t < p.size(); ++t) {
    GiNaC::exvector factors;
    factors.push_back(p.coefficients_[t]);
    for (size_t v = 0; v < w; ++v)
      if (const int k = p.exponents_[t * w + v]) factors.push_back(k == 1 ? variables_[v] : GiNaC::pow(variables_[v], k));
    terms.push_back(GiNaC::mul(factors));
  }
  // A sum of monomials is expanded: flagged so, a later expand() returns at once instead of
  // walking it again (the flag GiNaC's own expand() sets).
  const ex sum = GiNaC::add(terms);
  GiNaC::ex_to<GiNaC::basic>(sum).setflag(GiNaC::status_flags::expanded);
  return sum;
}

bool Ring::depends_on(const Polynomial& p, const Coordinate& k) const {
  const size_t w = size();
  for (const ex& symbol : {ex(k.q), ex(k.s), ex(k.c)}) {
    const int v = variable(symbol);
    if (v < 0) continue;
    for (size_t t = 0; t < p.size(); ++t)
      if (p.exponents_[t * w + v] != 0) return true;
  }
  return false;
}

Polynomial Ring::d_dq(const Polynomial& p, const Coordinate& k) const {
  PolynomialSum sum(*this);
  const size_t w = size();
  std::vector<int8_t> m(w);
  const auto push = [&](size_t t, int v, int dv, int u, int du, const numeric& factor) {
    std::copy_n(p.exponents_.begin() + t * w, w, m.begin());
    m[v] = static_cast<int8_t>(m[v] + dv);
    if (u >= 0) m[u] = static_cast<int8_t>(m[u] + du);
    sum.push(m.data(), factor * p.coefficients_[t]);
  };
  if (k.type == JointType::Prismatic) {
    const int q = variable(k.q);
    for (size_t t = 0; t < p.size(); ++t)
      if (const int a = p.exponents_[t * w + q]) push(t, q, -1, -1, 0, numeric(a));
    return sum.finish();
  }
  // d(s^a c^b)/dq = a s^(a-1) c^(b+1) - b s^(a+1) c^(b-1); push reduces c^2 to 1 - s^2.
  const int s = variable(k.s), c = variable(k.c);
  for (size_t t = 0; t < p.size(); ++t) {
    const int a = p.exponents_[t * w + s], b = p.exponents_[t * w + c];
    if (a != 0) push(t, s, -1, c, +1, numeric(a));
    if (b != 0) push(t, s, +1, c, -1, numeric(-b));
  }
  return sum.finish();
}

}  // namespace ttgen
