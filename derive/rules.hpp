// Stage 3: the thesis's approximations as named rules, each switchable on its own. A rule is a
// transform: of the per-body energy factors before Euler-Lagrange (apply_rules), or of the
// equations after it (apply_equation_rules: the spin-only propellers' gyroscopic torques,
// gyro-dominant-coupling's dropped velocity products). Any subset may be combined.
#pragma once

#include "equations.hpp"

#include <string>
#include <vector>

namespace ttgen {

enum class Rule { SpinDominantPropeller, GyroDominantCoupling, SymmetricShaft, DropPropellerTranslation, AveragedRotor };

struct RuleInfo {
  Rule rule;
  const char* name;     // command-line name
  const char* cites;    // thesis equations it reproduces
  const char* summary;  // what it does
};

// All rules, in the order they are applied and listed.
const std::vector<RuleInfo>& all_rules();

struct RuleSet {
  std::string name;          // "exact", "thesis-ch3", "thesis" or the rules joined by ','
  std::vector<Rule> rules;   // in all_rules() order
  bool has(Rule r) const;
  std::string identifier() const;  // name usable in file names and C++ (thesis-ch3 -> thesis_ch3)
};

// "exact" | "thesis-ch3" | "thesis" | RULE[,RULE...]. Throws InputError naming --rules.
RuleSet parse_rule_set(const std::string& text);

// Whether a rule means anything for a model (all rest on a fast propeller joint), and the
// InputError for a rule set with a rule that does not.
bool rule_applies(Rule rule, const Model& model);
void require_rules_apply(const RuleSet& rules, const Model& model);

// Applies the rules that rewrite energies (all but gyro-dominant-coupling, which acts on C).
std::vector<BodyEnergy> apply_rules(const RuleSet& rules, const Model& model, std::vector<BodyEnergy> energies);

// The rules at the level of bodies, for the recursive tree passes (the derivation's path):
//  - `kinetic`: the bodies as the kinetic energy sees them. A spin-only propeller keeps its mass
//    and CoM but no rotational inertia (its spin energy and gyroscope come separately); with
//    drop-propeller-translation a propeller keeps its rotational inertia but no mass, which moves
//    to the deepest frame that only translates (the base's x, y, z), as a point at its origin;
//  - `potential`: the bodies as the potential energy sees them (mass and CoM only matter there);
//  - `spins`: each spin-only propeller's 1/2 (a^T I a) gd^2 and its gyroscope h = gd R_SP I a;
//  - `drop_slow_velocity_products`: gyro-dominant-coupling, done on C's entries by the pass.
struct SpinOnlyPropeller {
  int body, coordinate;
  ex spin_inertia;  // a^T I a
  Vec3 h_parent;    // h in the parent's (shaft's) axes
};
struct RuledBodies {
  Model kinetic, potential;
  std::vector<SpinOnlyPropeller> spins;
  bool drop_slow_velocity_products = false;
};
RuledBodies apply_rules_to_bodies(const RuleSet& rules, const Model& model, const Kinematics& kin,
                                  const std::vector<BodyEnergy>& energies);

// Whether apply_equation_rules rewrites C (and so forms C qd again).
bool rewrites_coriolis(const RuleSet& rules);

// Applies the rules that rewrite the equations, to what Euler-Lagrange derived from `energies`
// (the tests' reference for apply_rules_to_bodies and the passes):
//  - spin-dominant-propeller: a spin-only propeller's energy has no gyroscopic coupling, so its
//    torque -J_S^T (omega_S x h), h = gd I_P a, enters C as the skew C_gyro = -J_S^T [h]x J_S
//    (eq. 3.47-3.52, 4.60; the terms sit in the slow speed's column, as in 3.55);
//  - gyro-dominant-coupling: the velocity products with no propeller speed move from C to
//    C_dropped (4.10-4.12), c_ijk kept only if j or k is a fast joint.
Equations apply_equation_rules(const RuleSet& rules, const Model& model, const Kinematics& kin,
                               const std::vector<BodyEnergy>& energies, Equations eq);

}  // namespace ttgen
