// MJCF (MuJoCo XML) export of a loaded model, for cross-checking the derived equations against an
// independent rigid-body engine (tests/test_mujoco.cpp) or simulating the model in MuJoCo.
//
// The model is written with the chosen parameter set's values (numbers, 17 significant digits):
//   - one MuJoCo joint per generalized coordinate, named after it (slide for prismatic, hinge for
//     revolute), so that MuJoCo's qpos/qvel are our q/qd in our coordinate order (bodies are
//     written depth-first in model order; for a model whose bodies are listed depth-first, as
//     ours are, this is the model order). Fixed (variant-locked) joints are welds (no joint);
//   - a massless body without a propeller whose only child sits at its origin with no mount
//     rotation is merged into that child: its joints come first in the child's joint list (MuJoCo
//     composes a body's joints in order, each about the frame left by the previous ones), so the
//     base's x, y, z slides and its psi, theta, phi hinges (about z, y, x) live in one body "base";
//   - massive bodies carry <inertial> with the principal axes of the CoM inertia tensor computed
//     here (not fullinertia: MuJoCo 2.2.2's own diagonalization loses ~1e-6 kg m^2 on small
//     products of inertia); massless bodies get no inertial;
//   - every propeller body has a site "hub_<body>" at its origin (the hub, where the thrust acts);
//     the thrust and drag coefficients are noted in a comment (MuJoCo has no propeller element);
//   - gravity 0 0 -g0, contacts disabled, no damping, armature, friction loss, stiffness or limits.
#pragma once

#include "model.hpp"

#include <string>

namespace ttgen {

// Throws std::runtime_error if a geometric or inertial quantity does not evaluate to a number
// with the chosen parameter set.
std::string to_mjcf(const Model& model);

}  // namespace ttgen
