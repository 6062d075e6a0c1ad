#include "derivation.hpp"

#include "newton_euler.hpp"

#include <chrono>

namespace ttgen {

Derivation derive(const Model& model, const RuleSet& rules, bool checks) {
  using clock = std::chrono::steady_clock;
  require_rules_apply(rules, model);
  const auto t0 = clock::now();
  Derivation d;
  d.model = &model;
  d.rules = rules;
  d.kinematics = compute_kinematics(model);
  d.energies = apply_rules(rules, model, compute_energies(model));
  d.equations = apply_equation_rules(rules, model, d.kinematics, d.energies,
                                     euler_lagrange(model, d.kinematics, d.energies, !rewrites_coriolis(rules)));
  const auto t_eq = clock::now();
  d.compiled = compile_outputs(d, model.parameter_values(), d.methods);
  const auto t1 = clock::now();
  if (checks) d.checks = run_checks(model, d.equations, d.compiled[0], d.compiled[1]);
  d.derive_seconds = std::chrono::duration<double>(t_eq - t0).count();
  d.compile_seconds = std::chrono::duration<double>(t1 - t_eq).count();
  d.check_seconds = std::chrono::duration<double>(clock::now() - t1).count();
  return d;
}

std::vector<EquationOutputs> equation_outputs(const Derivation& d) {
  const int n = d.model->size();
  const Equations& eq = d.equations;
  const auto flat = [n](const ExMatrix& m) {
    std::vector<ex> v;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) v.push_back(m[i][j]);
    return v;
  };
  return {
      {"mass_matrix", "M(q), row-major n x n, symmetric positive definite", false, n, n, true, flat(eq.M)},
      {"coriolis_matrix", "C(q, qd), row-major n x n (Christoffel factorization; gyroscopic terms in the slow speed's column)", true, n, n, false, flat(eq.C)},
      {"coriolis_times_qd", "C(q, qd) qd", true, n, 1, false, eq.Cqd},
      {"thrust", "f(q, qd): minus the generalized force of the propeller thrusts", true, n, 1, false, eq.f},
      {"drag", "d(q, qd): minus the generalized force of the propeller drag torques", true, n, 1, false, eq.d},
      {"gravity", "g(q) = dU/dq", false, n, 1, false, eq.g},
  };
}

Program compile_output(const EquationOutputs& out, const GiNaC::exmap& values) {
  std::vector<std::pair<int, ex>> entries;
  for (int i = 0; i < out.rows; ++i)
    for (int j = out.symmetric ? i : 0; j < out.cols; ++j) {
      const ex& e = out.entries[i * out.cols + j];
      entries.emplace_back(i * out.cols + j, e);
    }
  return Program(entries, values);
}

std::vector<Program> compile_outputs(const Derivation& d, const GiNaC::exmap& values, std::vector<std::string>& methods) {
  const Model& model = *d.model;
  const std::vector<EquationOutputs> outputs = equation_outputs(d);
  const bool tree = d.rules.rules.empty();
  std::vector<Program> programs;
  methods.assign(outputs.size(), "");
  for (size_t k = 0; k < outputs.size(); ++k) {
    if (tree && outputs[k].name == "coriolis_times_qd") {
      programs.push_back(newton_euler(model, d.kinematics, {false, false}, values));
      methods[k] = ", by the recursive Newton-Euler algorithm without gravity";
    } else {
      programs.push_back(compile_output(outputs[k], values));
    }
  }
  if (tree) {
    Program crb = composite_mass_matrix(model, d.kinematics, values);
    if (crb.op_count().total() < programs[0].op_count().total()) {
      programs[0] = std::move(crb);
      methods[0] = ", by the composite-rigid-body algorithm";
    }
  }
  return programs;
}

std::vector<double> evaluate_output(const EquationOutputs& out, const CompiledProgram& p, const std::vector<double>& state) {
  std::vector<double> v(out.rows * out.cols, 0.0);
  p.run(state.data(), v.data());
  if (out.symmetric)
    for (const ProgramOutput& o : p.outputs()) v[(o.index % out.cols) * out.cols + o.index / out.cols] = v[o.index];
  return v;
}

}  // namespace ttgen
