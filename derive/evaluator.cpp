#include "evaluator.hpp"

#include <cmath>

namespace ttgen {

namespace {

// One program of all the derivation's compiled ones (values folded in), with one CSE across them.
Program equations_program(const Derivation& d) {
  const int n = d.model->size();
  std::vector<Program::Sum> outputs;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) outputs.push_back({i * n + j, {{&d.compiled[0], i * n + j}}});
  for (int k = 0; k < 4; ++k)  // C qd, f, d, g
    for (int i = 0; i < n; ++i) outputs.push_back({n * n + k * n + i, {{&d.compiled[2 + k], i}}});
  return Program::combine(outputs);
}

}  // namespace

NumericEquations::NumericEquations(const Derivation& d)
    : n_(d.model->size()), program_(equations_program(d), state_slots(*d.model)), in_(4 * n_), out_(n_ * n_ + 4 * n_) {}

void NumericEquations::evaluate(const double* q, const double* qd, double* M, double* Cqd, double* f, double* d,
                                double* g) const {
  const int n = n_;
  for (int i = 0; i < n; ++i) {
    in_[4 * i] = q[i];
    in_[4 * i + 1] = qd[i];
    in_[4 * i + 2] = std::sin(q[i]);
    in_[4 * i + 3] = std::cos(q[i]);
  }
  std::fill(out_.begin(), out_.end(), 0.0);  // structural zeros are not outputs
  program_.run(in_.data(), out_.data());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M[i * n + j] = out_[i <= j ? i * n + j : j * n + i];
  double* vectors[4] = {Cqd, f, d, g};
  for (int k = 0; k < 4; ++k)
    if (vectors[k])
      for (int i = 0; i < n; ++i) vectors[k][i] = out_[n * n + k * n + i];
}

}  // namespace ttgen
