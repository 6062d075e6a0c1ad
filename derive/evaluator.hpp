// Stage 6b: the derived equations evaluated numerically, fast, through one CompiledProgram
// (program.hpp) of all of them. Host tools (simulate, compare) use this to run the model file they
// are given without generating and compiling C++: a parameter change needs no rebuild.
#pragma once

#include "derivation.hpp"

#include <map>
#include <string>
#include <vector>

namespace ttgen {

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
