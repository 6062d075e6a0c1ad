#include "evaluator.hpp"

#include <cmath>
#include <stdexcept>

namespace ttgen {

CompiledProgram::CompiledProgram(const Program& p, const std::map<std::string, int>& slots) {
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

void CompiledProgram::run(const double* in, double* out) const {
  double* v = work_.data();
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    switch (n.op) {
      case ProgramNode::Op::Const: v[i] = n.value; break;
      case ProgramNode::Op::Input: v[i] = in[n.slot]; break;
      case ProgramNode::Op::Add: {
        double s = 0;
        for (int k = n.begin; k < n.end; ++k) s += signs_[k] * v[args_[k]];
        v[i] = s;
        break;
      }
      case ProgramNode::Op::Mul: {
        double p = n.value;
        for (int k = n.begin; k < n.end; ++k) p *= v[args_[k]];
        v[i] = p;
        break;
      }
      case ProgramNode::Op::Pow: {
        const double x = v[args_[n.begin]];
        const int e = n.exponent < 0 ? -n.exponent : n.exponent;
        double p = 1;
        if (e <= 16)
          for (int k = 0; k < e; ++k) p *= x;
        else p = std::pow(x, e);
        v[i] = n.exponent < 0 ? 1 / p : p;
        break;
      }
      case ProgramNode::Op::Abs: v[i] = std::abs(v[args_[n.begin]]); break;
    }
  }
  for (const auto& o : outputs_) out[o.index] = o.sign * v[o.node];
}

std::map<std::string, int> state_slots(const Model& model) {
  std::map<std::string, int> slots;
  for (int i = 0; i < model.size(); ++i) {
    const auto& c = model.coordinates[i];
    slots[c.q.get_name()] = 4 * i;
    slots[c.qd.get_name()] = 4 * i + 1;
    slots[c.s.get_name()] = 4 * i + 2;
    slots[c.c.get_name()] = 4 * i + 3;
  }
  return slots;
}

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
