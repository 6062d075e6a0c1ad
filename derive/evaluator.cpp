#include "evaluator.hpp"

#include <cmath>

namespace ttgen {

namespace {

Program equations_program(const Derivation& d) {
  const Equations& eq = d.equations;
  const int n = d.model->size();
  std::vector<std::pair<int, GiNaC::ex>> outputs;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) outputs.emplace_back(i * n + j, eq.M[i][j]);
  int k = 0;
  for (const ExVector* v : {&eq.Cqd, &eq.f, &eq.d, &eq.g}) {
    for (int i = 0; i < n; ++i) outputs.emplace_back(n * n + k * n + i, (*v)[i]);
    ++k;
  }
  return Program(outputs, d.model->parameter_values());  // values folded into the coefficients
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
