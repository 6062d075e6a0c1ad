#include "newton_euler.hpp"

#include "progress.hpp"
#include "spatial.hpp"

#include <algorithm>
#include <string>

namespace ttgen {
namespace {

struct BodyMotion {
  Vec3 omega_BN, omega_dot_BN, a_B;  // in B axes: angular velocity, its derivative, origin acceleration
};

// The parent's motion carried to a frame at pivot r (in the parent's axes) with axes R_PB: its
// angular velocity and derivative, and the pivot's acceleration, in those axes.
BodyMotion carried_motion(const BodyMotion& parent, const Mat3& R_PB, const Vec3& r) {
  return {transpose_times(R_PB, parent.omega_BN), transpose_times(R_PB, parent.omega_dot_BN),
          transpose_times(R_PB, parent.a_B + cross(parent.omega_dot_BN, r) +
                                    cross(parent.omega_BN, cross(parent.omega_BN, r)))};
}

// A body's motion from its parent's: B's axes in the parent's R_PB, its pivot r in the parent's
// axes, its joint axis a.
BodyMotion child_motion(const Model& model, const Body& body, const BodyMotion& parent, const Mat3& R_PB, const Vec3& r,
                        const Vec3& a, const NewtonEulerOptions& options, Intermediates& lets) {
  BodyMotion m = carried_motion(parent, R_PB, r);
  const Vec3 omega_PN_B = lets.let(m.omega_BN);
  m.omega_BN = omega_PN_B;
  if (body.coordinate >= 0) {
    const Coordinate& k = model.coordinates[body.coordinate];
    const ex qdd = options.accelerations ? ex(k.qdd) : ex(0);
    const Vec3 a_joint = (options.velocities ? ex(k.qd) : ex(0)) * a;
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

// The groups of siblings whose subtrees are the same (same_subtree) and hold only revolute and
// fixed joints (a slide would put its coordinate itself, not its sine and cosine, into the
// helper), each a list of member roots; result.calls and .subtrees get one entry per member and
// per group, `inside` marks every body of a member.
void find_repeated_subtrees(const Model& model, const std::string& kind, OutlinedProgram& result,
                            std::vector<int>& call_of, std::vector<bool>& inside) {
  const size_t bodies = model.bodies.size();
  call_of.assign(bodies, -1);
  inside.assign(bodies, false);
  const auto revolute_only = [&](int root) {
    for (int c : subtree_of(model, root))
      if (model.bodies[c].joint == JointType::Prismatic) return false;
    return true;
  };
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (inside[b] || body.joint != JointType::Revolute || body.parent < 0 || !revolute_only(static_cast<int>(b))) continue;
    std::vector<int> members{static_cast<int>(b)};
    for (size_t o = b + 1; o < bodies; ++o)
      if (model.bodies[o].parent == body.parent && !inside[o] && same_subtree(model, static_cast<int>(b), static_cast<int>(o), true))
        members.push_back(static_cast<int>(o));
    if (members.size() < 2) continue;
    const int group = static_cast<int>(result.subtrees.size());
    OutlinedProgram::Subtree sub{"subtree" + std::to_string(group) + "_" + kind, "", subtree_of(model, static_cast<int>(b)), {},
                                 static_cast<int>(members.size()), Program({}, {})};
    for (int c : sub.bodies)
      if (model.bodies[c].coordinate >= 0) sub.coordinates.push_back(model.bodies[c].coordinate);
    for (size_t lane = 0; lane < members.size(); ++lane) {
      const int m = members[lane];
      call_of[m] = static_cast<int>(result.calls.size());
      OutlinedProgram::Call call{group, m, static_cast<int>(lane), {}, {}, {}};
      for (int c : subtree_of(model, m)) {
        inside[c] = true;
        if (model.bodies[c].coordinate >= 0) call.coordinates.push_back(model.bodies[c].coordinate);
      }
      result.calls.push_back(call);
    }
    result.subtrees.push_back(sub);
  }
}

// The symbols helper_input(0 .. count-1) of a helper's program.
std::vector<GiNaC::symbol> helper_inputs(int count) {
  std::vector<GiNaC::symbol> in;
  for (int i = 0; i < count; ++i) in.emplace_back(helper_input(i));
  return in;
}

// A helper's program: the first member's definitions and outputs, its coordinates' symbols
// replaced by the helper's inputs.
Program helper_program(Intermediates& lets, std::vector<std::pair<int, ex>>& outputs, const GiNaC::exmap& to_inputs,
                       const GiNaC::exmap& constants) {
  for (auto& d : lets.definitions) d.value = d.value.subs(to_inputs);
  for (auto& [index, e] : outputs) e = e.subs(to_inputs);
  return Program(lets.definitions, outputs, constants);
}

// Names a call's outputs, and returns what main reads of them: the symbol, or 0 where the
// helper's output is a structural zero (so that main keeps the zeros the flat pass has).
std::vector<ex> name_call_outputs(OutlinedProgram::Call& call, int count, const OutlinedProgram::Subtree& helper) {
  std::vector<bool> nonzero(count, false);
  for (const ProgramOutput& o : helper.program.outputs()) nonzero[o.index] = true;
  std::vector<ex> values;
  for (int i = 0; i < count; ++i) {
    call.outputs.emplace_back(call_output(helper, i, call.lane));
    values.push_back(nonzero[i] ? ex(call.outputs.back()) : ex(0));
  }
  return values;
}

}  // namespace

std::string lanes_variable(const OutlinedProgram::Subtree& subtree) { return subtree.function + "_io"; }
std::string helper_input(int i) { return "io->in[" + std::to_string(i) + "][lane]"; }
std::string call_output(const OutlinedProgram::Subtree& subtree, int i, int lane) {
  return lanes_variable(subtree) + ".out[" + std::to_string(i) + "][" + std::to_string(lane) + "]";
}

Program newton_euler(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                     const GiNaC::exmap& constants) {
  OutlinedProgram ne = newton_euler_outlined(model, kin, options, constants, false);
  return std::move(ne.main);
}

OutlinedProgram newton_euler_outlined(const Model& model, const Kinematics& kin, const NewtonEulerOptions& options,
                                          const GiNaC::exmap& constants, bool outline) {
  const size_t bodies = model.bodies.size();
  const int n = model.size();
  Intermediates lets;
  // The world's acceleration is -gravity: g0 upwards, in N axes.
  const Vec3 a_N = options.gravity ? Vec3{0, 0, model.gravity} : zero3();
  const JointGeometry joints = joint_geometry(model);
  const std::vector<Vec3>&axis = joints.axis, &r_PB = joints.r_PB;

  OutlinedProgram result;
  std::vector<int> call_of;
  std::vector<bool> inside;
  if (outline) find_repeated_subtrees(model, "newton_euler", result, call_of, inside);
  else call_of.assign(bodies, -1), inside.assign(bodies, false);

  // The helper of each group: the first member's pass, from its mount's motion (the layout of
  // in[] and out[] is newton_euler.hpp's).
  const int per_coordinate = options.accelerations ? 4 : 3;  // s, c, qd (, qdd)
  for (OutlinedProgram::Subtree& sub : result.subtrees) {
    Intermediates sub_lets;
    GiNaC::exmap to_inputs;
    const std::vector<GiNaC::symbol> in = helper_inputs(9 + per_coordinate * static_cast<int>(sub.coordinates.size()));
    const BodyMotion mount{{in[0], in[1], in[2]}, {in[3], in[4], in[5]}, {in[6], in[7], in[8]}};
    for (size_t j = 0; j < sub.coordinates.size(); ++j) {
      const Coordinate& k = model.coordinates[sub.coordinates[j]];
      const size_t first = 9 + per_coordinate * j;
      to_inputs[k.s] = in[first];
      to_inputs[k.c] = in[first + 1];
      to_inputs[k.qd] = in[first + 2];
      if (options.accelerations) to_inputs[k.qdd] = in[first + 3];
    }
    std::map<int, BodyMotion> motion;
    std::map<int, Vec3> f_B, n_B;
    const int root = sub.bodies.front();
    const Mat3& R_joint = kin.bodies[root].R_joint;
    for (int b : sub.bodies) {
      const bool is_root = b == root;
      const BodyMotion& parent = is_root ? mount : motion.at(model.bodies[b].parent);
      motion[b] = child_motion(model, model.bodies[b], parent, is_root ? R_joint : kin.bodies[b].R_PB,
                               is_root ? zero3() : r_PB[b], axis[b], options, sub_lets);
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
    sub.program = helper_program(sub_lets, outputs, to_inputs, constants);
    sub.doc = std::string("in: 0..2 the mount's angular velocity, 3..5 its derivative, 6..8 the pivot's acceleration") +
              (options.gravity ? " (gravity included)" : "") + ", in the mount's axes; then " +
              (options.accelerations ? "s, c, the speed and the acceleration" : "s, c and the speed") +
              " of each coordinate. out: the joint torques, then the force and the moment about the pivot that the "
              "mount exerts on the subtree, in the mount's axes";
  }

  // Forward pass, parents before children: motion of each body from its parent's. A call's
  // inputs are its mount's motion and its coordinates' s, c, qd.
  std::vector<BodyMotion> motion(bodies);
  std::vector<std::pair<int, ex>> outputs;
  for (size_t b = 0; b < bodies; ++b) {
    progress::step(static_cast<long>(b + 1), static_cast<long>(bodies), "body");
    const Body& body = model.bodies[b];
    const BodyMotion parent = body.parent >= 0 ? motion[body.parent] : BodyMotion{zero3(), zero3(), a_N};
    if (call_of[b] >= 0) {
      OutlinedProgram::Call& call = result.calls[call_of[b]];
      const BodyMotion mount = carried_motion(parent, body.R_parent_mount, r_PB[b]);
      for (const Vec3& v : {mount.omega_BN, mount.omega_dot_BN, mount.a_B})
        for (const ex& e : v) call.inputs.push_back(lets.let(e));
      for (int c : call.coordinates) {
        const Coordinate& k = model.coordinates[c];
        call.inputs.insert(call.inputs.end(), {k.s, k.c, k.qd});
        if (options.accelerations) call.inputs.push_back(k.qdd);
      }
      continue;
    }
    if (inside[b]) continue;
    motion[b] = child_motion(model, body, parent, kin.bodies[b].R_PB, r_PB[b], axis[b], options, lets);
  }

  // Backward pass, children before parents: the force f_B and moment n_B (about B's origin) the
  // parent exerts on B, in B axes, from B's own inertial wrench and its children's. A call's are
  // its outputs (Call::outputs, the symbols the emitter declares).
  std::vector<Vec3> f_B(bodies, zero3()), n_B(bodies, zero3());
  for (size_t b = 0; b < bodies; ++b)
    if (!inside[b]) own_wrench(model.bodies[b], motion[b], lets, f_B[b], n_B[b]);
  std::vector<std::pair<int, ex>> tau;
  for (size_t b = bodies; b-- > 0;) {
    const Body& body = model.bodies[b];
    if (call_of[b] >= 0) {
      const int k = call_of[b];
      OutlinedProgram::Call& call = result.calls[k];
      const int J = static_cast<int>(call.coordinates.size());
      const std::vector<ex> out = name_call_outputs(call, J + 6, result.subtrees[call.subtree]);
      for (int j = 0; j < J; ++j) tau.emplace_back(call.coordinates[j], out[j]);
      const Mat3& R = body.R_parent_mount;
      const Vec3 f_P = lets.let(R * Vec3{out[J], out[J + 1], out[J + 2]});
      f_B[body.parent] = f_B[body.parent] + f_P;
      n_B[body.parent] = n_B[body.parent] + R * Vec3{out[J + 3], out[J + 4], out[J + 5]} + cross(r_PB[b], f_P);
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
  result.first_call_input = n;
  int next = n;
  for (const auto& call : result.calls)
    for (const ex& e : call.inputs) tau.emplace_back(next++, e);
  result.main = Program(lets.definitions, tau, constants);
  return result;
}

namespace {

// A joint's unit-speed momentum (force, moment about its origin) in its body's axes, from the
// composite of its subtree.
void joint_momentum(const Body& body, const Vec3& a, const ex& mass, const Vec3& h, const Mat3& J, Intermediates& lets,
                    Vec3& f, Vec3& m) {
  const bool revolute = body.joint == JointType::Revolute;
  f = lets.let(revolute ? cross(a, h) : mass * a);
  m = lets.let(revolute ? J * a : cross(h, a));
}

ex joint_component(const Body& body, const Vec3& a, const Vec3& f, const Vec3& m) {
  return dot(a, body.joint == JointType::Revolute ? m : f);
}

// Where a composite-inertia helper's outputs are, for a subtree of J coordinates
// (newton_euler.hpp): the inertia's upper entries, the first moment, each joint's momentum at the
// mount, then the M entries among its own coordinates, upper triangle by rows.
struct CompositeLayout {
  int J;
  static int inertia(int i, int j) {
    static const int index[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};  // xx, xy, xz, yy, yz, zz
    return index[i][j];
  }
  static int first_moment(int i) { return 6 + i; }
  static int force(int k, int i) { return 9 + 6 * k + i; }
  static int moment(int k, int i) { return 12 + 6 * k + i; }
  int entry(int i, int j) const {  // i <= j
    return 9 + 6 * J + i * J - i * (i - 1) / 2 + (j - i);
  }
  int size() const { return 9 + 6 * J + J * (J + 1) / 2; }
};

// Carries a joint's unit-speed momentum (f, m about body `start`'s origin, in its axes) up the tree
// until body `stop` (the world: -1), projecting it on each ancestor's joint: entry(coordinate,
// component). f and m end in `stop`'s axes.
template <typename Entry>
void carry_up(const Model& model, const Kinematics& kin, const JointGeometry& joints, Intermediates& lets, int start,
              int stop, Vec3& f, Vec3& m, const Entry& entry) {
  for (int j = start; j != stop && model.bodies[j].parent >= 0;) {
    f = lets.let(kin.bodies[j].R_PB * f);
    m = lets.let(kin.bodies[j].R_PB * m + cross(joints.r_PB[j], f));
    j = model.bodies[j].parent;
    const Body& ancestor = model.bodies[j];
    if (ancestor.coordinate >= 0) entry(ancestor.coordinate, joint_component(ancestor, joints.axis[j], f, m));
  }
}

}  // namespace

Program composite_mass_matrix(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants) {
  const size_t bodies = model.bodies.size();
  const int n = model.size();
  Intermediates lets;
  const JointGeometry joints = joint_geometry(model);
  const std::vector<Vec3>&axis = joints.axis, &r_PB = joints.r_PB;
  // The composite of each subtree: mass, first moment and inertia about the body's origin, in its
  // axes, from leaves to root.
  std::vector<ex> mass(bodies, ex(0));
  std::vector<Vec3> h(bodies, zero3());
  std::vector<Mat3> J(bodies, Mat3{zero3(), zero3(), zero3()});
  for (size_t b = 0; b < bodies; ++b) own_inertia(model.bodies[b], mass[b], h[b], J[b]);
  for (size_t b = bodies; b-- > 0;) {
    progress::step(static_cast<long>(bodies - b), static_cast<long>(bodies), "body");
    let_composite(lets, h[b], J[b]);
    const int p = model.bodies[b].parent;
    if (p >= 0) add_to_parent(mass[b], h[b], J[b], kin.bodies[b].R_PB, r_PB[b], lets, mass[p], h[p], J[p]);
  }
  // Column of each joint: the momentum (f, n about the origin) of its subtree moving at unit speed,
  // carried up the tree and projected on every ancestor's joint.
  std::vector<std::pair<int, ex>> entries;
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (body.coordinate < 0) continue;
    Vec3 f, m;
    joint_momentum(body, axis[b], mass[b], h[b], J[b], lets, f, m);
    const int k = body.coordinate;
    entries.emplace_back(k * n + k, joint_component(body, axis[b], f, m));
    carry_up(model, kin, joints, lets, static_cast<int>(b), -1, f, m,
             [&](int i, const ex& e) { entries.emplace_back(std::min(i, k) * n + std::max(i, k), e); });
  }
  return Program(lets.definitions, entries, constants);
}

OutlinedProgram composite_mass_matrix_outlined(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants) {
  const size_t bodies = model.bodies.size();
  const int n = model.size();
  const JointGeometry joints = joint_geometry(model);
  const std::vector<Vec3>&axis = joints.axis, &r_PB = joints.r_PB;
  OutlinedProgram result;
  std::vector<int> call_of;
  std::vector<bool> inside;
  find_repeated_subtrees(model, "composite_inertia", result, call_of, inside);
  std::vector<ex> mass(bodies, ex(0));
  std::vector<Vec3> h(bodies, zero3());
  std::vector<Mat3> J(bodies, Mat3{zero3(), zero3(), zero3()});
  for (size_t b = 0; b < bodies; ++b) own_inertia(model.bodies[b], mass[b], h[b], J[b]);

  // Each group's helper: the first member's composite, leaves to its root, then at the mount (the
  // root's joint rotation only: the pivot is the mount's origin); its joints' columns, carried to
  // the mount, with the entries among its own coordinates on the way.
  for (OutlinedProgram::Subtree& sub : result.subtrees) {
    Intermediates lets;
    const int Jn = static_cast<int>(sub.coordinates.size());
    const std::vector<GiNaC::symbol> in = helper_inputs(2 * Jn);
    GiNaC::exmap to_inputs;
    for (int j = 0; j < Jn; ++j) {
      to_inputs[model.coordinates[sub.coordinates[j]].s] = in[2 * j];
      to_inputs[model.coordinates[sub.coordinates[j]].c] = in[2 * j + 1];
    }
    const int root = sub.bodies.front();
    const Mat3& R_joint = kin.bodies[root].R_joint;
    std::map<int, ex> m_sub;
    std::map<int, Vec3> h_sub;
    std::map<int, Mat3> J_sub;
    for (int b : sub.bodies) m_sub[b] = mass[b], h_sub[b] = h[b], J_sub[b] = J[b];
    std::vector<std::pair<int, ex>> outputs;
    for (size_t i = sub.bodies.size(); i-- > 0;) {
      const int b = sub.bodies[i];
      let_composite(lets, h_sub[b], J_sub[b]);
      if (b != root) {
        const int p = model.bodies[b].parent;
        add_to_parent(m_sub[b], h_sub[b], J_sub[b], kin.bodies[b].R_PB, r_PB[b], lets, m_sub[p], h_sub[p], J_sub[p]);
      }
    }
    ex mass_mount = 0;
    Vec3 h_mount = zero3();
    Mat3 J_mount{zero3(), zero3(), zero3()};
    add_to_parent(m_sub[root], h_sub[root], J_sub[root], R_joint, zero3(), lets, mass_mount, h_mount, J_mount);
    const CompositeLayout layout{Jn};
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) outputs.emplace_back(layout.inertia(i, j), J_mount[i][j]);
    for (int i = 0; i < 3; ++i) outputs.emplace_back(layout.first_moment(i), h_mount[i]);
    const auto local = [&](int coordinate) {
      return static_cast<int>(std::find(sub.coordinates.begin(), sub.coordinates.end(), coordinate) - sub.coordinates.begin());
    };
    for (int b : sub.bodies) {
      const Body& body = model.bodies[b];
      if (body.coordinate < 0) continue;
      const int k = local(body.coordinate);
      Vec3 f, m;
      joint_momentum(body, axis[b], m_sub[b], h_sub[b], J_sub[b], lets, f, m);
      outputs.emplace_back(layout.entry(k, k), joint_component(body, axis[b], f, m));
      carry_up(model, kin, joints, lets, b, root, f, m, [&](int coordinate, const ex& e) {
        const int i = local(coordinate);
        outputs.emplace_back(layout.entry(std::min(i, k), std::max(i, k)), e);
      });
      const Vec3 f_mount = R_joint * f, m_mount = R_joint * m;
      for (int c = 0; c < 3; ++c) outputs.emplace_back(layout.force(k, c), f_mount[c]), outputs.emplace_back(layout.moment(k, c), m_mount[c]);
    }
    sub.program = helper_program(lets, outputs, to_inputs, constants);
    sub.doc = "in: s and c of each coordinate. out: 0..5 the subtree's inertia about the pivot (xx, xy, xz, yy, yz, zz), "
              "6..8 its first moment, in the mount's axes; then each joint's unit-speed momentum (force 3, moment 3) "
              "there; then the M entries among its own coordinates (upper triangle, by rows)";
  }

  // The main pass: each call's composite and columns from its outputs, at its mount.
  Intermediates lets;
  std::vector<std::pair<int, ex>> entries;
  std::vector<std::vector<std::pair<Vec3, Vec3>>> call_columns(result.calls.size());
  for (size_t k = 0; k < result.calls.size(); ++k) {
    OutlinedProgram::Call& call = result.calls[k];
    const int Jn = static_cast<int>(call.coordinates.size());
    const CompositeLayout layout{Jn};
    const std::vector<ex> o = name_call_outputs(call, layout.size(), result.subtrees[call.subtree]);
    for (int c : call.coordinates) call.inputs.insert(call.inputs.end(), {model.coordinates[c].s, model.coordinates[c].c});
    ex member_mass = 0;
    for (int c : subtree_of(model, call.root)) member_mass += mass[c];
    const int b = call.root;
    mass[b] = member_mass;
    for (int i = 0; i < 3; ++i) {
      h[b][i] = o[layout.first_moment(i)];
      for (int j = 0; j < 3; ++j) J[b][i][j] = o[layout.inertia(i, j)];
    }
    for (int j = 0; j < Jn; ++j) {
      Vec3 f, m;
      for (int i = 0; i < 3; ++i) f[i] = o[layout.force(j, i)], m[i] = o[layout.moment(j, i)];
      call_columns[k].push_back({f, m});
    }
    for (int i = 0; i < Jn; ++i)
      for (int j = i; j < Jn; ++j) {
        const int ci = call.coordinates[i], cj = call.coordinates[j];
        entries.emplace_back(std::min(ci, cj) * n + std::max(ci, cj), o[layout.entry(i, j)]);
      }
  }
  for (size_t b = bodies; b-- > 0;) {
    if (inside[b] && call_of[b] < 0) continue;
    const Body& body = model.bodies[b];
    if (call_of[b] < 0) let_composite(lets, h[b], J[b]);
    const Mat3& R = call_of[b] >= 0 ? body.R_parent_mount : kin.bodies[b].R_PB;
    if (body.parent >= 0) add_to_parent(mass[b], h[b], J[b], R, r_PB[b], lets, mass[body.parent], h[body.parent], J[body.parent]);
  }
  // Columns: the main bodies' joints, and each call's, from its mount up.
  const auto entry_of = [&](int k) {
    return [&entries, k, n](int i, const ex& e) { entries.emplace_back(std::min(i, k) * n + std::max(i, k), e); };
  };
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (inside[b] || body.coordinate < 0) continue;
    Vec3 f, m;
    joint_momentum(body, axis[b], mass[b], h[b], J[b], lets, f, m);
    entries.emplace_back(body.coordinate * n + body.coordinate, joint_component(body, axis[b], f, m));
    carry_up(model, kin, joints, lets, static_cast<int>(b), -1, f, m, entry_of(body.coordinate));
  }
  for (size_t k = 0; k < result.calls.size(); ++k) {
    const OutlinedProgram::Call& call = result.calls[k];
    const Body& root = model.bodies[call.root];
    for (size_t j = 0; j < call.coordinates.size(); ++j) {
      // From the mount's axes to the parent's, then up from the parent.
      Vec3 f = lets.let(root.R_parent_mount * call_columns[k][j].first);
      Vec3 m = lets.let(root.R_parent_mount * call_columns[k][j].second + cross(r_PB[call.root], f));
      const int p = root.parent;
      const auto entry = entry_of(call.coordinates[j]);
      if (model.bodies[p].coordinate >= 0) entry(model.bodies[p].coordinate, joint_component(model.bodies[p], axis[p], f, m));
      carry_up(model, kin, joints, lets, p, -1, f, m, entry);
    }
  }
  result.first_call_input = n * n;
  int next = n * n;
  for (const auto& call : result.calls)
    for (const ex& e : call.inputs) entries.emplace_back(next++, e);
  result.main = Program(lets.definitions, entries, constants);
  return result;
}

Program propeller_forces(const Model& model, const Kinematics& kin, PropellerForce which, const GiNaC::exmap& constants) {
  const size_t bodies = model.bodies.size();
  Intermediates lets;
  const JointGeometry joints = joint_geometry(model);
  // Each propeller's wrench at its hub (its frame's origin), in its axes, then each subtree's total
  // at its root, leaves to root.
  std::vector<Force> W(bodies, Force{zero3(), zero3()});
  for (size_t b = 0; b < bodies; ++b) {
    const Body& body = model.bodies[b];
    if (!body.propeller || body.coordinate < 0) continue;
    const ex& qd = model.coordinates[body.coordinate].qd;
    if (which == PropellerForce::Thrust) W[b].f = (body.propeller->thrust * GiNaC::pow(qd, 2)) * joints.axis[b];
    else W[b].n = (-body.propeller->drag * qd * GiNaC::abs(qd)) * joints.axis[b];
  }
  std::vector<std::pair<int, ex>> outputs;
  for (size_t b = bodies; b-- > 0;) {
    const Body& body = model.bodies[b];
    W[b] = let(lets, W[b]);
    if (body.coordinate >= 0) outputs.emplace_back(body.coordinate, -dot(joint_motion(body, joints.axis[b]), W[b]));
    if (body.parent >= 0) W[body.parent] = W[body.parent] + to_parent(W[b], kin.bodies[b].R_PB, joints.r_PB[b]);
  }
  return Program(lets.definitions, outputs, constants);
}

}  // namespace ttgen
