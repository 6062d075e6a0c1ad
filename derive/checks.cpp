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
      const bool pitch = k.name == "theta";
      if (k.type == JointType::Prismatic) st.q.push_back(unit(rng));
      else st.q.push_back((pitch ? 1.2 : M_PI) * unit(rng));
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

namespace {

// Numeric n x n matrix of a symbolic one with the parameter values substituted.
class MatrixEvaluator {
 public:
  MatrixEvaluator(const Model& model, const ExMatrix& m) : n_(model.size()), program_(flatten(model, m)) {}
  Eigen::MatrixXd operator()(const std::map<std::string, double>& in) const {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n_, n_);
    const auto v = program_.evaluate(in);
    for (size_t k = 0; k < v.size(); ++k) out(program_.outputs()[k].index / n_, program_.outputs()[k].index % n_) = v[k];
    return out;
  }

 private:
  static std::vector<std::pair<int, ex>> flatten(const Model& model, const ExMatrix& m) {
    const GiNaC::exmap values = model.parameter_values();
    std::vector<std::pair<int, ex>> out;
    const int n = model.size();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) out.emplace_back(i * n + j, m[i][j].subs(values));
    return out;
  }
  int n_;
  Program program_;
};

}  // namespace

CheckReport run_checks(const Model& model, const Equations& eq, int samples) {
  const int n = model.size();
  CheckReport r;
  r.samples = samples;
  r.M_symmetric = true;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) r.M_symmetric = r.M_symmetric && (eq.M[i][j] - eq.M[j][i]).is_zero();

  const ExMatrix Mdot = mass_matrix_derivative(model, eq);
  ExMatrix S(n, ExVector(n)), dropped(n, ExVector(n));  // S = N + N^T, N = Mdot - 2C
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      S[i][j] = 2 * Mdot[i][j] - 2 * eq.C[i][j] - 2 * eq.C[j][i];
      dropped[i][j] = 2 * (eq.C_dropped[i][j] + eq.C_dropped[j][i]);
    }

  const MatrixEvaluator M_of(model, eq.M), Mdot_of(model, Mdot), S_of(model, S), dropped_of(model, dropped);
  r.M_min_eigenvalue = INFINITY;
  double worst = 0, match = 0;
  for (const auto& st : sample_states(model, samples, 12345u)) {
    const auto in = state_inputs(model, st);
    const Eigen::MatrixXd M = M_of(in);
    r.M_min_eigenvalue = std::min(r.M_min_eigenvalue, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff());
    const double scale = std::max(Mdot_of(in).cwiseAbs().maxCoeff(), 1e-300);
    const Eigen::MatrixXd s = S_of(in);
    Eigen::Index wi, wj;
    const double res = s.cwiseAbs().maxCoeff(&wi, &wj) / scale;
    if (res > worst) {
      worst = res;
      r.skew_worst_entry = model.coordinates[wi].name + "," + model.coordinates[wj].name;
    }
    match = std::max(match, (s - dropped_of(in)).cwiseAbs().maxCoeff() / scale);
  }
  r.M_positive_definite = r.M_min_eigenvalue > 0;
  r.skew_residual = worst;
  r.residual_from_dropped_terms = worst > 1e-12 && match < 1e-12;

  if (n <= 6) {
    // Small enough to settle exactly: every entry of S in trigonometric canonical form.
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
