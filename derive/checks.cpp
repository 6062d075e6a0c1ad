#include "checks.hpp"

#include "program.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>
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

std::vector<double> state_array(const Model& model, const State& s) {
  std::vector<double> in;
  for (int i = 0; i < model.size(); ++i) in.insert(in.end(), {s.q[i], s.qd[i], std::sin(s.q[i]), std::cos(s.q[i])});
  return in;
}

namespace {

// The n x n matrix of a compiled program at given inputs (mirrored if only the upper triangle).
template <typename S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> matrix_of(const BasicCompiledProgram<S>& p, int n,
                                                          const std::vector<S>& in, bool symmetric) {
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m =
      Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(n, n);
  p.run(in.data(), m.data());
  if (symmetric) m.template triangularView<Eigen::StrictlyLower>() = m.transpose().template triangularView<Eigen::StrictlyLower>();
  return m;
}

}  // namespace

CheckReport run_checks(const Model& model, const Equations& eq, const Program& M_upper, const Program& C_program,
                       int samples) {
  const int n = model.size();
  CheckReport r;
  r.samples = samples;

  // N + N^T = 2 Mdot - 2 C - 2 C^T with N = Mdot - 2C, evaluated part by part. Of the dropped
  // terms only their symmetric part is needed, whose program is the smaller: for Christoffel
  // terms C_ij + C_ji = sum_k dM_ij/dq_k qd_k, the triple sums cancel.
  std::vector<std::pair<int, ex>> dropped_entries;
  const GiNaC::exmap values = model.parameter_values();
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) dropped_entries.emplace_back(i * n + j, eq.C_dropped[i][j] + eq.C_dropped[j][i]);
  const Program dropped_program(dropped_entries, values);
  const double h = 1e-30;  // complex step: no subtraction, so no cancellation error
  r.M_min_eigenvalue = INFINITY;
  double worst = 0, match = 0;
  const std::map<std::string, int> slots = state_slots(model);
  const CompiledProgram M_run(M_upper, slots), C_run(C_program, slots), dropped_run(dropped_program, slots);
  const BasicCompiledProgram<std::complex<double>> M_step(M_upper, slots);
  for (const auto& st : sample_states(model, samples, 12345u)) {
    const std::vector<double> in = state_array(model, st);
    std::vector<std::complex<double>> in_step;
    for (int k = 0; k < n; ++k) {
      const std::complex<double> q(st.q[k], h * st.qd[k]);
      in_step.insert(in_step.end(), {q, st.qd[k], std::sin(q), std::cos(q)});
    }
    const Eigen::MatrixXd M = matrix_of(M_run, n, in, true);
    const Eigen::MatrixXd Md = matrix_of(M_step, n, in_step, true).imag() / h;
    const Eigen::MatrixXd C = matrix_of(C_run, n, in, false), Cd_sym = matrix_of(dropped_run, n, in, true);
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

  if (n <= 6) {
    // Small enough to settle exactly: every entry of the symmetric part in canonical form.
    const ExMatrix Mdot = mass_matrix_derivative(model, eq);
    ExMatrix S(n, ExVector(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) S[i][j] = 2 * Mdot[i][j] - 2 * eq.C[i][j] - 2 * eq.C[j][i];
    bool zero = true;
    for (int i = 0; i < n && zero; ++i)
      for (int j = i; j < n && zero; ++j) zero = trig_canonical(S[i][j], model).is_zero();
    r.skew = zero;
    r.skew_method = "symbolic";
  } else {
    r.skew = worst < 1e-12;
    r.skew_method = "numeric, " + std::to_string(samples) + " states";
  }
  return r;
}

}  // namespace ttgen
