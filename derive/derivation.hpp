// The whole derivation, one stage after the other: model -> kinematics -> energies -> rules ->
// equations (the recursive tree passes for the exact model, Euler-Lagrange for the rule-rewritten
// ones) -> compiled programs -> checks. Each stage reads the model and the previous
// stages' results.
#pragma once

#include "checks.hpp"
#include "rules.hpp"
#include "program.hpp"

namespace ttgen {

struct Derivation {
  const Model* model = nullptr;
  RuleSet rules;
  Kinematics kinematics;
  std::vector<BodyEnergy> energies;
  Equations equations;
  std::vector<Program> compiled;    // compile_outputs() with the parameter values baked in
  std::vector<std::string> methods; // per output: how its program computes it, for its doc
  CheckReport checks;
  double derive_seconds = 0, compile_seconds = 0, check_seconds = 0;
};

Derivation derive(const Model& model, const RuleSet& rules, bool run_checks = true);

// No rules: the model's programs come from recursive passes over the body tree, and its
// `equations` stay empty (euler_lagrange() is the reference the tests hold them to).
bool is_exact(const Derivation& d);
// The exact model's equations by Euler-Lagrange on expanded entries: the tests' reference for the
// tree passes. Exponential in the tree's depth: for small models only.
Equations euler_lagrange_reference(const Derivation& d);

// The emitted functions' outputs, flattened row-major: name -> (size, entries).
struct EquationOutputs {
  std::string name;      // mass_matrix, coriolis_matrix, ...
  std::string doc;
  bool uses_qd;
  int rows, cols;
  bool symmetric;        // emit the upper triangle and mirror it
  std::vector<ex> entries;  // the expanded entries; empty for the exact model (is_exact)
};
std::vector<EquationOutputs> equation_outputs(const Derivation& d);
// The same with the entries of `eq` (the reference's, say).
std::vector<EquationOutputs> equation_outputs(const Derivation& d, const Equations& eq);

// The programs of the outputs: entries (flat index, expression), only the upper triangle of a
// symmetric output; with `values`, the parameters are substituted first.
Program compile_output(const EquationOutputs& out, const GiNaC::exmap& values);
// The programs of all equation_outputs(d), `values` folded in (none: run-time parameters). The
// exact model's come from the tree passes (newton_euler.hpp, coriolis.hpp): M by composite rigid
// bodies, C by the recursive Christoffel-consistent pass, C qd and g by Newton-Euler, f and d by
// the propellers' wrenches carried to the root; the rule-rewritten models' from their expanded
// entries. `methods` gets, per output, what its doc adds. A program whose expanded entries are
// bounded by kExpandedTermsBudget terms (Program::expanded_terms_bound) is expanded where that
// takes fewer operations.
constexpr double kExpandedTermsBudget = 20000;
std::vector<Program> compile_outputs(const Derivation& d, const GiNaC::exmap& values, std::vector<std::string>& methods);
// All entries of an output at a state (a symmetric output mirrored), row-major: its program
// compiled with state_slots(model), run on state_array(model, s).
std::vector<double> evaluate_output(const EquationOutputs& out, const CompiledProgram& p, const std::vector<double>& state);

}  // namespace ttgen
