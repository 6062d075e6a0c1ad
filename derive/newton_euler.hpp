// Stage 4 for the exact model, structure kept: the recursive Newton-Euler algorithm run
// symbolically over the body tree (Luh-Walker-Paul; ROBOTRAN and RobCoGen emit it the same way).
// Every per-body quantity - angular velocity and acceleration, origin acceleration, the wrench
// passed to the parent - becomes a named intermediate in tree order, so the emitted program is
// O(bodies) instead of the expanded O(n^3) Christoffel sums, and its order comes from the tree,
// not from GiNaC's term order.
//
// Only for the exact model: the rules rewrite energies (stage 3), which no longer belong to rigid
// bodies, so the rule-rewritten models keep the Euler-Lagrange path.
#pragma once

#include "kinematics.hpp"
#include "program.hpp"

namespace ttgen {

struct NewtonEulerOptions {
  bool accelerations = true;  // qdd enters (inverse dynamics); false: qdd = 0 (the bias)
  bool gravity = true;        // g0 enters as an upward acceleration of the world
};

// tau = M qdd + C qd + g (or parts of it, per the options) as a Program with outputs 0..n-1.
// The propellers' thrust and drag are not in it: they are the equations' f and d.
// constants: as for Program (the parameter values to fold in, or none for run-time parameters).
Program newton_euler(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                     const GiNaC::exmap& constants);

// The same pass with repeated subtrees outlined (the arms of a multirotor): where siblings'
// subtrees are the same rigid bodies on the same joints, one helper program computes such a
// subtree's part from its mount's motion, and the main program calls it once per sibling, so the
// emitted code holds one arm instead of four. `main` has outputs 0..n-1 (tau), then each call's
// inputs in call order; it reads the calls' outputs as the symbols `Call::outputs`.
struct OutlinedNewtonEuler {
  struct Subtree {
    std::vector<int> bodies;       // the helper's bodies (the first member's), root first
    std::vector<int> coordinates;  // theirs, in body order
    Program program;               // inputs in[0..8] (the mount's motion), in[9 + 3j ..] (s, c, qd of
                                   // coordinate j); outputs: the J torques, then force, moment at the mount
  };
  struct Call {
    int subtree;                           // index into subtrees
    int root;                              // the member's root body
    std::vector<ex> inputs;                // the values passed, in the helper's input order
    std::vector<int> coordinates;          // the member's coordinates, in the helper's order
    std::vector<GiNaC::symbol> outputs;    // what main reads of them: subtree<g>_out_<k>[i]
  };
  Program main{{}, {}};
  std::vector<Subtree> subtrees;
  std::vector<Call> calls;
};
OutlinedNewtonEuler newton_euler_outlined(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                                          const GiNaC::exmap& constants, bool outline = true);

// M by the composite-rigid-body algorithm: each body's subtree lumped into one inertia about its
// joint (leaves to root), each joint's unit-speed momentum carried up to its ancestors' joints.
// Outputs: the upper triangle, index i*n + j (j >= i), as the mass_matrix program.
Program composite_mass_matrix(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants);

}  // namespace ttgen
