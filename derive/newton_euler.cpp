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

// A body's motion from its parent's: B's axes in the parent's R_PB, its pivot r in the parent's
// axes, its joint axis a.
BodyMotion child_motion(const Model& model, const Body& body, const BodyMotion& parent, const Mat3& R_PB, const Vec3& r,
                        const Vec3& a, bool accelerations, Intermediates& lets) {
  BodyMotion m;
  const Vec3 omega_PN_B = lets.let(transpose_times(R_PB, parent.omega_BN));
  m.omega_BN = omega_PN_B;
  m.omega_dot_BN = transpose_times(R_PB, parent.omega_dot_BN);
  // The pivot's acceleration, carried from the parent's origin.
  m.a_B = transpose_times(
      R_PB, parent.a_B + cross(parent.omega_dot_BN, r) + cross(parent.omega_BN, cross(parent.omega_BN, r)));
  if (body.coordinate >= 0) {
    const Coordinate& k = model.coordinates[body.coordinate];
    const ex qdd = accelerations ? ex(k.qdd) : ex(0);
    const Vec3 a_joint = k.qd * a;
    if (body.joint == JointType::Revolute) {
      m.omega_BN = omega_PN_B + a_joint;
      m.omega_dot_BN = m.omega_dot_BN + qdd * a + cross(omega_PN_B, a_joint);
    } else {
      m.a_B = m.a_B + 2 * cross(omega_PN_B, a_joint) + qdd * a;
    }
  }
  return {lets.let(m.omega_BN), lets.let(m.omega_dot_BN), lets.let(m.a_B)};
}

// A body's own inertial wrench: the force f and the moment n about its origin, in its axes.
void own_wrench(const Body& body, const BodyMotion& m, Intermediates& lets, Vec3& f, Vec3& n) {
  if (body.massless) return;
  const Vec3 a_com = m.a_B + cross(m.omega_dot_BN, body.com) + cross(m.omega_BN, cross(m.omega_BN, body.com));
  const Vec3 F = lets.let(body.mass * a_com);
  f = F;
  n = body.inertia * m.omega_dot_BN + cross(m.omega_BN, body.inertia * m.omega_BN) + cross(body.com, F);
}

// Two bodies whose subtrees are the same rigid bodies on the same joints, their own mounts aside
// (the arms of a multirotor, one template's instances).
bool same_subtree(const Model& model, int a, int b, bool root) {
  const Body &x = model.bodies[a], &y = model.bodies[b];
  const auto same = [](const ex& u, const ex& v) { return u.is_equal(v); };
  const auto same3 = [&](const Vec3& u, const Vec3& v) { return same(u[0], v[0]) && same(u[1], v[1]) && same(u[2], v[2]); };
  const auto same33 = [&](const Mat3& u, const Mat3& v) { return same3(u[0], v[0]) && same3(u[1], v[1]) && same3(u[2], v[2]); };
  if (x.joint != y.joint || x.axis != y.axis || (x.coordinate < 0) != (y.coordinate < 0) || x.massless != y.massless)
    return false;
  if (!x.massless && !(same(x.mass, y.mass) && same3(x.com, y.com) && same33(x.inertia, y.inertia))) return false;
  if (!root && !(same3(x.origin, y.origin) && same33(x.R_parent_mount, y.R_parent_mount))) return false;
  std::vector<int> cx, cy;
  for (size_t c = 0; c < model.bodies.size(); ++c) {
    if (model.bodies[c].parent == a) cx.push_back(static_cast<int>(c));
    if (model.bodies[c].parent == b) cy.push_back(static_cast<int>(c));
  }
  if (cx.size() != cy.size()) return false;
  for (size_t i = 0; i < cx.size(); ++i)
    if (!same_subtree(model, cx[i], cy[i], false)) return false;
  return true;
}

// The bodies of b's subtree, b first, parents before children.
std::vector<int> subtree_of(const Model& model, int b) {
  std::vector<int> out{b};
  for (size_t c = b + 1; c < model.bodies.size(); ++c)
    if (std::find(out.begin(), out.end(), model.bodies[c].parent) != out.end()) out.push_back(static_cast<int>(c));
  return out;
}

}  // namespace

Program newton_euler(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                     const GiNaC::exmap& constants) {
  OutlinedNewtonEuler ne = newton_euler_outlined(model, kin, options, constants, false);
  return std::move(ne.main);
}

OutlinedNewtonEuler newton_euler_outlined(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                                          const GiNaC::exmap& constants, bool outline) {
  const size_t bodies = model.bodies.size();
  const int n = model.size();
  Intermediates lets;
  // The world's acceleration is -gravity: g0 upwards, in N axes.
  const Vec3 a_N = options.gravity ? Vec3{0, 0, model.gravity} : zero3();
  const JointGeometry joints = joint_geometry(model);
  const std::vector<Vec3>&axis = joints.axis, &r_PB = joints.r_PB;

  // The outlined subtrees: a revolute body's, where a sibling's subtree is the same. Each group's
  // first subtree is the helper's; every member becomes one call.
  OutlinedNewtonEuler result;
  std::vector<int> call_of(bodies, -1);  // the call a subtree's root is
  std::vector<bool> inside(bodies, false);
  if (outline)
    for (size_t b = 0; b < bodies; ++b) {
      const Body& body = model.bodies[b];
      if (inside[b] || call_of[b] >= 0 || body.joint != JointType::Revolute || body.parent < 0) continue;
      std::vector<int> members{static_cast<int>(b)};
      for (size_t o = b + 1; o < bodies; ++o)
        if (model.bodies[o].parent == body.parent && call_of[o] < 0 && same_subtree(model, static_cast<int>(b), static_cast<int>(o), true))
          members.push_back(static_cast<int>(o));
      if (members.size() < 2) continue;
      const int group = static_cast<int>(result.subtrees.size());
      result.subtrees.push_back({subtree_of(model, static_cast<int>(b)), {}, Program({}, {})});
      for (int m : members) {
        call_of[m] = static_cast<int>(result.calls.size());
        for (int c : subtree_of(model, m)) inside[c] = true;
        result.calls.push_back({group, m, {}, {}, {}});
      }
    }

  // The helper of each group: the first subtree's pass, from its mount's motion (in[0..8]: angular
  // velocity, its derivative, acceleration of the pivot, in the mount's axes) and s, c, qd of its
  // coordinates (in[9 + 3j ...]); outputs the torques of its coordinates, then the force and the
  // moment about the pivot that the parent exerts on it, in the mount's axes.
  for (OutlinedNewtonEuler::Subtree& sub : result.subtrees) {
    Intermediates sub_lets;
    GiNaC::exmap to_inputs;
    std::vector<GiNaC::symbol> in;
    const auto input = [&](int i) {
      while (static_cast<int>(in.size()) <= i) in.emplace_back("in[" + std::to_string(in.size()) + "]");
      return in[i];
    };
    const BodyMotion mount{{input(0), input(1), input(2)}, {input(3), input(4), input(5)}, {input(6), input(7), input(8)}};
    for (int b : sub.bodies)
      if (model.bodies[b].coordinate >= 0) sub.coordinates.push_back(model.bodies[b].coordinate);
    for (size_t j = 0; j < sub.coordinates.size(); ++j) {
      const Coordinate& k = model.coordinates[sub.coordinates[j]];
      to_inputs[k.s] = input(9 + 3 * static_cast<int>(j));
      to_inputs[k.c] = input(10 + 3 * static_cast<int>(j));
      to_inputs[k.qd] = input(11 + 3 * static_cast<int>(j));
    }
    std::map<int, BodyMotion> motion;
    std::map<int, Vec3> f_B, n_B;
    const int root = sub.bodies.front();
    const Mat3& R_joint = kin.bodies[root].R_joint;
    for (int b : sub.bodies) {
      const bool is_root = b == root;
      const BodyMotion& parent = is_root ? mount : motion.at(model.bodies[b].parent);
      motion[b] = child_motion(model, model.bodies[b], parent, is_root ? R_joint : kin.bodies[b].R_PB,
                               is_root ? zero3() : r_PB[b], axis[b], false, sub_lets);
      f_B[b] = n_B[b] = zero3();
      own_wrench(model.bodies[b], motion[b], sub_lets, f_B[b], n_B[b]);
    }
    std::vector<std::pair<int, ex>> outputs;
    for (size_t i = sub.bodies.size(); i-- > 0;) {
      const int b = sub.bodies[i];
      const Body& body = model.bodies[b];
      f_B[b] = sub_lets.let(f_B[b]);
      n_B[b] = sub_lets.let(n_B[b]);
      if (body.coordinate >= 0) {
        const int j = static_cast<int>(std::find(sub.coordinates.begin(), sub.coordinates.end(), body.coordinate) - sub.coordinates.begin());
        outputs.emplace_back(j, dot(axis[b], body.joint == JointType::Revolute ? n_B[b] : f_B[b]));
      }
      const Mat3& R_PB = b == root ? R_joint : kin.bodies[b].R_PB;
      const Vec3 f_P = sub_lets.let(R_PB * f_B[b]);
      const Vec3 n_P = R_PB * n_B[b] + (b == root ? zero3() : cross(r_PB[b], f_P));
      if (b == root) {
        const int J = static_cast<int>(sub.coordinates.size());
        for (int c = 0; c < 3; ++c) outputs.emplace_back(J + c, f_P[c]), outputs.emplace_back(J + 3 + c, n_P[c]);
      } else {
        f_B[body.parent] = f_B[body.parent] + f_P;
        n_B[body.parent] = n_B[body.parent] + n_P;
      }
    }
    for (auto& d : sub_lets.definitions) d.value = d.value.subs(to_inputs);
    for (auto& [index, e] : outputs) e = e.subs(to_inputs);
    sub.program = Program(sub_lets.definitions, outputs, constants);
  }

  // Forward pass, parents before children: motion of each body from its parent's. A call's
  // inputs are its mount's motion and its coordinates' s, c, qd.
  std::vector<BodyMotion> motion(bodies);
  std::vector<std::pair<int, ex>> outputs;
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    const BodyMotion parent = body.parent >= 0 ? motion[body.parent] : BodyMotion{zero3(), zero3(), a_N};
    if (call_of[b] >= 0) {
      OutlinedNewtonEuler::Call& call = result.calls[call_of[b]];
      const Mat3& R = body.R_parent_mount;
      const Vec3& r = r_PB[b];
      const Vec3 a_pivot = parent.a_B + cross(parent.omega_dot_BN, r) + cross(parent.omega_BN, cross(parent.omega_BN, r));
      for (const Vec3& v : {transpose_times(R, parent.omega_BN), transpose_times(R, parent.omega_dot_BN), transpose_times(R, a_pivot)})
        for (const ex& e : v) call.inputs.push_back(lets.let(e));
      for (int c : subtree_of(model, static_cast<int>(b)))
        if (model.bodies[c].coordinate >= 0) {
          const Coordinate& k = model.coordinates[model.bodies[c].coordinate];
          call.inputs.insert(call.inputs.end(), {k.s, k.c, k.qd});
          call.coordinates.push_back(model.bodies[c].coordinate);
        }
      continue;
    }
    if (inside[b]) continue;
    motion[b] = child_motion(model, body, parent, kin.bodies[b].R_PB, r_PB[b], axis[b], options.accelerations, lets);
  }

  // Backward pass, children before parents: the force f_B and moment n_B (about B's origin) the
  // parent exerts on B, in B axes, from B's own inertial wrench and its children's. A call's are
  // its outputs, named call<k>_out[i] (symbols the emitter declares).
  std::vector<Vec3> f_B(bodies, zero3()), n_B(bodies, zero3());
  for (size_t b = 0; b < bodies; ++b)
    if (!inside[b]) own_wrench(model.bodies[b], motion[b], lets, f_B[b], n_B[b]);
  std::vector<std::pair<int, ex>> tau;
  for (size_t b = bodies; b-- > 0;) {
    const Body& body = model.bodies[b];
    if (call_of[b] >= 0) {
      const int k = call_of[b];
      OutlinedNewtonEuler::Call& call = result.calls[k];
      const int J = static_cast<int>(call.coordinates.size());
      for (int i = 0; i < J + 6; ++i)
        call.outputs.emplace_back("subtree" + std::to_string(call.subtree) + "_out_" + std::to_string(k) + "[" + std::to_string(i) + "]");
      for (int j = 0; j < J; ++j) tau.emplace_back(call.coordinates[j], call.outputs[j]);
      const Mat3& R = body.R_parent_mount;
      const Vec3 f_P = lets.let(R * Vec3{call.outputs[J], call.outputs[J + 1], call.outputs[J + 2]});
      f_B[body.parent] = f_B[body.parent] + f_P;
      n_B[body.parent] = n_B[body.parent] + R * Vec3{call.outputs[J + 3], call.outputs[J + 4], call.outputs[J + 5]} +
                         cross(r_PB[b], f_P);
      continue;
    }
    if (inside[b]) continue;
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
  // Outputs: the torques 0..n-1, then each call's inputs, in call order.
  int next = n;
  for (const auto& call : result.calls)
    for (const ex& e : call.inputs) tau.emplace_back(next++, e);
  result.main = Program(lets.definitions, tau, constants);
  return result;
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
