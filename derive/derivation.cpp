#include "derivation.hpp"

#include "coriolis.hpp"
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
  // The exact model needs no expanded entries: its programs come from the tree passes.
  if (!is_exact(d))
    d.equations = apply_equation_rules(rules, model, d.kinematics, d.energies,
                                       euler_lagrange(model, d.kinematics, d.energies, !rewrites_coriolis(rules)));
  const auto t_eq = clock::now();
  d.compiled = compile_outputs(d, model.parameter_values(), d.methods);
  const auto t1 = clock::now();
  if (checks) {
    CheckedPrograms programs{&d.compiled[0], &d.compiled[1]};
    if (!is_exact(d)) programs.C_dropped = &d.equations.C_dropped;
    std::vector<Program> symbolic;
    std::vector<std::string> methods;
    if (cheap_to_expand(model)) {
      symbolic = compile_outputs(d, {}, methods);
      programs.M_upper_symbolic = &symbolic[0];
      programs.C_symbolic = &symbolic[1];
    }
    d.checks = run_checks(model, programs);
  }
  d.derive_seconds = std::chrono::duration<double>(t_eq - t0).count();
  d.compile_seconds = std::chrono::duration<double>(t1 - t_eq).count();
  d.check_seconds = std::chrono::duration<double>(clock::now() - t1).count();
  return d;
}

bool is_exact(const Derivation& d) { return d.rules.rules.empty(); }

Equations euler_lagrange_reference(const Derivation& d) {
  return euler_lagrange(*d.model, d.kinematics, d.energies);
}

std::vector<EquationOutputs> equation_outputs(const Derivation& d) { return equation_outputs(d, d.equations); }

std::vector<EquationOutputs> equation_outputs(const Derivation& d, const Equations& eq) {
  const int n = d.model->size();
  const bool entries = !eq.M.empty();
  const auto flat = [n, entries](const ExMatrix& m) {
    std::vector<ex> v;
    for (int i = 0; entries && i < n; ++i)
      for (int j = 0; j < n; ++j) v.push_back(m[i][j]);
    return v;
  };
  const auto vector = [entries](const ExVector& v) { return entries ? v : ExVector{}; };
  return {
      {"mass_matrix", "M(q), row-major n x n, symmetric positive definite", false, n, n, true, flat(eq.M)},
      {"coriolis_matrix", "C(q, qd), row-major n x n (Christoffel factorization; gyroscopic terms in the slow speed's column)", true, n, n, false, flat(eq.C)},
      {"coriolis_times_qd", "C(q, qd) qd", true, n, 1, false, vector(eq.Cqd)},
      {"thrust", "f(q, qd): minus the generalized force of the propeller thrusts", true, n, 1, false, vector(eq.f)},
      {"drag", "d(q, qd): minus the generalized force of the propeller drag torques", true, n, 1, false, vector(eq.d)},
      {"gravity", "g(q) = dU/dq", false, n, 1, false, vector(eq.g)},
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
  const Kinematics& kin = d.kinematics;
  if (is_exact(d)) {
    methods = {", by the composite-rigid-body algorithm", ", by the recursive Christoffel-consistent algorithm over the body tree",
               ", by the recursive Newton-Euler algorithm without gravity", ", by a backward pass of the propellers' wrenches",
               ", by a backward pass of the propellers' wrenches", ", by the recursive Newton-Euler algorithm at rest"};
    const auto tree_programs = [&](const GiNaC::exmap& constants) {
      std::vector<Program> p;
      p.push_back(composite_mass_matrix(model, kin, constants));
      p.push_back(coriolis_matrix(model, kin, constants));
      p.push_back(newton_euler(model, kin, {false, false}, constants));
      p.push_back(propeller_forces(model, kin, PropellerForce::Thrust, constants));
      p.push_back(propeller_forces(model, kin, PropellerForce::Drag, constants));
      p.push_back(newton_euler(model, kin, {false, true, false}, constants));
      return p;
    };
    std::vector<Program> programs = tree_programs(values);
    if (!cheap_to_expand(model)) return programs;
    // A small model's entries expanded can take fewer operations than the passes (a pendulum's C):
    // read back with the parameters as symbols, expanded, and kept where smaller.
    const std::map<std::string, ex> symbols = input_symbols(model);
    const std::vector<Program> symbolic = tree_programs({});
    for (size_t k = 0; k < programs.size(); ++k) {
      const std::map<int, ex> entries = symbolic[k].expressions(symbols);
      Program expanded(std::vector<std::pair<int, ex>>(entries.begin(), entries.end()), values);
      if (expanded.op_count().total() < programs[k].op_count().total()) {
        programs[k] = std::move(expanded);
        methods[k] += ", expanded";
      }
    }
    return programs;
  }
  std::vector<Program> programs;
  for (const EquationOutputs& out : equation_outputs(d)) programs.push_back(compile_output(out, values));
  methods.assign(programs.size(), "");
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
