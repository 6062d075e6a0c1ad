// Stage 5: structural checks of the derived equations.
//   M positive definite (smallest eigenvalue at sample states; M is symmetric by construction:
//   its upper triangle is assembled and mirrored, so that is not checked);
//   Mdot - 2C skew-symmetric: proved symbolically (trigonometric canonical form) for small
//   models, otherwise by evaluating the symmetric part at sample states. Where it is not skew,
//   the residual is compared with what gyro-dominant-coupling dropped, which is its origin.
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

// M_upper and C: the compiled mass matrix (upper triangle) and Coriolis matrix, parameters baked.
// Mdot is evaluated exactly by a complex step through M_upper: Mdot = Im M(q + i h qd) / h.
CheckReport run_checks(const Model& model, const Equations& eq, const Program& M_upper, const Program& C,
                       int samples = 20);

}  // namespace ttgen
