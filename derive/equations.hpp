// Stage 4: Euler-Lagrange. From the (rule-rewritten) energies:
//   M = sum_b m J_v^T J_v + J_w^T I J_w          (= d^2 T / dqd dqd, assembled body by body)
//   C_ij = sum_k c_ijk qd_k,  c_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)   (Christoffel)
//   g = dU/dq,  f = -J_hub^T F_thrust,  d = -J_w^T tau_drag   (virtual work)
// so that M qdd + C qd + f + d + g = tau. The rules that act on the equations (the spin-only
// propellers' gyroscopes, gyro-dominant-coupling) then rewrite C: rules.hpp.
// M is assembled on GiNaC expressions; its derivatives, the Christoffel sums and C qd run on the
// flat polynomials of polynomial.hpp, and every entry comes out expanded and trig-canonical.
#pragma once

#include "energies.hpp"

namespace ttgen {

using ExMatrix = std::vector<std::vector<ex>>;
using ExVector = std::vector<ex>;

struct Equations {
  ExMatrix M, C;
  ExVector Cqd, f, d, g;
  ExMatrix C_dropped;  // terms gyro-dominant-coupling removed from C (zero otherwise)
};

// with_Cqd false leaves Cqd empty: for the rules that rewrite C and form C qd after (rules.hpp).
Equations euler_lagrange(const Model& model, const Kinematics& kin, const std::vector<BodyEnergy>& energies,
                         bool with_Cqd = true);

// C qd, entry by entry in canonical form.
ExVector times_qd(const Model& model, const ExMatrix& C);

// Mdot = sum_k dM/dq_k qd_k (not canonical; for the small models' symbolic skew check).
ExMatrix mass_matrix_derivative(const Model& model, const Equations& eq);

}  // namespace ttgen
