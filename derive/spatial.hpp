// What the recursive tree passes (newton_euler.cpp, coriolis.cpp) share: named intermediates, each
// joint's geometry, the bodies' inertias and their composites, and spatial motion and force
// vectors in a body's own axes (Featherstone's algebra, written out on 3-vectors).
//
// Every per-body quantity becomes a named intermediate (`let`), so a pass over a tree of depth d
// stays a chain of small definitions: nothing is ever expanded across bodies, which keeps the
// derivation's cost linear in the work instead of exponential in the depth.
#pragma once

#include "kinematics.hpp"
#include "program.hpp"

namespace ttgen {

// Hands out the named intermediates: every component that is not already an atom becomes one.
class Intermediates {
 public:
  ex let(const ex& value);
  Vec3 let(const Vec3& v) { return {let(v[0]), let(v[1]), let(v[2])}; }
  std::vector<Program::Definition> definitions;
};

// Each body's joint axis (exact entries) and its pivot in the parent's axes (a prismatic joint
// slides it along the mounted axis), as compute_kinematics places them.
struct JointGeometry {
  std::vector<Vec3> axis, r_PB;
};
JointGeometry joint_geometry(const Model& model);

// A body's own mass, first moment h = m c and inertia about its origin J = I + m (|c|^2 E - c c^T).
void own_inertia(const Body& body, ex& mass, Vec3& h, Mat3& J);

// A composite (mass, h, J about B's origin, in B's axes) moved to the parent's origin and axes and
// added to the parent's: J' = R J R^T + m (|r|^2 E - r r^T) + 2 (r.h) E - r h^T - h r^T.
void add_to_parent(const ex& mass, const Vec3& h, const Mat3& J, const Mat3& R, const Vec3& r, Intermediates& lets,
                   ex& mass_P, Vec3& h_P_sum, Mat3& J_P);

// h and the upper triangle of J named (J mirrored).
void let_composite(Intermediates& lets, Vec3& h, Mat3& J);

// A spatial motion (angular velocity w, velocity v of the frame's origin) and a spatial force
// (moment n about the frame's origin, force f), both in one body's axes.
struct Motion {
  Vec3 w, v;
};
struct Force {
  Vec3 n, f;
};

inline ex dot(const Motion& m, const Force& f) { return dot(m.w, f.n) + dot(m.v, f.f); }
inline Motion operator+(const Motion& a, const Motion& b) { return {a.w + b.w, a.v + b.v}; }
inline Force operator+(const Force& a, const Force& b) { return {a.n + b.n, a.f + b.f}; }
inline Force operator-(const Force& a, const Force& b) { return {a.n - b.n, a.f - b.f}; }
inline Force operator*(const ex& s, const Force& a) { return {s * a.n, s * a.f}; }
inline Motion operator*(const ex& s, const Motion& a) { return {s * a.w, s * a.v}; }
// a x b of two motions, and a x* f of a motion and a force.
inline Motion cross(const Motion& a, const Motion& b) { return {cross(a.w, b.w), cross(a.w, b.v) + cross(a.v, b.w)}; }
inline Force cross_star(const Motion& a, const Force& f) { return {cross(a.w, f.n) + cross(a.v, f.f), cross(a.w, f.f)}; }
inline Motion let(Intermediates& lets, const Motion& m) { return {lets.let(m.w), lets.let(m.v)}; }
inline Force let(Intermediates& lets, const Force& f) { return {lets.let(f.n), lets.let(f.f)}; }

// A parent's motion seen from a child whose axes are R_PB and whose origin is at r (parent's axes).
inline Motion to_child(const Motion& m, const Mat3& R_PB, const Vec3& r) {
  return {transpose_times(R_PB, m.w), transpose_times(R_PB, m.v + cross(m.w, r))};
}
// A child's force seen from its parent.
inline Force to_parent(const Force& f, const Mat3& R_PB, const Vec3& r) {
  const Vec3 f_P = R_PB * f.f;
  return {R_PB * f.n + cross(r, f_P), f_P};
}

// The spatial inertia (mass, h, J about the origin) applied to a motion: the momentum
// (J w + h x v, m v - h x w).
inline Force momentum(const ex& mass, const Vec3& h, const Mat3& J, const Motion& m) {
  return {J * m.w + cross(h, m.v), mass * m.v - cross(h, m.w)};
}

// A joint's axis as a unit motion of its body: (a, 0) for a revolute joint, (0, a) for a slide.
inline Motion joint_motion(const Body& body, const Vec3& a) {
  return body.joint == JointType::Revolute ? Motion{a, zero3()} : Motion{zero3(), a};
}

}  // namespace ttgen
