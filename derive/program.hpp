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
  explicit ProgramNode(Op o) : op(o) {}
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
  OpCount& operator+=(const OpCount& o) {
    adds += o.adds, muls += o.muls, divs += o.divs, other += o.other;
    return *this;
  }
};

class Program {
 public:
  // outputs: (flat index, expression); zero expressions are skipped (structural zeros).
  // constants: symbols with numeric values, folded exactly into the coefficients (much faster
  // than substituting them into large expressions first).
  explicit Program(const std::vector<std::pair<int, GiNaC::ex>>& outputs, const GiNaC::exmap& constants = {});

  // A named intermediate: `symbol` stands for `value` in later definitions and in the outputs.
  // Each definition is expanded and factored on its own, so a chain of small definitions (the
  // per-body quantities of a tree traversal) stays a chain: nothing is expanded across them.
  struct Definition {
    GiNaC::symbol symbol;
    GiNaC::ex value;
  };
  // Definitions in order (each uses only inputs and earlier definitions), then the outputs.
  Program(const std::vector<Definition>& definitions, const std::vector<std::pair<int, GiNaC::ex>>& outputs,
          const GiNaC::exmap& constants);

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
  // The outputs as expressions again (flat index -> expression), every node's number read back
  // as its shortest decimal; `symbols` names each input. For exact proofs on small programs built
  // with their parameters as symbols (checks.hpp).
  std::map<int, GiNaC::ex> expressions(const std::map<std::string, GiNaC::ex>& symbols) const;
  // An upper bound on the number of terms of the outputs expanded, summed over them, without
  // expanding anything (a sum has at most its operands' terms together, a product their product);
  // infinity for a negative power. What expanding would cost, known before paying it.
  double expanded_terms_bound() const;
  const std::vector<ProgramOutput>& outputs() const { return outputs_; }
  std::vector<std::string> inputs() const;  // symbol names used, sorted
  // A node worth a named temporary: used more than once and not an atom.
  bool is_temporary(int node) const;
  OpCount op_count() const;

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
  std::map<std::string, int> defined_;  // while constructing: definition name -> its node
};

// A dual number x + dx eps with eps^2 = 0: run through a compiled program, it carries the
// directional derivative of every node exactly (forward-mode differentiation).
struct Dual {
  double x = 0, dx = 0;
  Dual() = default;
  Dual(double value, double derivative = 0) : x(value), dx(derivative) {}
};
inline Dual operator+(Dual a, Dual b) { return {a.x + b.x, a.dx + b.dx}; }
inline Dual operator-(Dual a) { return {-a.x, -a.dx}; }
inline Dual operator*(Dual a, Dual b) { return {a.x * b.x, a.x * b.dx + a.dx * b.x}; }
inline Dual operator*(double s, Dual a) { return {s * a.x, s * a.dx}; }
inline Dual operator/(Dual a, Dual b) { return {a.x / b.x, (a.dx * b.x - a.x * b.dx) / (b.x * b.x)}; }
inline Dual& operator+=(Dual& a, Dual b) { return a = a + b; }
inline Dual& operator*=(Dual& a, Dual b) { return a = a * b; }
inline double real_part(double x) { return x; }
inline double real_part(const std::complex<double>& x) { return x.real(); }
inline double real_part(const Dual& x) { return x.x; }

// A Program ready to run: its nodes flattened into one array and its inputs resolved to slots once,
// at construction, so a run is a single pass with no lookups and no allocation. This is the one
// numeric evaluator of derived equations (eval, the checks, simulate, compare, the tests).
// S is double, Dual for forward-mode derivatives, or std::complex<double> for complex-step derivatives (|x| continues as
// sign(Re x) x there, the analytic continuation away from 0).
template <typename S>
class BasicCompiledProgram {
 public:
  // slots: input symbol name -> index into the `in` array of run(). Throws std::logic_error for an
  // input the program needs and `slots` lacks.
  BasicCompiledProgram(const Program& p, const std::map<std::string, int>& slots) {
    for (const auto& n : p.nodes()) {
      Node c;
      c.op = n.op;
      c.value = n.value;
      c.exponent = n.exponent;
      c.begin = static_cast<int>(args_.size());
      for (size_t k = 0; k < n.args.size(); ++k) {
        args_.push_back(n.args[k]);
        signs_.push_back(n.signs.empty() ? 1.0 : static_cast<double>(n.signs[k]));
      }
      c.end = static_cast<int>(args_.size());
      if (n.op == ProgramNode::Op::Input) {
        const auto it = slots.find(n.name);
        if (it == slots.end()) throw std::logic_error("the equations depend on '" + n.name + "', which is not an input");
        c.slot = it->second;
      }
      nodes_.push_back(c);
    }
    outputs_ = p.outputs();
    work_.resize(nodes_.size());
  }

  const std::vector<ProgramOutput>& outputs() const { return outputs_; }

  // out[output.index] = value; entries that are not outputs are left untouched.
  void run(const S* in, S* out) const {
    S* v = work_.data();
    for (size_t i = 0; i < nodes_.size(); ++i) {
      const Node& n = nodes_[i];
      switch (n.op) {
        case ProgramNode::Op::Const: v[i] = S(n.value); break;
        case ProgramNode::Op::Input: v[i] = in[n.slot]; break;
        case ProgramNode::Op::Add: {
          S s(0);
          for (int k = n.begin; k < n.end; ++k) s += signs_[k] * v[args_[k]];
          v[i] = s;
          break;
        }
        case ProgramNode::Op::Mul: {
          S p(n.value);
          for (int k = n.begin; k < n.end; ++k) p *= v[args_[k]];
          v[i] = p;
          break;
        }
        case ProgramNode::Op::Pow: {
          const S x = v[args_[n.begin]];
          S p(1);
          for (int k = 0, e = n.exponent < 0 ? -n.exponent : n.exponent; k < e; ++k) p *= x;
          v[i] = n.exponent < 0 ? S(1) / p : p;
          break;
        }
        case ProgramNode::Op::Abs: {
          const S& x = v[args_[n.begin]];
          v[i] = real_part(x) < 0 ? -x : x;
          break;
        }
      }
    }
    for (const auto& o : outputs_) out[o.index] = double(o.sign) * v[o.node];
  }

 private:
  struct Node {
    ProgramNode::Op op;
    double value = 0;
    int exponent = 0, begin = 0, end = 0, slot = -1;
  };
  std::vector<Node> nodes_;
  std::vector<int> args_;
  std::vector<double> signs_;
  std::vector<ProgramOutput> outputs_;
  mutable std::vector<S> work_;
};

using CompiledProgram = BasicCompiledProgram<double>;

}  // namespace ttgen
