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
  bool velocities = true;     // qd enters; false: qd = 0 (with gravity alone: g)
};

// tau = M qdd + C qd + g (or parts of it, per the options) as a Program with outputs 0..n-1.
// The propellers' thrust and drag are not in it: they are the equations' f and d.
// constants: as for Program (the parameter values to fold in, or none for run-time parameters).
Program newton_euler(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                     const GiNaC::exmap& constants);

// The propellers' thrust (c_p qd^2 along the spin axis, at the hub) or drag torque (-c_t qd |qd|
// about it), as the equations' f or d: minus their generalized force, by one backward pass of
// the wrenches from the propellers to the root. Outputs 0..n-1.
enum class PropellerForce { Thrust, Drag };
Program propeller_forces(const Model& model, const Kinematics& kin, PropellerForce which, const GiNaC::exmap& constants);

// A program with repeated subtrees outlined (the arms of a multirotor): where siblings' subtrees
// are the same rigid bodies on the same revolute joints, one helper program computes such a
// subtree's part, and the main program calls it once for all the siblings, one lane each (the
// emitted helper loops over the lanes, which the compiler vectorizes: the arms side by side), so
// the emitted code holds one arm instead of four. `main` has its own outputs, then each call's
// inputs in call order (from `first_call_input` on); it reads the calls' outputs as the symbols
// `Call::outputs`.
struct OutlinedProgram {
  struct Subtree {
    std::string function;          // the helper's name: subtree<g>_newton_euler, subtree<g>_composite_inertia
    std::string doc;               // what its in[] and out[] hold
    std::vector<int> bodies;       // the helper's bodies (the first member's), root first
    std::vector<int> coordinates;  // theirs, in body order
    int lanes = 0;                 // its calls, one lane each
    Program program;               // inputs helper_input(i), outputs out[i]
  };
  struct Call {
    int subtree;                         // index into subtrees
    int root;                            // the member's root body
    int lane;                            // its lane in the helper's run: 0 .. lanes - 1
    std::vector<ex> inputs;              // the values passed, in the helper's input order
    std::vector<int> coordinates;        // the member's coordinates, in the helper's order
    std::vector<GiNaC::symbol> outputs;  // what main reads: call_output(...)
  };
  Program main{{}, {}};
  int first_call_input = 0;
  std::vector<Subtree> subtrees;
  std::vector<Call> calls;
};

// The names the emitted code gives a helper's data: one struct per helper holds every lane's
// inputs and outputs, in[i][lane] and out[i][lane]; main fills a local one, lanes_variable, and
// the helper reads it through the pointer io.
std::string lanes_variable(const OutlinedProgram::Subtree& subtree);  // <function>_io
std::string helper_input(int i);                                      // io->in[i][lane]
std::string call_output(const OutlinedProgram::Subtree& subtree, int i, int lane);  // <function>_io.out[i][lane]

// newton_euler outlined: outputs 0..n-1 (tau). A helper's in[0..8] is its mount's angular
// velocity, its derivative and the pivot's acceleration, in the mount's axes, then per coordinate
// s, c, the speed and, with options.accelerations, the acceleration; its out[] the J torques, then
// the force and the moment about the pivot that the mount exerts on it, in the mount's axes.
OutlinedProgram newton_euler_outlined(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                                      const GiNaC::exmap& constants, bool outline = true);

// composite_mass_matrix outlined: outputs as composite_mass_matrix's (i*n + j, j >= i). A helper's
// in[2j], in[2j + 1] are s and c of coordinate j; its out[] the subtree's inertia about the pivot
// (xx, xy, xz, yy, yz, zz) and first moment (3), in the mount's axes, then each joint's unit-speed
// momentum there (force 3, moment 3), then the M entries among its own coordinates (upper, by rows).
OutlinedProgram composite_mass_matrix_outlined(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants);

// M by the composite-rigid-body algorithm: each body's subtree lumped into one inertia about its
// joint (leaves to root), each joint's unit-speed momentum carried up to its ancestors' joints.
// Outputs: the upper triangle, index i*n + j (j >= i), as the mass_matrix program.
Program composite_mass_matrix(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants);

}  // namespace ttgen
