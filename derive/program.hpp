// A straight-line program computed from a set of output expressions. Each expression is expanded
// (a canonical form, so the program does not depend on GiNaC's run-to-run term order), factored
// by multivariate Horner, and every distinct subexpression becomes one node
// (common-subexpression elimination by structural hashing), computed once. The emitter prints it
// as C++; eval and the checks interpret it numerically.
#pragma once

#include <ginac/ginac.h>

#include <cmath>
#include <complex>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace ttgen {

struct ProgramNode {
  enum class Op { Const, Input, Add, Mul, Pow, Abs } op;
  double value = 0;          // Const: the value; Mul: the numeric coefficient
  std::string name;          // Input: symbol name
  std::vector<int> args;     // operand nodes
  std::vector<int> signs;    // Add: +1 or -1 per operand (Mul coefficients and Consts are >= 0)
  int exponent = 0;          // Pow: integer exponent (may be negative)
  int uses = 0;              // references from other nodes and outputs
};

struct ProgramOutput {
  int index;      // position in the caller's flat output array
  int node;
  int sign = 1;   // output = sign * node
};

struct OpCount {
  long adds = 0, muls = 0, divs = 0, other = 0;
  long total() const { return adds + muls + divs + other; }
};

class Program {
 public:
  // outputs: (flat index, expression); zero expressions are skipped (structural zeros).
  // constants: symbols with numeric values, folded exactly into the coefficients (much faster
  // than substituting them into large expressions first).
  explicit Program(const std::vector<std::pair<int, GiNaC::ex>>& outputs, const GiNaC::exmap& constants = {});

  // One program over sums of other programs' outputs, with one CSE over all of them (nothing is
  // expanded again): output `index` = the sum of the listed outputs, each named by its program
  // and its flat index there (an index a program does not output is a structural zero). Outputs
  // whose terms are all zero are skipped. The same inputs give the same program byte for byte.
  struct Sum {
    int index;
    std::vector<std::pair<const Program*, int>> terms;
  };
  static Program combine(const std::vector<Sum>& outputs);

  const std::vector<ProgramNode>& nodes() const { return nodes_; }
  const std::vector<ProgramOutput>& outputs() const { return outputs_; }
  std::vector<std::string> inputs() const;  // symbol names used, sorted
  // A node worth a named temporary: used more than once and not an atom.
  bool is_temporary(int node) const;
  OpCount op_count() const;

  // Evaluates with the given input values; returns values per output (same order as outputs()).
  // S is double, or std::complex<double> for complex-step derivatives (|x| continues as
  // sign(Re x) x there, the analytic continuation away from 0).
  template <typename S>
  std::vector<S> evaluate(const std::map<std::string, S>& inputs) const;

 private:
  struct Term {  // coefficient * prod atom^exponent
    GiNaC::numeric coefficient;
    std::vector<std::pair<int, int>> powers;  // (atom, exponent), by atom
  };
  Program() = default;
  // Normalizes raw nodes (signs into sums, operands in a structural-hash order, shared
  // subexpressions merged) and renumbers them depth-first from the outputs.
  void finish(std::vector<ProgramNode> raw, const std::vector<ProgramOutput>& raw_outputs);
  int polynomial_node(const GiNaC::ex& e, const std::map<std::string, GiNaC::numeric>& constants);
  int horner(std::vector<Term> terms, const std::vector<int>& atom_nodes);
  int add_node(ProgramNode n);
  std::vector<ProgramNode> nodes_;
  std::vector<ProgramOutput> outputs_;
};

template <typename S>
std::vector<S> Program::evaluate(const std::map<std::string, S>& inputs) const {
  std::vector<S> v(nodes_.size());
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const auto& n = nodes_[i];
    switch (n.op) {
      case ProgramNode::Op::Const: v[i] = S(n.value); break;
      case ProgramNode::Op::Input: {
        const auto it = inputs.find(n.name);
        if (it == inputs.end()) throw std::logic_error("no value for input " + n.name);
        v[i] = it->second;
        break;
      }
      case ProgramNode::Op::Add: {
        S s(0);
        for (size_t k = 0; k < n.args.size(); ++k) s += double(n.signs[k]) * v[n.args[k]];
        v[i] = s;
        break;
      }
      case ProgramNode::Op::Mul: {
        S p(n.value);
        for (int a : n.args) p *= v[a];
        v[i] = p;
        break;
      }
      case ProgramNode::Op::Pow: {
        S p(1);
        for (int k = 0; k < std::abs(n.exponent); ++k) p *= v[n.args[0]];
        v[i] = n.exponent < 0 ? S(1) / p : p;
        break;
      }
      case ProgramNode::Op::Abs: {
        const S& x = v[n.args[0]];
        v[i] = std::real(x) < 0 ? -x : x;
        break;
      }
    }
  }
  std::vector<S> out;
  for (const auto& o : outputs_) out.push_back(double(o.sign) * v[o.node]);
  return out;
}

}  // namespace ttgen
