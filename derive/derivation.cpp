#include "derivation.hpp"

#include "coriolis.hpp"
#include "newton_euler.hpp"
#include "progress.hpp"

#include <chrono>
#include <optional>

namespace ttgen {

namespace {

// The programs of the six outputs from the tree passes over the rule-rewritten bodies (the exact
// model's own bodies when there are no rules), and, with gyro-dominant-coupling, the program of
// what it dropped from C (else none).
struct TreePrograms {
  std::vector<Program> outputs;
  std::optional<Program> dropped;
};

TreePrograms tree_programs(const Derivation& d, const GiNaC::exmap& constants) {
  const Model& model = *d.model;
  const Kinematics& kin = d.kinematics;
  const int n = model.size();
  TreePrograms t;
  // The rule-rewritten bodies: as the kinetic energy sees them, as the potential does.
  const std::optional<RuledBodies> ruled =
      is_exact(d) ? std::nullopt : std::optional<RuledBodies>(apply_rules_to_bodies(d.rules, model, kin, d.energies));
  if (!ruled) {
    progress::stage("mass matrix (composite rigid bodies)");
    t.outputs.push_back(composite_mass_matrix(model, kin, constants));
    progress::stage("Coriolis matrix (recursive, Christoffel-consistent)");
    t.outputs.push_back(coriolis_matrix(model, kin, constants));
    progress::stage("C qd (Newton-Euler)");
    t.outputs.push_back(newton_euler(model, kin, {false, false}, constants));
  } else {
    progress::stage("mass matrix of the rule-rewritten bodies");
    // M: the kinetic bodies' composite inertias, plus each spin-only propeller's spin inertia.
    const Program crb = composite_mass_matrix(ruled->kinetic, kin, constants);
    std::vector<std::pair<int, ex>> spin_entries;
    for (const SpinOnlyPropeller& p : ruled->spins) spin_entries.emplace_back(p.coordinate * n + p.coordinate, p.spin_inertia);
    const Program spin(spin_entries, constants);
    std::vector<Program::Sum> M;
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) M.push_back({i * n + j, {{&crb, i * n + j}, {&spin, i * n + j}}});
    t.outputs.push_back(Program::combine(M));

    // C: the pass with the gyroscopes; gyro-dominant-coupling keeps, in a slow speed's column,
    // only the terms of the fast speeds: the same pass with the slow speeds at 0.
    progress::stage("Coriolis matrix of the rule-rewritten bodies");
    CoriolisOptions options;
    for (const SpinOnlyPropeller& p : ruled->spins) options.gyroscopes.push_back({p.body, p.h_parent});
    Intermediates lets;
    std::map<int, ex> kept = coriolis_entries(ruled->kinetic, kin, options, lets);
    std::vector<std::pair<int, ex>> dropped;
    if (ruled->drop_slow_velocity_products) {
      for (const auto& k : model.coordinates) options.speed_kept.push_back(k.fast);
      const std::map<int, ex> fast = coriolis_entries(ruled->kinetic, kin, options, lets);
      for (auto& [index, e] : kept) {
        if (model.coordinates[index % n].fast) continue;
        const auto it = fast.find(index);
        const ex fast_part = it == fast.end() ? ex(0) : it->second;
        dropped.emplace_back(index, e - fast_part);
        e = fast_part;
      }
    }
    std::vector<std::pair<int, ex>> C;
    for (const auto& [index, e] : kept)
      if (!e.is_zero()) C.emplace_back(index, e);
    t.outputs.push_back(Program(lets.definitions, C, constants));

    // C qd: with terms dropped, the kept columns times the speeds; else the kinetic bodies' C qd
    // by Newton-Euler plus the gyroscopes' (their entries alone).
    std::vector<std::pair<int, ex>> Cqd;
    for (int i = 0; i < n; ++i) Cqd.emplace_back(i, 0);
    const auto add_times_speed = [&](const std::map<int, ex>& entries) {
      for (const auto& [index, e] : entries) Cqd[index / n].second += e * model.coordinates[index % n].qd;
    };
    if (ruled->drop_slow_velocity_products) {
      add_times_speed(kept);
      t.outputs.push_back(Program(lets.definitions, Cqd, constants));
      t.dropped = Program(lets.definitions, dropped, constants);
    } else {
      options.bodies = false;
      add_times_speed(coriolis_entries(ruled->kinetic, kin, options, lets));
      const Program ne = newton_euler(ruled->kinetic, kin, {false, false}, constants), gyro(lets.definitions, Cqd, constants);
      std::vector<Program::Sum> sums;
      for (int i = 0; i < n; ++i) sums.push_back({i, {{&ne, i}, {&gyro, i}}});
      t.outputs.push_back(Program::combine(sums));
    }
  }
  progress::stage("thrust and drag (propeller wrenches)");
  t.outputs.push_back(propeller_forces(model, kin, PropellerForce::Thrust, constants));
  t.outputs.push_back(propeller_forces(model, kin, PropellerForce::Drag, constants));
  progress::stage("gravity (Newton-Euler at rest)");
  t.outputs.push_back(newton_euler(ruled ? ruled->potential : model, kin, {false, true, false}, constants));
  return t;
}

// compile_outputs, keeping what the checks need of the passes: the dropped terms' program and,
// where the expansion computed them, the passes with the parameters as symbols.
struct Compiled {
  std::vector<Program> programs;
  std::vector<std::string> methods;
  std::optional<Program> dropped;
  std::optional<std::vector<Program>> symbolic;
};

Compiled compile(const Derivation& d, const GiNaC::exmap& values) {
  const Model& model = *d.model;
  Compiled c;
  c.methods = {", by the composite-rigid-body algorithm", ", by the recursive Christoffel-consistent algorithm over the body tree",
               d.rules.has(Rule::GyroDominantCoupling) ? ", as the sum of C's columns times the speeds"
                                                       : ", by the recursive Newton-Euler algorithm without gravity",
               ", by a backward pass of the propellers' wrenches", ", by a backward pass of the propellers' wrenches",
               ", by the recursive Newton-Euler algorithm at rest"};
  TreePrograms tree = tree_programs(d, values);
  c.programs = std::move(tree.outputs);
  c.dropped = std::move(tree.dropped);
  // Where the expanded entries are known to be small (kExpandedTermsBudget), they can take fewer
  // operations than the passes (a pendulum's C, a copter's M under the thesis's rules): read back
  // with the parameters as symbols, expanded in trigonometric canonical form, and kept where
  // smaller. Deep trees stay far above the budget and are never expanded.
  const std::map<std::string, ex> symbols = input_symbols(model);
  for (size_t k = 0; k < c.programs.size(); ++k) {
    Program& program = c.programs[k];
    if (program.outputs().empty() || program.expanded_terms_bound() > kExpandedTermsBudget) continue;
    progress::stage("expanding the small programs");
    if (!c.symbolic) c.symbolic = tree_programs(d, {}).outputs;
    const Program& symbolic = (*c.symbolic)[k];
    if (symbolic.expanded_terms_bound() > kExpandedTermsBudget) continue;
    std::vector<std::pair<int, ex>> entries;
    for (const auto& [index, e] : symbolic.expressions(symbols)) entries.emplace_back(index, trig_canonical(e, model));
    Program expanded(entries, values);
    if (expanded.op_count().total() < program.op_count().total()) {
      program = std::move(expanded);
      c.methods[k] += ", expanded";
    }
  }
  return c;
}

}  // namespace

Derivation derive(const Model& model, const RuleSet& rules, bool checks) {
  using clock = std::chrono::steady_clock;
  require_rules_apply(rules, model);
  const auto t0 = clock::now();
  Derivation d;
  d.model = &model;
  d.rules = rules;
  progress::stage("kinematics");
  d.kinematics = compute_kinematics(model);
  d.energies = apply_rules(rules, model, compute_energies(model));
  const auto t_eq = clock::now();
  Compiled compiled = compile(d, model.parameter_values());
  d.compiled = std::move(compiled.programs);
  d.methods = std::move(compiled.methods);
  const auto t1 = clock::now();
  if (checks) {
    progress::stage("checks");
    CheckedPrograms programs{&d.compiled[0], &d.compiled[1]};
    if (compiled.dropped) programs.C_dropped = &*compiled.dropped;
    // The exact proof reads the passes with the parameters as symbols (the same functions).
    if (cheap_to_expand(model)) {
      if (!compiled.symbolic) compiled.symbolic = tree_programs(d, {}).outputs;
      programs.M_upper_symbolic = &(*compiled.symbolic)[0];
      programs.C_symbolic = &(*compiled.symbolic)[1];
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
  const Model& model = *d.model;
  return apply_equation_rules(d.rules, model, d.kinematics, d.energies,
                              euler_lagrange(model, d.kinematics, d.energies, !rewrites_coriolis(d.rules)));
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
  Compiled c = compile(d, values);
  methods = std::move(c.methods);
  return std::move(c.programs);
}

std::vector<double> evaluate_output(const EquationOutputs& out, const CompiledProgram& p, const std::vector<double>& state) {
  std::vector<double> v(out.rows * out.cols, 0.0);
  p.run(state.data(), v.data());
  if (out.symmetric)
    for (const ProgramOutput& o : p.outputs()) v[(o.index % out.cols) * out.cols + o.index / out.cols] = v[o.index];
  return v;
}

}  // namespace ttgen
