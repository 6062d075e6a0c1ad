// A straight-line program computed from a set of output expressions. Each expression is expanded
// (a canonical form, so the program does not depend on GiNaC's run-to-run term order), factored
// by multivariate Horner, and every distinct subexpression becomes one node
// (common-subexpression elimination by structural hashing), computed once. The emitter prints it
// as C++; eval and the checks interpret it numerically.
#pragma once

#include <ginac/ginac.h>

#include <map>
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
  explicit Program(const std::vector<std::pair<int, GiNaC::ex>>& outputs);

  const std::vector<ProgramNode>& nodes() const { return nodes_; }
  const std::vector<ProgramOutput>& outputs() const { return outputs_; }
  std::vector<std::string> inputs() const;  // symbol names used, sorted
  // A node worth a named temporary: used more than once and not an atom.
  bool is_temporary(int node) const;
  OpCount op_count() const;

  // Evaluates with the given input values; returns values per output (same order as outputs()).
  std::vector<double> evaluate(const std::map<std::string, double>& inputs) const;

 private:
  struct Term {  // coefficient * prod atom^exponent
    GiNaC::numeric coefficient;
    std::vector<std::pair<int, int>> powers;  // (atom, exponent), by atom
  };
  int polynomial_node(const GiNaC::ex& e);
  int horner(std::vector<Term> terms, const std::vector<int>& atom_nodes);
  int add_node(ProgramNode n);
  std::vector<ProgramNode> nodes_;
  std::vector<ProgramOutput> outputs_;
};

}  // namespace ttgen
