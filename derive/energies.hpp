// Stage 2: energies. Per body, the factors of its kinetic and potential energy
//   T_b = 1/2 m |v_com|^2 + 1/2 omega^T I omega,   U_b = m g0 z_com,
// as the mass properties plus the Jacobians from the kinematics. The rules (stage 3) rewrite
// these factors; the Euler-Lagrange stage (4) assembles M, C, g from them.
#pragma once

#include "kinematics.hpp"

namespace ttgen {

struct BodyEnergy {
  int body = -1;           // index into Model::bodies
  ex mass;
  Vec3 com;                // centre of mass in body axes
  Mat3 inertia;            // about the centre of mass, body axes
  // How the rules left the energy (both "Full" for the exact model):
  enum class Rotation { Full, SpinOnly } rotation = Rotation::Full;            // spin-dominant-propeller
  enum class Translation { Full, BaseOnly } translation = Translation::Full;  // drop-propeller-translation
};

std::vector<BodyEnergy> compute_energies(const Model& model);

// Jacobian of the centre-of-mass velocity in body axes (without inertial columns):
// v_com = v_origin + omega x com.
Jacobian com_jacobian(const BodyEnergy& e, const BodyKinematics& bk);
// Centre of mass in N.
Vec3 com_position_N(const BodyEnergy& e, const BodyKinematics& bk);
// U_b = m g0 z_com.
ex potential_energy(const BodyEnergy& e, const BodyKinematics& bk, const Model& model);

}  // namespace ttgen
