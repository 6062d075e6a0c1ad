// Shared helpers for the tests: derive a model, evaluate its equations numerically.
#pragma once

#include "derivation.hpp"
#include "program.hpp"

#include <Eigen/Dense>
#include <cstdlib>
#include <memory>
#include <string>

namespace ttgen::test {

// The sanitizer build (-fsanitize=address, scripts/test-sanitizers) runs the closed loops ~10x
// slower: there their scenarios are cut to their first seconds (TTGEN_ATTITUDE_SHORT=1 does the
// same in any build).
inline bool short_closed_loops() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#else
  const char* v = std::getenv("TTGEN_ATTITUDE_SHORT");
  return v && std::string(v) == "1";
#endif
}

inline std::string model_path(const std::string& file = "twist_tilt") {
  return std::string(TTGEN_SOURCE_DIR) + "/models/" + file + ".yaml";
}

// A derivation that owns its model (Derivation keeps a pointer to it).
struct Derived {
  std::unique_ptr<Model> model;
  Derivation d;
};

inline Derived derive_model(const std::string& variant, const std::string& rules, const std::string& params,
                            bool checks = false, const std::string& file = "twist_tilt") {
  Derived r;
  r.model = std::make_unique<Model>(load_model(model_path(file), variant, params));
  r.d = derive(*r.model, parse_rule_set(rules), checks);
  return r;
}

inline Eigen::VectorXd to_eigen(const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()); }

// All six equations evaluated at a state, with the chosen set's parameter values.
struct Numeric {
  Eigen::MatrixXd M, C;
  Eigen::VectorXd Cqd, f, d, g;
};

// The derivation's own compiled programs (parameters folded in), evaluated at a state.
class Evaluator {
 public:
  explicit Evaluator(const Derived& r) : r_(r), outputs_(equation_outputs(r.d)) {
    for (const Program& p : r.d.compiled) programs_.emplace_back(p, state_slots(*r.model));
  }
  Numeric operator()(const State& s) const {
    const std::vector<double> in = state_array(*r_.model, s);
    const int n = r_.model->size();
    std::vector<Eigen::VectorXd> v;
    for (size_t k = 0; k < outputs_.size(); ++k) v.push_back(to_eigen(evaluate_output(outputs_[k], programs_[k], in)));
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Numeric out;
    out.M = Eigen::Map<RowMajor>(v[0].data(), n, n);
    out.C = Eigen::Map<RowMajor>(v[1].data(), n, n);
    out.Cqd = v[2];
    out.f = v[3];
    out.d = v[4];
    out.g = v[5];
    return out;
  }

 private:
  const Derived& r_;
  std::vector<EquationOutputs> outputs_;
  std::vector<CompiledProgram> programs_;
};

// max |a - b| / max(|b|_max, floor): relative error of a whole matrix or vector.
template <class A, class B>
double relative_error(const A& a, const B& b, double floor = 1e-12) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), floor);
}


}  // namespace ttgen::test
