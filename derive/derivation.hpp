// The whole derivation, one stage after the other: model -> kinematics -> energies -> rules ->
// Euler-Lagrange -> compiled programs -> checks. Each stage reads the model and the previous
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

// The emitted functions' outputs, flattened row-major: name -> (size, entries).
struct EquationOutputs {
  std::string name;      // mass_matrix, coriolis_matrix, ...
  std::string doc;
  bool uses_qd;
  int rows, cols;
  bool symmetric;        // emit the upper triangle and mirror it
  std::vector<ex> entries;
};
std::vector<EquationOutputs> equation_outputs(const Derivation& d);

// The programs of the outputs: entries (flat index, expression), only the upper triangle of a
// symmetric output; with `values`, the parameters are substituted first.
Program compile_output(const EquationOutputs& out, const GiNaC::exmap& values);
// The programs of all equation_outputs(d), `values` folded in (none: run-time parameters). The
// exact model (no rules) keeps its tree structure: C qd by Newton-Euler, and M by composite rigid
// bodies where that takes fewer operations than the expanded entries (newton_euler.hpp). `methods`
// gets, per output, what its doc adds ("" for the expanded Euler-Lagrange entries).
std::vector<Program> compile_outputs(const Derivation& d, const GiNaC::exmap& values, std::vector<std::string>& methods);
// All entries of an output at a state (a symmetric output mirrored), row-major: its program
// compiled with state_slots(model), run on state_array(model, s).
std::vector<double> evaluate_output(const EquationOutputs& out, const CompiledProgram& p, const std::vector<double>& state);

}  // namespace ttgen
