// Stage 3: the thesis's approximations as named rules, each switchable on its own.
// A rule rewrites the per-body energy factors (or, for gyro-dominant-coupling, tells the
// Euler-Lagrange stage which velocity products to keep). Any subset may be combined.
#pragma once

#include "energies.hpp"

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

}  // namespace ttgen
