// Stage 5: structural checks of the derived equations.
//   M positive definite (smallest eigenvalue at sample states; M is symmetric by construction:
//   its upper triangle is assembled and mirrored, so that is not checked);
//   Mdot - 2C skew-symmetric: evaluated at sample states on every model, with Mdot from the M
//   program by forward-mode differentiation (dual numbers); proved symbolically (trigonometric
//   canonical form) where that is cheap, on small models. Where it is not skew, the residual is
//   compared with what gyro-dominant-coupling dropped, which is its origin.
// The checks read only the compiled programs, whichever stage made them (the recursive tree
// passes or the rule-rewritten Euler-Lagrange entries).
#pragma once

#include "equations.hpp"
#include "program.hpp"

#include <random>

namespace ttgen {

struct State {
  std::vector<double> q, qd;
};

// Deterministic sample states: positions uniform in each coordinate's range (the model file's
// `range`; +-pi and +-1 m by default), slow speeds in [-2, 2] rad/s (m/s), propeller speeds of
// 200-400 rad/s in their nominal spin direction.
std::vector<State> sample_states(const Model& model, int count, unsigned seed);

// Symbol name -> value for a state (q, qd, s_q, c_q), to substitute into expressions.
std::map<std::string, double> state_inputs(const Model& model, const State& s);

// The input slots of a model's state for a CompiledProgram: 4 per coordinate, q, qd, sin q, cos q,
// and a state's values in that order.
std::map<std::string, int> state_slots(const Model& model);
std::vector<double> state_array(const Model& model, const State& s);
// Every symbol a program of the model can read, by name: the parameters and each coordinate's
// q, qd, qdd, sin q and cos q (to read a program back as expressions: Program::expressions).
std::map<std::string, ex> input_symbols(const Model& model);

struct CheckReport {
  bool M_positive_definite = false;
  double M_min_eigenvalue = 0;       // smallest over the samples
  bool skew = false;
  std::string skew_method;           // "symbolic" or "numeric, N states"
  double skew_residual = 0;          // max |(N + N^T)_ij| / max |Mdot_ij| over samples, N = Mdot - 2C
  std::string skew_worst_entry;      // coordinates of the largest residual entry
  bool residual_from_dropped_terms = false;  // residual == 2 (C_dropped + C_dropped^T)
  int samples = 0;
};

// What the checks read: the mass matrix (upper triangle) and Coriolis matrix programs with the
// parameters baked in; optionally the same with the parameters as symbols, for the exact proof;
// and the terms gyro-dominant-coupling removed from C, if any, as a program.
struct CheckedPrograms {
  const Program* M_upper = nullptr;
  const Program* C = nullptr;
  const Program* M_upper_symbolic = nullptr;  // both or neither: the skew property is then proved exactly
  const Program* C_symbolic = nullptr;
  const Program* C_dropped = nullptr;  // entries i*n + j, parameters baked
};

// A model whose entries are cheap to expand: at most 6 coordinates and at most 3 revolute joints
// on any path from the world. Every angle on a path multiplies the expanded size of the entries
// below it (its sine and cosine enter every term), so the expansion grows exponentially with the
// depth: a 4-link spatial chain takes 0.5 s, 6 links 28 s. Only such models are proved
// symbolically and have their programs expanded where smaller.
bool cheap_to_expand(const Model& model);

CheckReport run_checks(const Model& model, const CheckedPrograms& programs, int samples = 20);

}  // namespace ttgen
