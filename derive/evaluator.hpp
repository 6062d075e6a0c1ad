// Stage 6b: the derived equations evaluated numerically, fast. A Program (program.hpp) is turned
// into a flat node array with its inputs resolved to slots once, at construction, so a run is a
// single pass with no lookups and no allocation. Host tools (simulate, compare) use this to run
// the model file they are given without generating and compiling C++: a parameter change needs
// no rebuild.
#pragma once

#include "derivation.hpp"

#include <map>
#include <string>
#include <vector>

namespace ttgen {

class CompiledProgram {
 public:
  // slots: input symbol name -> index into the `in` array of run(). Throws std::logic_error for an
  // input the program needs and `slots` lacks.
  CompiledProgram(const Program& p, const std::map<std::string, int>& slots);
  // out[output.index] = value; entries that are not outputs are left untouched.
  void run(const double* in, double* out) const;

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
  mutable std::vector<double> work_;
};

// The input slots of a model's state: 4 per coordinate, q, qd, sin q, cos q.
std::map<std::string, int> state_slots(const Model& model);

// M, C qd, f, d and g of a derivation at a state, from one program (shared trigonometry and
// subexpressions) with the parameter values of the model's set folded in. Each call evaluates
// everything; outputs are row-major, M full (mirrored).
class NumericEquations {
 public:
  explicit NumericEquations(const Derivation& d);
  int size() const { return n_; }
  void evaluate(const double* q, const double* qd, double* M, double* Cqd, double* f, double* d, double* g) const;

 private:
  int n_;
  CompiledProgram program_;  // M upper (i*n+j), then Cqd, f, d, g (n*n + k*n + i)
  mutable std::vector<double> in_, out_;
};

}  // namespace ttgen
