// The whole derivation, one stage after the other: model -> kinematics -> energies -> rules ->
// Euler-Lagrange -> checks. Each stage reads the model and the previous stage's result.
#pragma once

#include "checks.hpp"

namespace ttgen {

struct Derivation {
  const Model* model;
  RuleSet rules;
  Kinematics kinematics;
  std::vector<BodyEnergy> energies;
  Equations equations;
  CheckReport checks;
  double derive_seconds = 0, check_seconds = 0;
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

}  // namespace ttgen
