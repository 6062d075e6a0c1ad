#include "derivation.hpp"

#include <chrono>

namespace ttgen {

Derivation derive(const Model& model, const RuleSet& rules, bool checks) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  Derivation d{&model, rules, {}, {}, {}, {}};
  d.kinematics = compute_kinematics(model);
  d.energies = apply_rules(rules, model, compute_energies(model));
  d.equations = euler_lagrange(model, d.kinematics, d.energies, rules);
  const auto t1 = clock::now();
  if (checks) d.checks = run_checks(model, d.equations);
  d.derive_seconds = std::chrono::duration<double>(t1 - t0).count();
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

}  // namespace ttgen
