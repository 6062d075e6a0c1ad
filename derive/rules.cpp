#include "rules.hpp"

#include <algorithm>
#include <set>
#include <sstream>

namespace ttgen {

const std::vector<RuleInfo>& all_rules() {
  static const std::vector<RuleInfo> rules = {
      {Rule::SpinDominantPropeller, "spin-dominant-propeller", "3.38, 3.47-3.52, 4.51, 4.60",
       "propeller rotational energy 1/2 I_P^z gd^2; its gyroscopic torque on the slow joints kept as "
       "C_gyro = -J_S^T [h]x J_S with h = gd I_P p3 (alpha_dot/gamma_dot, beta_dot/gamma_dot << 1)"},
      {Rule::GyroDominantCoupling, "gyro-dominant-coupling", "4.10-4.12, sec. 4.2, 4.4, 4.5.1",
       "drop velocity products that contain no propeller speed (Coriolis, centrifugal, and the arc "
       "and shaft gyroscopic torques)"},
      {Rule::SymmetricShaft, "symmetric-shaft", "3.30, 4.33", "shaft inertia I_S^z := I_S^x"},
      {Rule::DropPropellerTranslation, "drop-propeller-translation", "3.38, sec. 3.2.5, 4.3.3, 5.1.1",
       "propeller translational energy and parallel-axis terms dropped; its mass still moves with "
       "the base's translation (5.17)"},
      {Rule::AveragedRotor, "averaged-rotor", "(beyond the thesis)",
       "propeller mass distribution averaged over a revolution about its spin axis (I_P^x, I_P^y -> "
       "their mean, products of inertia and CoM offset across the axis -> 0): removes gamma"},
  };
  return rules;
}

bool RuleSet::has(Rule r) const { return std::find(rules.begin(), rules.end(), r) != rules.end(); }

std::string RuleSet::identifier() const {
  std::string id = name;
  std::replace(id.begin(), id.end(), '-', '_');
  std::replace(id.begin(), id.end(), ',', '_');
  return id;
}

namespace {

// The named rule sets. Returns false for a name that is not one.
bool named_set(const std::string& name, std::vector<Rule>& rules) {
  if (name == "exact") rules = {};
  else if (name == "thesis-ch3") rules = {Rule::SpinDominantPropeller, Rule::SymmetricShaft};
  else if (name == "thesis")
    rules = {Rule::SpinDominantPropeller, Rule::GyroDominantCoupling, Rule::SymmetricShaft,
             Rule::DropPropellerTranslation};
  else return false;
  return true;
}

}  // namespace

RuleSet parse_rule_set(const std::string& text) {
  std::vector<Rule> chosen;
  if (!named_set(text, chosen)) {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto& rules = all_rules();
      const auto it = std::find_if(rules.begin(), rules.end(), [&](const RuleInfo& r) { return item == r.name; });
      if (it == rules.end()) {
        // A set name inside a list is known, just misplaced: say so instead of "unknown".
        std::vector<Rule> unused;
        if (named_set(item, unused))
          throw InputError("--rules: '" + item + "' is a rule set, not a rule: give a set alone (--rules " + item +
                           "), or list rules joined by ','");
        std::string list = "exact, thesis-ch3, thesis";
        for (const auto& r : rules) list += std::string(", ") + r.name;
        throw InputError("--rules: unknown rule or rule set '" + item + "' (expected one of: " + list +
                         ", or rules joined by ',')");
      }
      if (std::find(chosen.begin(), chosen.end(), it->rule) != chosen.end())
        throw InputError("--rules: rule '" + item + "' given twice");
      chosen.push_back(it->rule);
    }
  }
  // Canonical order; a list equal to a named set takes the set's name.
  RuleSet set;
  for (const auto& r : all_rules())
    if (std::find(chosen.begin(), chosen.end(), r.rule) != chosen.end()) set.rules.push_back(r.rule);
  for (const char* name : {"exact", "thesis-ch3", "thesis"}) {
    std::vector<Rule> named;
    named_set(name, named);
    if (named == set.rules) {
      set.name = name;
      return set;
    }
  }
  for (const auto& r : all_rules())
    if (set.has(r.rule)) set.name += (set.name.empty() ? "" : ",") + std::string(r.name);
  return set;
}

namespace {

bool carries_propeller(const Model& model, int body) {
  for (const auto& b : model.bodies)
    if (b.parent == body && b.propeller) return true;
  return false;
}

// The propeller's mass distribution averaged over a revolution about its (body z) spin axis.
// Averaging is done on the inertia about the hub (a point on the axis), then moved back to the
// averaged centre of mass, so the parallel-axis part of an off-axis CoM is kept exactly.
void average_about_spin_axis(BodyEnergy& e, const std::array<double, 3>& axis) {
  if (!(axis[0] == 0 && axis[1] == 0 && axis[2] == 1))
    throw InputError("averaged-rotor: propeller axis must be the body z axis");
  const ex m = e.mass;
  const Vec3& c = e.com;
  Mat3 I_hub;  // I_O = I_c + m (|c|^2 E - c c^T)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) I_hub[i][j] = e.inertia[i][j] + m * ((i == j ? dot(c, c) : ex(0)) - c[i] * c[j]);
  const ex transverse = (I_hub[0][0] + I_hub[1][1]) / 2;
  const Vec3 c_avg = {0, 0, c[2]};
  Mat3 I_avg_hub = {Vec3{transverse, 0, 0}, Vec3{0, transverse, 0}, Vec3{0, 0, I_hub[2][2]}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      e.inertia[i][j] = I_avg_hub[i][j] - m * ((i == j ? dot(c_avg, c_avg) : ex(0)) - c_avg[i] * c_avg[j]);
  e.com = c_avg;
}

}  // namespace

bool rule_applies(Rule, const Model& model) {
  // Every rule rests on a fast propeller (a spin orders of magnitude above the other speeds).
  for (const auto& k : model.coordinates)
    if (k.fast) return true;
  return false;
}

void require_rules_apply(const RuleSet& rules, const Model& model) {
  for (const auto& info : all_rules())
    if (rules.has(info.rule) && !rule_applies(info.rule, model))
      throw InputError("--rules: rule '" + std::string(info.name) + "' does not apply to " + model.file + " (variant " +
                       model.variant + "): it rests on a fast propeller joint, and the model has none; use exact");
}

std::vector<BodyEnergy> apply_rules(const RuleSet& rules, const Model& model, std::vector<BodyEnergy> energies) {
  for (auto& e : energies) {
    const Body& body = model.bodies[e.body];
    const bool propeller = body.propeller.has_value();
    if (rules.has(Rule::SymmetricShaft) && carries_propeller(model, e.body)) e.inertia[2][2] = e.inertia[0][0];
    if (rules.has(Rule::AveragedRotor) && propeller) average_about_spin_axis(e, body.axis);
    if (rules.has(Rule::SpinDominantPropeller) && propeller) e.rotation = BodyEnergy::Rotation::SpinOnly;
    if (rules.has(Rule::DropPropellerTranslation) && propeller) e.translation = BodyEnergy::Translation::BaseOnly;
  }
  return energies;
}

namespace {

// -J_S^T [h]x J_S for each spin-only propeller, h = gd R_SP I_P a in the shaft's (S) axes.
void add_propeller_gyroscopes(const Model& model, const Kinematics& kin, const std::vector<BodyEnergy>& energies,
                              Equations& eq) {
  const int n = model.size();
  ExMatrix gyro(n, ExVector(n, ex(0)));
  for (const auto& e : energies) {
    if (e.rotation != BodyEnergy::Rotation::SpinOnly) continue;
    const Body& body = model.bodies[e.body];
    if (body.parent < 0) continue;
    const BodyKinematics& bk = kin.bodies[e.body];
    const Jacobian& J_S = kin.bodies[body.parent].J_omega;
    const Vec3 h_S = model.coordinates[body.coordinate].qd * (bk.R_PB * (e.inertia * bk.J_omega[body.coordinate]));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j && !is_zero(J_S[i]) && !is_zero(J_S[j])) gyro[i][j] += -dot(J_S[i], cross(h_S, J_S[j]));
  }
  // Canonical terms added to a canonical entry stay canonical: only the small part is expanded.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (!gyro[i][j].is_zero()) eq.C[i][j] += trig_canonical(gyro[i][j], model);
}

// Moves the terms of C_ij with no fast speed to C_dropped, unless j is fast. C is linear in qd,
// so each term of the canonical (expanded) entry carries one speed: this is c_ijk's split by k.
void drop_slow_velocity_products(const Model& model, Equations& eq) {
  const int n = model.size();
  std::set<ex, GiNaC::ex_is_less> fast_speeds;
  for (const auto& k : model.coordinates)
    if (k.fast) fast_speeds.insert(k.qd);
  // A term of the expanded entry is a product: a fast speed is one of its symbol factors, or
  // inside one of the other factors (searched only for those, GiNaC's has() is slow).
  const auto in_factor = [&](const ex& f) {
    if (GiNaC::is_a<GiNaC::symbol>(f)) return fast_speeds.count(f) > 0;
    for (const ex& qd : fast_speeds)
      if (f.has(qd)) return true;
    return false;
  };
  const auto has_fast_speed = [&](const ex& term) {
    if (!GiNaC::is_exactly_a<GiNaC::mul>(term)) return in_factor(term);
    for (size_t f = 0; f < term.nops(); ++f)
      if (in_factor(term.op(f))) return true;
    return false;
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (model.coordinates[j].fast || eq.C[i][j].is_zero()) continue;
      const ex e = eq.C[i][j].expand();
      GiNaC::exvector kept, dropped;
      for (size_t t = 0; t < (GiNaC::is_exactly_a<GiNaC::add>(e) ? e.nops() : 1); ++t) {
        const ex term = GiNaC::is_exactly_a<GiNaC::add>(e) ? e.op(t) : e;
        (has_fast_speed(term) ? kept : dropped).push_back(term);
      }
      eq.C[i][j] = GiNaC::add(kept);
      eq.C_dropped[i][j] = GiNaC::add(dropped);
    }
}

}  // namespace

RuledBodies apply_rules_to_bodies(const RuleSet& rules, const Model& model, const Kinematics& kin,
                                  const std::vector<BodyEnergy>& energies) {
  RuledBodies r{model, model, {}, rules.has(Rule::GyroDominantCoupling)};
  // The deepest frame above each body that only translates (no revolute joint at or above it).
  std::vector<int> translating(model.bodies.size(), -1);
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    const bool only_slides = (body.parent < 0 || translating[body.parent] == body.parent) && body.joint != JointType::Revolute;
    translating[b] = only_slides ? static_cast<int>(b) : (body.parent >= 0 ? translating[body.parent] : -1);
  }
  const Mat3 none{zero3(), zero3(), zero3()};
  for (const BodyEnergy& e : energies) {
    Body& kinetic = r.kinetic.bodies[e.body];
    Body& potential = r.potential.bodies[e.body];
    kinetic.mass = potential.mass = e.mass;
    kinetic.com = potential.com = e.com;
    kinetic.inertia = potential.inertia = e.inertia;
    if (e.rotation == BodyEnergy::Rotation::SpinOnly) {
      const Body& body = model.bodies[e.body];
      const Coordinate& k = model.coordinates[body.coordinate];
      const Vec3& a = kin.bodies[e.body].J_omega[body.coordinate];
      r.spins.push_back({e.body, body.coordinate, dot(a, e.inertia * a), k.qd * (kin.bodies[e.body].R_PB * (e.inertia * a))});
      kinetic.inertia = none;
    }
    if (e.translation == BodyEnergy::Translation::BaseOnly) {
      const int frame = translating[e.body];
      if (frame >= 0) {  // else the base does not translate, and neither does this mass
        Body& carrier = r.kinetic.bodies[frame];
        if (carrier.massless) carrier.mass = 0, carrier.com = zero3(), carrier.inertia = none;
        // The point mass at the carrier's origin: its CoM moves towards it, its inertia gains the parallel axis.
        const ex m0 = carrier.mass, m = m0 + e.mass;
        const Vec3 com = (1 / m) * (m0 * carrier.com);
        const Vec3 d0 = carrier.com - com, d1 = zero3() - com;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            carrier.inertia[i][j] += m0 * ((i == j ? dot(d0, d0) : ex(0)) - d0[i] * d0[j]) +
                                     e.mass * ((i == j ? dot(d1, d1) : ex(0)) - d1[i] * d1[j]);
        carrier.mass = m;
        carrier.com = com;
        carrier.massless = false;
      }
      kinetic.mass = 0;
      kinetic.com = zero3();
    }
  }
  return r;
}

bool rewrites_coriolis(const RuleSet& rules) {
  return rules.has(Rule::SpinDominantPropeller) || rules.has(Rule::GyroDominantCoupling);
}

Equations apply_equation_rules(const RuleSet& rules, const Model& model, const Kinematics& kin,
                               const std::vector<BodyEnergy>& energies, Equations eq) {
  const bool changed = rewrites_coriolis(rules);
  if (rules.has(Rule::SpinDominantPropeller)) add_propeller_gyroscopes(model, kin, energies, eq);
  if (rules.has(Rule::GyroDominantCoupling)) drop_slow_velocity_products(model, eq);
  if (changed) eq.Cqd = times_qd(model, eq.C);
  return eq;
}

}  // namespace ttgen
