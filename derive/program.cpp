#include "program.hpp"

#include "model.hpp"
#include "progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <tuple>
#include <set>
#include <stdexcept>

namespace ttgen {

using namespace GiNaC;

namespace {

uint64_t mix(uint64_t h, uint64_t v) {  // splitmix64-style combination
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  h ^= h >> 31;
  h *= 0xbf58476d1ce4e5b9ULL;
  return h ^ (h >> 29);
}

uint64_t text_hash(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

}  // namespace

Program::Program(const std::vector<std::pair<int, ex>>& outputs, const GiNaC::exmap& constants)
    : Program({}, outputs, constants) {}

Program::Program(const std::vector<Definition>& definitions, const std::vector<std::pair<int, ex>>& outputs,
                 const GiNaC::exmap& constants) {
  std::map<std::string, numeric> values;
  for (const auto& [symbol, value] : constants) values.emplace(ex_to<GiNaC::symbol>(symbol).get_name(), ex_to<numeric>(value));
  const long total = static_cast<long>(definitions.size());
  long done = 0;
  for (const auto& [symbol, value] : definitions) {
    if (++done % 64 == 0) progress::step(done, total, "definition");
    int node = value.is_zero() ? -1 : polynomial_node(value, values);
    if (node < 0) {  // zero once the constants are folded in
      ProgramNode zero{ProgramNode::Op::Const};
      node = add_node(zero);
    }
    if (!defined_.emplace(symbol.get_name(), node).second)
      throw std::logic_error("intermediate '" + symbol.get_name() + "' defined twice");
  }
  std::vector<ProgramOutput> raw_outputs;
  for (const auto& [index, e] : outputs) {
    if (e.is_zero()) continue;
    const int node = polynomial_node(e, values);
    if (node >= 0) raw_outputs.push_back({index, node, 1});
  }
  std::vector<ProgramNode> raw = std::move(nodes_);
  nodes_.clear();
  defined_.clear();
  finish(std::move(raw), raw_outputs);
}

Program Program::combine(const std::vector<Sum>& outputs) {
  // The programs' nodes one after the other (already normalized: they carry their signs), then
  // one sum node per output of several terms; finish() shares what the programs have in common.
  std::vector<ProgramNode> raw;
  std::map<const Program*, int> offset;
  for (const auto& o : outputs)
    for (const auto& [program, index] : o.terms) {
      if (offset.count(program)) continue;
      offset[program] = static_cast<int>(raw.size());
      for (ProgramNode n : program->nodes_) {
        for (int& a : n.args) a += offset[program];
        raw.push_back(std::move(n));
      }
    }
  std::vector<ProgramOutput> raw_outputs;
  for (const auto& o : outputs) {
    std::vector<std::pair<int, int>> terms;  // (raw node, sign)
    for (const auto& [program, index] : o.terms)
      for (const auto& po : program->outputs_)
        if (po.index == index) terms.emplace_back(offset[program] + po.node, po.sign);
    if (terms.empty()) continue;
    if (terms.size() == 1) {
      raw_outputs.push_back({o.index, terms[0].first, terms[0].second});
      continue;
    }
    ProgramNode sum{ProgramNode::Op::Add};
    for (const auto& [node, sign] : terms) {
      sum.args.push_back(node);
      sum.signs.push_back(sign);
    }
    raw.push_back(std::move(sum));
    raw_outputs.push_back({o.index, static_cast<int>(raw.size()) - 1, 1});
  }
  Program p;
  p.finish(std::move(raw), raw_outputs);
  return p;
}

void Program::finish(std::vector<ProgramNode> raw, const std::vector<ProgramOutput>& raw_outputs) {
  nodes_.clear();
  outputs_.clear();

  // GiNaC orders the operands of sums and products by hash values that change from run to run
  // (they start from type_info addresses), and with the order it picks which sign a sum
  // carries ((a - b) or -(b - a)). Normalize both with a structural hash of our own: operands
  // sorted by it, every sum's first operand positive, all signs moved into the sums and outputs.
  // The same input then gives the same program byte for byte, and (a - b), (b - a) share a node.
  std::vector<int> norm(raw.size()), sign(raw.size());
  std::vector<uint64_t> hash;
  std::map<std::tuple<int, uint64_t, std::string, int, std::vector<int>, std::vector<int>>, int> unique;
  const auto intern = [&](ProgramNode n) {
    uint64_t bits;
    std::memcpy(&bits, &n.value, sizeof bits);
    auto key = std::make_tuple(static_cast<int>(n.op), bits, n.name, n.exponent, n.args, n.signs);
    if (const auto it = unique.find(key); it != unique.end()) return it->second;
    uint64_t h = mix(mix(static_cast<uint64_t>(n.op) + 1, static_cast<uint64_t>(n.exponent)), bits);
    h = mix(h, text_hash(n.name));
    for (size_t k = 0; k < n.args.size(); ++k) h = mix(mix(h, hash[n.args[k]]), n.signs.empty() ? 0 : n.signs[k] + 2);
    nodes_.push_back(std::move(n));
    hash.push_back(h);
    const int id = static_cast<int>(nodes_.size()) - 1;
    unique.emplace(std::move(key), id);
    return id;
  };
  const auto by_hash = [&](std::vector<std::pair<int, int>>& operands) {  // (node, sign)
    std::sort(operands.begin(), operands.end(), [&](const auto& a, const auto& b) {
      const ProgramNode &na = nodes_[a.first], &nb = nodes_[b.first];
      const bool ia = na.op != ProgramNode::Op::Input, ib = nb.op != ProgramNode::Op::Input;
      return std::tie(ia, na.name, hash[a.first], a.second) < std::tie(ib, nb.name, hash[b.first], b.second);
    });
  };
  for (size_t i = 0; i < raw.size(); ++i) {
    ProgramNode n = raw[i];
    int s = 1;
    std::vector<std::pair<int, int>> operands;
    for (size_t k = 0; k < n.args.size(); ++k)  // a normalized sum's operand carries its own sign
      operands.emplace_back(norm[n.args[k]], sign[n.args[k]] * (n.signs.empty() ? 1 : n.signs[k]));
    switch (n.op) {
      case ProgramNode::Op::Const:
        s = n.value < 0 ? -1 : 1;
        n.value = std::abs(n.value);
        break;
      case ProgramNode::Op::Input: break;
      case ProgramNode::Op::Mul:
        for (const auto& o : operands) s *= o.second;
        if (n.value < 0) s = -s;
        n.value = std::abs(n.value);
        by_hash(operands);
        n.args.clear();
        for (const auto& o : operands) n.args.push_back(o.first);
        break;
      case ProgramNode::Op::Pow:
        s = (operands[0].second < 0 && (n.exponent % 2 != 0)) ? -1 : 1;
        n.args = {operands[0].first};
        break;
      case ProgramNode::Op::Abs: n.args = {operands[0].first}; break;
      case ProgramNode::Op::Add:
        by_hash(operands);
        if (operands[0].second < 0) {
          s = -1;
          for (auto& o : operands) o.second = -o.second;
        }
        n.args.clear();
        n.signs.clear();
        for (const auto& o : operands) {
          n.args.push_back(o.first);
          n.signs.push_back(o.second);
        }
        break;
    }
    norm[i] = intern(std::move(n));
    sign[i] = s;
  }

  // Renumber depth-first from the outputs (operands before their users): deterministic ids.
  std::vector<int> new_id(nodes_.size(), -1);
  std::vector<ProgramNode> ordered;
  std::function<int(int)> visit = [&](int i) {
    if (new_id[i] >= 0) return new_id[i];
    ProgramNode n = nodes_[i];
    for (int& a : n.args) a = visit(a);
    n.uses = 0;
    ordered.push_back(n);
    return new_id[i] = static_cast<int>(ordered.size()) - 1;
  };
  for (const auto& o : raw_outputs) outputs_.push_back({o.index, visit(norm[o.node]), o.sign * sign[o.node]});
  nodes_ = std::move(ordered);
  for (const auto& n : nodes_)
    for (int a : n.args) ++nodes_[a].uses;
  for (const auto& o : outputs_) ++nodes_[o.node].uses;
}

int Program::add_node(ProgramNode n) {
  nodes_.push_back(std::move(n));
  return static_cast<int>(nodes_.size()) - 1;
}

namespace {

// The value of a subexpression without symbols (sqrt(3)/2 from a 60 degree mount, cos(37 Pi/180)),
// folded into the coefficients as a number; empty for anything that depends on a symbol.
std::optional<numeric> constant_value(const ex& e) {
  if (is_exactly_a<numeric>(e)) return ex_to<numeric>(e);
  const ex v = e.evalf();
  if (!is_a<numeric>(v)) return std::nullopt;
  if (!ex_to<numeric>(v).is_real()) throw std::logic_error("complex-valued constant in an equation");
  return ex_to<numeric>(v);
}

std::string atom_of(const ex& e) {
  if (is_a<symbol>(e)) return ex_to<symbol>(e).get_name();
  if (is_a<function>(e) && ex_to<function>(e).get_name() == "abs" && is_a<symbol>(e.op(0)))
    return "abs:" + ex_to<symbol>(e.op(0)).get_name();
  throw std::logic_error("unsupported factor in an equation (expected a polynomial in symbols and |symbols|)");
}

}  // namespace

int Program::polynomial_node(const ex& expression, const std::map<std::string, numeric>& constants) {
  const ex e = expression.expand();
  // One pass over the expanded terms. Each distinct factor base is classified once (a folded
  // constant, or an atom: a symbol or |symbol|); atoms are numbered in order of appearance here
  // and renumbered by name below, so the program does not depend on GiNaC's term order.
  struct Base {
    std::optional<numeric> value;  // a constant (a symbol in `constants`, or no symbol at all)
    int atom = -1;
  };
  std::map<ex, Base, ex_is_less> bases;
  std::vector<std::string> atom_names;
  const auto classify = [&](const ex& base) -> const Base& {
    const auto found = bases.find(base);
    if (found != bases.end()) return found->second;
    Base b;
    if (!is_a<symbol>(base)) b.value = constant_value(base);
    if (!b.value) {
      const std::string atom = atom_of(base);
      if (const auto c = constants.find(atom); c != constants.end()) {
        b.value = c->second;
      } else {
        b.atom = static_cast<int>(atom_names.size());
        atom_names.push_back(atom);
      }
    }
    return bases.emplace(base, b).first->second;
  };
  std::vector<std::pair<numeric, std::vector<std::pair<int, int>>>> raw_terms;
  const auto read_term = [&](const ex& t) {
    numeric coefficient(1);
    std::vector<std::pair<int, int>> powers;
    const auto factor = [&](const ex& f) {
      if (is_exactly_a<numeric>(f)) {
        coefficient *= ex_to<numeric>(f);
        return;
      }
      ex base = f;
      int k = 1;
      if (is_exactly_a<power>(f)) {
        const ex expo = f.op(1);
        // Only exact integer exponents: an inexact one (-1.0) is GiNaC's C-printer trap. A constant
        // such as sqrt(3) is folded whole.
        if (!is_exactly_a<numeric>(expo) || !ex_to<numeric>(expo).is_integer()) {
          if (const auto value = constant_value(f)) {
            coefficient *= *value;
            return;
          }
          throw std::logic_error("non-integer exponent in an equation");
        }
        base = f.op(0);
        k = ex_to<numeric>(expo).to_int();
      }
      const Base& b = classify(base);
      if (b.value) coefficient *= b.value->power(numeric(k));
      else powers.emplace_back(b.atom, k);
    };
    if (is_exactly_a<mul>(t))
      for (size_t i = 0; i < t.nops(); ++i) factor(t.op(i));
    else
      factor(t);
    raw_terms.emplace_back(coefficient, std::move(powers));
  };
  if (is_exactly_a<add>(e))
    for (size_t i = 0; i < e.nops(); ++i) read_term(e.op(i));
  else
    read_term(e);

  // Atoms by name; monomials that become equal (constants folded in) are merged.
  std::vector<int> by_name(atom_names.size());
  for (size_t i = 0; i < by_name.size(); ++i) by_name[i] = static_cast<int>(i);
  std::sort(by_name.begin(), by_name.end(), [&](int a, int b) { return atom_names[a] < atom_names[b]; });
  std::vector<int> id(atom_names.size());
  std::vector<std::string> atoms(atom_names.size());
  for (size_t r = 0; r < by_name.size(); ++r) id[by_name[r]] = static_cast<int>(r), atoms[r] = atom_names[by_name[r]];
  std::map<std::vector<std::pair<int, int>>, numeric> monomials;
  for (auto& [coefficient, powers] : raw_terms) {
    std::map<int, int> merged;
    for (const auto& [a, k] : powers) merged[id[a]] += k;
    std::vector<std::pair<int, int>> key;
    for (const auto& [a, k] : merged)
      if (k != 0) key.emplace_back(a, k);
    monomials[key] += coefficient;
  }
  std::vector<Term> terms;
  for (const auto& [powers, coefficient] : monomials)
    if (!coefficient.is_zero()) terms.push_back({coefficient, powers});
  if (terms.empty()) return -1;

  std::vector<int> atom_nodes;
  for (const auto& a : atoms) {
    if (const auto d = defined_.find(a); d != defined_.end()) {
      atom_nodes.push_back(d->second);
      continue;
    }
    ProgramNode in{ProgramNode::Op::Input};
    in.name = a.rfind("abs:", 0) == 0 ? a.substr(4) : a;
    int node = add_node(in);
    if (a.rfind("abs:", 0) == 0) {
      ProgramNode abs{ProgramNode::Op::Abs};
      abs.args = {node};
      node = add_node(abs);
    }
    atom_nodes.push_back(node);
  }
  return horner(std::move(terms), atom_nodes);
}

// Multivariate Horner: factor out the atom that occurs in most terms, recurse on the quotient
// and the remainder. Deterministic (ties go to the first atom by name) and it turns an expanded
// polynomial into nested products that share their common factors.
int Program::horner(std::vector<Term> terms, const std::vector<int>& atom_nodes) {
  std::vector<int> occurrences(atom_nodes.size(), 0);
  for (const auto& t : terms)
    for (const auto& [a, k] : t.powers) ++occurrences[a];
  int best = -1, best_count = 1;
  for (size_t a = 0; a < occurrences.size(); ++a)
    if (occurrences[a] > best_count) best = static_cast<int>(a), best_count = occurrences[a];
  if (best < 0) {
    // No atom shared by two terms: a plain sum of monomials.
    std::vector<int> monomials;
    for (const auto& t : terms) {
      ProgramNode m{ProgramNode::Op::Mul};
      m.value = t.coefficient.to_double();
      for (const auto& [a, k] : t.powers) {
        if (k == 1) {
          m.args.push_back(atom_nodes[a]);
        } else {
          ProgramNode p{ProgramNode::Op::Pow};
          p.exponent = k;
          p.args = {atom_nodes[a]};
          m.args.push_back(add_node(p));
        }
      }
      if (m.args.empty()) {
        ProgramNode c{ProgramNode::Op::Const};
        c.value = m.value;
        monomials.push_back(add_node(c));
      } else if (m.args.size() == 1 && m.value == 1.0) {
        monomials.push_back(m.args[0]);
      } else {
        monomials.push_back(add_node(m));
      }
    }
    if (monomials.size() == 1) return monomials[0];
    ProgramNode sum{ProgramNode::Op::Add};
    sum.args = monomials;
    return add_node(sum);
  }
  std::vector<Term> quotient, rest;
  for (auto& t : terms) {
    auto it = std::find_if(t.powers.begin(), t.powers.end(), [&](const auto& p) { return p.first == best; });
    if (it == t.powers.end()) {
      rest.push_back(std::move(t));
      continue;
    }
    if (--it->second == 0) t.powers.erase(it);
    quotient.push_back(std::move(t));
  }
  terms.clear();
  ProgramNode product{ProgramNode::Op::Mul};
  product.value = 1;
  product.args = {atom_nodes[best], horner(std::move(quotient), atom_nodes)};
  const int factored = add_node(product);
  if (rest.empty()) return factored;
  ProgramNode sum{ProgramNode::Op::Add};
  sum.args = {factored, horner(std::move(rest), atom_nodes)};
  return add_node(sum);
}

std::vector<std::string> Program::inputs() const {
  std::set<std::string> names;
  for (const auto& n : nodes_)
    if (n.op == ProgramNode::Op::Input) names.insert(n.name);
  return {names.begin(), names.end()};
}

bool Program::is_temporary(int node) const {
  const auto& n = nodes_[node];
  return n.uses > 1 && n.op != ProgramNode::Op::Const && n.op != ProgramNode::Op::Input;
}

OpCount Program::op_count() const {
  OpCount c;
  for (const auto& n : nodes_) {
    switch (n.op) {
      case ProgramNode::Op::Add: c.adds += static_cast<long>(n.args.size()) - 1; break;
      case ProgramNode::Op::Mul:
        c.muls += static_cast<long>(n.args.size()) - 1 + (std::abs(n.value) != 1.0 ? 1 : 0);
        break;
      case ProgramNode::Op::Pow:
        c.muls += std::abs(n.exponent) - 1;
        if (n.exponent < 0) ++c.divs;
        break;
      case ProgramNode::Op::Abs: ++c.other; break;
      default: break;
    }
  }
  return c;
}

std::map<int, GiNaC::ex> Program::expressions(const std::map<std::string, GiNaC::ex>& symbols) const {
  std::vector<GiNaC::ex> value(nodes_.size());
  for (size_t i = 0; i < nodes_.size(); ++i) {  // operands come before the nodes that use them
    const ProgramNode& n = nodes_[i];
    switch (n.op) {
      case ProgramNode::Op::Const: value[i] = exact_decimal(n.value); break;
      case ProgramNode::Op::Input: value[i] = symbols.at(n.name); break;
      case ProgramNode::Op::Add: {
        GiNaC::ex sum = 0;
        for (size_t k = 0; k < n.args.size(); ++k) sum += n.signs[k] * value[n.args[k]];
        value[i] = sum;
        break;
      }
      case ProgramNode::Op::Mul: {
        GiNaC::ex product = exact_decimal(n.value);
        for (int a : n.args) product *= value[a];
        value[i] = product;
        break;
      }
      case ProgramNode::Op::Pow: value[i] = GiNaC::pow(value[n.args[0]], n.exponent); break;
      case ProgramNode::Op::Abs: value[i] = GiNaC::abs(value[n.args[0]]); break;
    }
  }
  std::map<int, GiNaC::ex> out;
  for (const ProgramOutput& o : outputs_) out[o.index] = o.sign * value[o.node];
  return out;
}

double Program::expanded_terms_bound() const {
  std::vector<double> terms(nodes_.size(), 1.0);
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const ProgramNode& n = nodes_[i];
    if (n.op == ProgramNode::Op::Add) {
      terms[i] = 0;
      for (int a : n.args) terms[i] += terms[a];
    } else if (n.op == ProgramNode::Op::Mul) {
      for (int a : n.args) terms[i] *= terms[a];
    } else if (n.op == ProgramNode::Op::Pow) {
      terms[i] = n.exponent < 0 ? INFINITY : std::pow(terms[n.args[0]], n.exponent);
    }
  }
  double total = 0;
  for (const ProgramOutput& o : outputs_) total += terms[o.node];
  return total;
}

}  // namespace ttgen
