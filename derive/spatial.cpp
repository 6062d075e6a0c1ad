#include "spatial.hpp"

#include <string>

namespace ttgen {

ex Intermediates::let(const ex& value) {
  if (GiNaC::is_a<GiNaC::numeric>(value) || GiNaC::is_a<GiNaC::symbol>(value)) return value;
  // `__` names are reserved in model files, so they cannot meet a parameter or coordinate.
  GiNaC::symbol s("__ne" + std::to_string(definitions.size()));
  definitions.push_back({s, value});
  return s;
}

JointGeometry joint_geometry(const Model& model) {
  JointGeometry g;
  for (const Body& body : model.bodies) {
    Vec3 a;
    for (int i = 0; i < 3; ++i) a[i] = exact_decimal(body.axis[i]);
    Vec3 r = body.origin;
    if (body.coordinate >= 0 && body.joint == JointType::Prismatic)
      r = r + model.coordinates[body.coordinate].q * (body.R_parent_mount * a);
    g.axis.push_back(a);
    g.r_PB.push_back(r);
  }
  return g;
}

void own_inertia(const Body& body, ex& mass, Vec3& h, Mat3& J) {
  if (body.massless) return;
  const Vec3& c = body.com;
  mass = body.mass;
  h = body.mass * c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J[i][j] = body.inertia[i][j] + body.mass * ((i == j ? dot(c, c) : ex(0)) - c[i] * c[j]);
}

void add_to_parent(const ex& mass, const Vec3& h, const Mat3& J, const Mat3& R, const Vec3& r, Intermediates& lets,
                   ex& mass_P, Vec3& h_P_sum, Mat3& J_P) {
  const Vec3 h_P = lets.let(R * h);
  const Mat3 RJRt = R * J * transpose(R);
  mass_P += mass;
  h_P_sum = h_P_sum + h_P + mass * r;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j)
      J_P[i][j] = J_P[j][i] = J_P[i][j] + RJRt[i][j] + mass * ((i == j ? dot(r, r) : ex(0)) - r[i] * r[j]) +
                              (i == j ? 2 * dot(r, h_P) : ex(0)) - r[i] * h_P[j] - h_P[i] * r[j];
}

void let_composite(Intermediates& lets, Vec3& h, Mat3& J) {
  h = lets.let(h);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) J[i][j] = J[j][i] = lets.let(J[i][j]);
}

}  // namespace ttgen
