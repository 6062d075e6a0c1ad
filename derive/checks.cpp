#include "checks.hpp"

#include "program.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace ttgen {

std::vector<State> sample_states(const Model& model, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), spin(200.0, 400.0);
  std::vector<State> states;
  for (int s = 0; s < count; ++s) {
    State st;
    for (const auto& k : model.coordinates) {
      const double mid = 0.5 * (k.range[0] + k.range[1]), half = 0.5 * (k.range[1] - k.range[0]);
      st.q.push_back(mid + half * unit(rng));
      st.qd.push_back(k.fast ? k.spin * spin(rng) : (k.type == JointType::Prismatic ? 1.0 : 2.0) * unit(rng));
    }
    states.push_back(st);
  }
  return states;
}

std::map<std::string, double> state_inputs(const Model& model, const State& s) {
  std::map<std::string, double> in;
  for (int i = 0; i < model.size(); ++i) {
    const auto& k = model.coordinates[i];
    in[k.q.get_name()] = s.q[i];
    in[k.qd.get_name()] = s.qd[i];
    in[k.s.get_name()] = std::sin(s.q[i]);
    in[k.c.get_name()] = std::cos(s.q[i]);
  }
  return in;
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

bool cheap_to_expand(const Model& model) {
  std::vector<int> depth(model.bodies.size(), 0);  // revolute joints from the world down to each body
  int deepest = 0;
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    depth[b] = (body.parent >= 0 ? depth[body.parent] : 0) + (body.joint == JointType::Revolute ? 1 : 0);
    deepest = std::max(deepest, depth[b]);
  }
  return model.size() <= 6 && deepest <= 3;
}

std::map<std::string, ex> input_symbols(const Model& model) {
  std::map<std::string, ex> symbols;
  for (const auto& [name, symbol] : model.parameters) symbols[name] = symbol;
  for (const auto& k : model.coordinates)
    for (const GiNaC::realsymbol& s : {k.q, k.qd, k.s, k.c, k.qdd}) symbols[s.get_name()] = s;
  return symbols;
}

std::vector<double> state_array(const Model& model, const State& s) {
  std::vector<double> in;
  for (int i = 0; i < model.size(); ++i) in.insert(in.end(), {s.q[i], s.qd[i], std::sin(s.q[i]), std::cos(s.q[i])});
  return in;
}

namespace {

// The n x n matrix of a compiled program at given inputs (mirrored if only the upper triangle).
// part(x) reads the double of interest from a program's scalar (the value, or a dual's derivative).
template <typename S, typename Part>
Eigen::MatrixXd matrix_of(const BasicCompiledProgram<S>& p, int n, const std::vector<S>& in, bool symmetric, Part part) {
  std::vector<S> out(n * n, S(0));
  p.run(in.data(), out.data());
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = part(out[symmetric && j < i ? j * n + i : i * n + j]);
  return m;
}
Eigen::MatrixXd matrix_of(const CompiledProgram& p, int n, const std::vector<double>& in, bool symmetric) {
  return matrix_of(p, n, in, symmetric, [](double x) { return x; });
}

// Mdot - 2C skew, exactly: every entry of 2 Mdot - 2 C - 2 C^T in canonical form, from the
// programs read back as expressions in the state and the parameters.
bool skew_symbolically(const Model& model, const Program& M_upper, const Program& C) {
  const int n = model.size();
  const std::map<std::string, ex> symbols = input_symbols(model);
  const std::map<int, ex> M = M_upper.expressions(symbols), Cx = C.expressions(symbols);
  const auto at = [](const std::map<int, ex>& m, int index) {
    const auto it = m.find(index);
    return it == m.end() ? ex(0) : it->second;
  };
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const ex M_ij = at(M, i * n + j);
      ex Mdot_ij = 0;
      for (const auto& k : model.coordinates) Mdot_ij += d_dq(M_ij, k) * k.qd;
      if (!trig_canonical(2 * Mdot_ij - 2 * at(Cx, i * n + j) - 2 * at(Cx, j * n + i), model).is_zero()) return false;
    }
  return true;
}

}  // namespace

CheckReport run_checks(const Model& model, const CheckedPrograms& programs, int samples) {
  const int n = model.size();
  CheckReport r;
  r.samples = samples;

  // N + N^T = 2 Mdot - 2 C - 2 C^T with N = Mdot - 2C, evaluated part by part, and beside it the
  // symmetric part of the dropped terms, its explanation.
  const Program none({}, {});
  r.M_min_eigenvalue = INFINITY;
  double worst = 0, match = 0;
  const std::map<std::string, int> slots = state_slots(model);
  const CompiledProgram M_run(*programs.M_upper, slots), C_run(*programs.C, slots),
      dropped_run(programs.C_dropped ? *programs.C_dropped : none, slots);
  const BasicCompiledProgram<Dual> M_along_qd(*programs.M_upper, slots);
  for (const auto& st : sample_states(model, samples, 12345u)) {
    const std::vector<double> in = state_array(model, st);
    // Inputs moving along qd: d/dt of q, sin q, cos q is qd, cos q qd, -sin q qd.
    std::vector<Dual> in_moving;
    for (int k = 0; k < n; ++k) {
      const double q = st.q[k], qd = st.qd[k];
      in_moving.insert(in_moving.end(), {Dual(q, qd), Dual(qd), Dual(std::sin(q), std::cos(q) * qd), Dual(std::cos(q), -std::sin(q) * qd)});
    }
    const Eigen::MatrixXd M = matrix_of(M_run, n, in, true);
    const Eigen::MatrixXd Md = matrix_of(M_along_qd, n, in_moving, true, [](const Dual& x) { return x.dx; });
    const Eigen::MatrixXd C = matrix_of(C_run, n, in, false), Cd = matrix_of(dropped_run, n, in, false);
    const Eigen::MatrixXd Cd_sym = Cd + Cd.transpose();
    r.M_min_eigenvalue = std::min(r.M_min_eigenvalue, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff());
    const double scale = std::max(Md.cwiseAbs().maxCoeff(), 1e-300);
    const Eigen::MatrixXd s = 2 * Md - 2 * C - 2 * C.transpose();
    Eigen::Index wi, wj;
    const double res = s.cwiseAbs().maxCoeff(&wi, &wj) / scale;
    if (res > worst) {
      worst = res;
      r.skew_worst_entry = model.coordinates[wi].name + "," + model.coordinates[wj].name;
    }
    match = std::max(match, (s - 2 * Cd_sym).cwiseAbs().maxCoeff() / scale);
  }
  r.M_positive_definite = r.M_min_eigenvalue > 0;
  r.skew_residual = worst;
  r.residual_from_dropped_terms = worst > 1e-12 && match < 1e-12;

  if (programs.M_upper_symbolic && programs.C_symbolic) {
    r.skew = skew_symbolically(model, *programs.M_upper_symbolic, *programs.C_symbolic);
    r.skew_method = "symbolic";
  } else {
    r.skew = worst < 1e-12;
    r.skew_method = "numeric, " + std::to_string(samples) + " states";
  }
  return r;
}

}  // namespace ttgen
