#include "energies.hpp"

namespace ttgen {

std::vector<BodyEnergy> compute_energies(const Model& model) {
  std::vector<BodyEnergy> out;
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    if (body.massless) continue;
    BodyEnergy e;
    e.body = static_cast<int>(b);
    e.mass = body.mass;
    e.com = body.com;
    e.inertia = body.inertia;
    out.push_back(e);
  }
  return out;
}

Jacobian com_jacobian(const BodyEnergy& e, const BodyKinematics& bk) {
  Jacobian J(bk.J_v.size());
  for (size_t j = 0; j < J.size(); ++j) J[j] = bk.J_v[j] + cross(bk.J_omega[j], e.com);
  return J;
}

Vec3 com_position_N(const BodyEnergy& e, const BodyKinematics& bk) { return bk.p_NB + bk.R_NB * e.com; }

ex potential_energy(const BodyEnergy& e, const BodyKinematics& bk, const Model& model) {
  return e.mass * model.gravity * com_position_N(e, bk)[2];
}

}  // namespace ttgen
