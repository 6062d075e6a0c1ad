// Stage 4 for the exact model, structure kept: the Coriolis matrix C(q, qd) by a recursive pass
// over the body tree, Christoffel-consistent (Echeandia and Wensing 2021; Pinocchio's
// computeCoriolisMatrix is the same algorithm). With each body's spatial inertia I_b, velocity v_b,
// and Jacobian J_b (world-frame Plücker coordinates),
//   C = sum_b J_b^T (I_b dJ_b/dt + B_b J_b),  B_b m = 1/2 [v_b x* (I_b m) - I_b (v_b x m) + m x* (I_b v_b)],
// which makes Mdot - 2C skew by construction and equals the Christoffel-symbol C of M. Summed
// over subtrees (composite I_c and B_c, leaves to root), entry (r, s) is
//   S_r . (I_c,r dS_s/dt + B_c,r S_s)  if s is r or above it,   S_r . F_s, F_s = I_c,s dS_s/dt + B_c,s S_s,  if r is above s,
// and 0 for unrelated joints: O(n d) entries of O(1) work each for n joints of depth d, with every
// vector in one body's own axes (the dot products do not depend on the frame).
#pragma once

#include "spatial.hpp"

#include <map>

namespace ttgen {

// Outputs: every structurally nonzero C_ij at i*n + j. constants: as for Program.
Program coriolis_matrix(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants);

// The pass for the rule-rewritten models (rules.hpp), on their bodies:
//  - speed_kept[k] false takes coordinate k's speed as 0 (the C entries of the fast speeds alone);
//  - a gyroscope adds -J_S^T [h]x J_S, J_S the angular-velocity Jacobian of `body`'s parent and h
//    (in the parent's axes) a spin-only propeller's angular momentum.
struct Gyroscope {
  int body;
  Vec3 h_parent;
};
struct CoriolisOptions {
  std::vector<bool> speed_kept;  // per coordinate; empty: all kept
  bool bodies = true;            // false: the gyroscopes' entries alone
  std::vector<Gyroscope> gyroscopes;
};
// The structurally nonzero entries (i*n + j -> expression over the definitions of `lets`).
std::map<int, ex> coriolis_entries(const Model& model, const Kinematics& kin, const CoriolisOptions& options,
                                   Intermediates& lets);

}  // namespace ttgen
