// Shared helpers for the tests: derive a model, evaluate its equations numerically.
#pragma once

#include "derivation.hpp"
#include "program.hpp"

#include <Eigen/Dense>
#include <memory>
#include <string>

namespace ttgen::test {

inline std::string model_path() { return std::string(TTGEN_SOURCE_DIR) + "/models/twist_tilt.yaml"; }

// A derivation that owns its model (Derivation keeps a pointer to it).
struct Derived {
  std::unique_ptr<Model> model;
  Derivation d;
};

inline Derived derive_model(const std::string& variant, const std::string& rules, const std::string& params,
                            bool checks = false) {
  Derived r;
  r.model = std::make_unique<Model>(load_model(model_path(), variant, params));
  r.d = derive(*r.model, parse_rule_set(rules), checks);
  return r;
}

// All six equations evaluated at a state, with the chosen set's parameter values.
struct Numeric {
  Eigen::MatrixXd M, C;
  Eigen::VectorXd Cqd, f, d, g;
};

class Evaluator {
 public:
  explicit Evaluator(const Derived& r) : model_(*r.model) {
    const GiNaC::exmap values = model_.parameter_values();
    for (const auto& out : equation_outputs(r.d)) {
      std::vector<std::pair<int, GiNaC::ex>> entries;
      for (size_t k = 0; k < out.entries.size(); ++k) entries.emplace_back(static_cast<int>(k), out.entries[k]);
      programs_.emplace_back(entries, values);
      sizes_.push_back(static_cast<int>(out.entries.size()));
    }
  }
  Numeric operator()(const State& s) const {
    const auto in = state_inputs(model_, s);
    const int n = model_.size();
    std::vector<Eigen::VectorXd> v;
    for (size_t k = 0; k < programs_.size(); ++k) {
      Eigen::VectorXd x = Eigen::VectorXd::Zero(sizes_[k]);
      const auto vals = programs_[k].evaluate(in);
      for (size_t i = 0; i < vals.size(); ++i) x[programs_[k].outputs()[i].index] = vals[i];
      v.push_back(x);
    }
    Numeric r;
    r.M = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v[0].data(), n, n);
    r.C = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v[1].data(), n, n);
    r.Cqd = v[2];
    r.f = v[3];
    r.d = v[4];
    r.g = v[5];
    return r;
  }

 private:
  const Model& model_;
  std::vector<Program> programs_;
  std::vector<int> sizes_;
};

// max |a - b| / max(|b|_max, floor): relative error of a whole matrix or vector.
template <class A, class B>
double relative_error(const A& a, const B& b, double floor = 1e-12) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), floor);
}

inline Eigen::VectorXd to_eigen(const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()); }

}  // namespace ttgen::test
