#include "newton_euler.hpp"

#include <algorithm>
#include <string>

namespace ttgen {
namespace {

// Hands out the named intermediates: every component that is not already an atom becomes one.
class Intermediates {
 public:
  ex let(const ex& value) {
    if (GiNaC::is_a<GiNaC::numeric>(value) || GiNaC::is_a<GiNaC::symbol>(value)) return value;
    // `__` names are reserved in model files, so they cannot meet a parameter or coordinate.
    GiNaC::symbol s("__ne" + std::to_string(definitions.size()));
    definitions.push_back({s, value});
    return s;
  }
  Vec3 let(const Vec3& v) { return {let(v[0]), let(v[1]), let(v[2])}; }
  std::vector<Program::Definition> definitions;
};

// Each body's joint axis (exact entries) and its pivot in the parent's axes (a prismatic joint
// slides it along the mounted axis), as compute_kinematics places them.
struct JointGeometry {
  std::vector<Vec3> axis, r_PB;
};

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

struct BodyMotion {
  Vec3 omega_BN, omega_dot_BN, a_B;  // in B axes: angular velocity, its derivative, origin acceleration
};

}  // namespace

Program newton_euler(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                     const GiNaC::exmap& constants) {
  const size_t bodies = model.bodies.size();
  Intermediates lets;
  // The world's acceleration is -gravity: g0 upwards, in N axes.
  const Vec3 a_N = options.gravity ? Vec3{0, 0, model.gravity} : zero3();

  // Forward pass, parents before children: motion of each body from its parent's.
  std::vector<BodyMotion> motion(bodies);
  const JointGeometry joints = joint_geometry(model);
  const std::vector<Vec3>&axis = joints.axis, &r_PB = joints.r_PB;
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    const Mat3& R_PB = kin.bodies[b].R_PB;
    const BodyMotion parent = body.parent >= 0 ? motion[body.parent] : BodyMotion{zero3(), zero3(), a_N};
    const Vec3& a = axis[b];
    const Vec3& r = r_PB[b];
    BodyMotion m;
    const Vec3 omega_PN_B = lets.let(transpose_times(R_PB, parent.omega_BN));
    m.omega_BN = omega_PN_B;
    m.omega_dot_BN = transpose_times(R_PB, parent.omega_dot_BN);
    // The pivot's acceleration, carried from the parent's origin.
    m.a_B = transpose_times(
        R_PB, parent.a_B + cross(parent.omega_dot_BN, r) + cross(parent.omega_BN, cross(parent.omega_BN, r)));
    if (body.coordinate >= 0) {
      const Coordinate& k = model.coordinates[body.coordinate];
      const ex qdd = options.accelerations ? ex(k.qdd) : ex(0);
      const Vec3 a_joint = k.qd * a;
      if (body.joint == JointType::Revolute) {
        m.omega_BN = omega_PN_B + a_joint;
        m.omega_dot_BN = m.omega_dot_BN + qdd * a + cross(omega_PN_B, a_joint);
      } else {
        m.a_B = m.a_B + 2 * cross(omega_PN_B, a_joint) + qdd * a;
      }
    }
    m.omega_BN = lets.let(m.omega_BN);
    m.omega_dot_BN = lets.let(m.omega_dot_BN);
    m.a_B = lets.let(m.a_B);
    motion[b] = m;
  }

  // Backward pass, children before parents: the force f_B and moment n_B (about B's origin) the
  // parent exerts on B, in B axes, from B's own inertial wrench and its children's.
  std::vector<Vec3> f_B(bodies, zero3()), n_B(bodies, zero3());
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (body.massless) continue;
    const BodyMotion& m = motion[b];
    const Vec3 a_com = m.a_B + cross(m.omega_dot_BN, body.com) + cross(m.omega_BN, cross(m.omega_BN, body.com));
    const Vec3 F = lets.let(body.mass * a_com);
    f_B[b] = F;
    n_B[b] = body.inertia * m.omega_dot_BN + cross(m.omega_BN, body.inertia * m.omega_BN) + cross(body.com, F);
  }
  std::vector<std::pair<int, ex>> tau;
  for (size_t b = bodies; b-- > 0;) {
    const Body& body = model.bodies[b];
    f_B[b] = lets.let(f_B[b]);
    n_B[b] = lets.let(n_B[b]);
    if (body.coordinate >= 0)
      tau.emplace_back(body.coordinate, dot(axis[b], body.joint == JointType::Revolute ? n_B[b] : f_B[b]));
    if (body.parent < 0) continue;
    const Mat3& R_PB = kin.bodies[b].R_PB;
    const Vec3 f_P = lets.let(R_PB * f_B[b]);
    f_B[body.parent] = f_B[body.parent] + f_P;
    n_B[body.parent] = n_B[body.parent] + R_PB * n_B[b] + cross(r_PB[b], f_P);
  }
  return Program(lets.definitions, tau, constants);
}

Program composite_mass_matrix(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants) {
  const size_t bodies = model.bodies.size();
  const int n = model.size();
  Intermediates lets;
  const JointGeometry joints = joint_geometry(model);
  const std::vector<Vec3>&axis = joints.axis, &r_PB = joints.r_PB;
  // The composite of each subtree: mass, first moment and inertia about the body's origin, in its
  // axes. A body's own: J = I + m (|c|^2 E - c c^T).
  std::vector<ex> mass(bodies, ex(0));
  std::vector<Vec3> h(bodies, zero3());
  std::vector<Mat3> J(bodies, Mat3{zero3(), zero3(), zero3()});
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (body.massless) continue;
    const Vec3& c = body.com;
    mass[b] = body.mass;
    h[b] = body.mass * c;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) J[b][i][j] = body.inertia[i][j] + body.mass * ((i == j ? dot(c, c) : ex(0)) - c[i] * c[j]);
  }
  for (size_t b = bodies; b-- > 0;) {
    h[b] = lets.let(h[b]);
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) J[b][i][j] = J[b][j][i] = lets.let(J[b][i][j]);
    const int p = model.bodies[b].parent;
    if (p < 0) continue;
    // Moved to the parent's origin: J' = R J R^T + m (|r|^2 E - r r^T) + 2 (r.h) E - r h^T - h r^T.
    const Mat3& R = kin.bodies[b].R_PB;
    const Vec3& r = r_PB[b];
    const Vec3 h_P = lets.let(R * h[b]);
    const Mat3 RJRt = R * J[b] * transpose(R);
    mass[p] += mass[b];
    h[p] = h[p] + h_P + mass[b] * r;
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j)
        J[p][i][j] = J[p][j][i] = J[p][i][j] + RJRt[i][j] +
                                  mass[b] * ((i == j ? dot(r, r) : ex(0)) - r[i] * r[j]) +
                                  (i == j ? 2 * dot(r, h_P) : ex(0)) - r[i] * h_P[j] - h_P[i] * r[j];
  }
  // Column of each joint: the momentum (f, n about the origin) of its subtree moving at unit speed,
  // carried up the tree and projected on every ancestor's joint.
  std::vector<std::pair<int, ex>> entries;
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (body.coordinate < 0) continue;
    const Vec3& a = axis[b];
    const bool revolute = body.joint == JointType::Revolute;
    Vec3 f = lets.let(revolute ? cross(a, h[b]) : mass[b] * a);
    Vec3 m = lets.let(revolute ? J[b] * a : cross(h[b], a));
    const int k = body.coordinate;
    entries.emplace_back(k * n + k, dot(a, revolute ? m : f));
    for (int j = static_cast<int>(b); model.bodies[j].parent >= 0;) {
      const Mat3& R = kin.bodies[j].R_PB;
      f = lets.let(R * f);
      m = lets.let(R * m + cross(r_PB[j], f));
      j = model.bodies[j].parent;
      const Body& ancestor = model.bodies[j];
      if (ancestor.coordinate < 0) continue;
      const int i = ancestor.coordinate;
      entries.emplace_back(std::min(i, k) * n + std::max(i, k),
                           dot(axis[j], ancestor.joint == JointType::Revolute ? m : f));
    }
  }
  return Program(lets.definitions, entries, constants);
}

}  // namespace ttgen
