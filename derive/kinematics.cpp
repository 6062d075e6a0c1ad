#include "kinematics.hpp"

#include <functional>
#include <map>

namespace ttgen {

ex d_dq(const ex& e, const Coordinate& k) {
  if (k.type == JointType::Prismatic) return e.diff(k.q);
  return e.diff(k.s) * k.c - e.diff(k.c) * k.s;
}

ex trig_canonical(const ex& e, const Model& model) {
  // c^k -> c^(k mod 2) (1 - s^2)^(k div 2) on the expanded form; one more expansion leaves no
  // power of a cosine above 1, which makes the form canonical. (GiNaC's algebraic subs does
  // the same but pattern-matches every term, which cost most of the derivation time.)
  std::map<ex, ex, GiNaC::ex_is_less> sine_of;
  for (const auto& k : model.coordinates)
    if (k.type == JointType::Revolute) sine_of.emplace(k.c, k.s);
  bool changed = false;
  std::function<ex(const ex&)> reduce = [&](const ex& x) -> ex {
    if (GiNaC::is_a<GiNaC::power>(x)) {
      const auto it = sine_of.find(x.op(0));
      if (it != sine_of.end() && GiNaC::is_a<GiNaC::numeric>(x.op(1))) {
        const int k = GiNaC::ex_to<GiNaC::numeric>(x.op(1)).to_int();
        if (k >= 2) {
          changed = true;
          return GiNaC::pow(x.op(0), k % 2) * GiNaC::pow(1 - GiNaC::pow(it->second, 2), k / 2);
        }
      }
      return x;
    }
    if (GiNaC::is_a<GiNaC::add>(x)) {
      GiNaC::exvector terms;
      for (size_t i = 0; i < x.nops(); ++i) terms.push_back(reduce(x.op(i)));
      return GiNaC::add(terms);
    }
    if (GiNaC::is_a<GiNaC::mul>(x)) {
      GiNaC::exvector factors;
      for (size_t i = 0; i < x.nops(); ++i) factors.push_back(reduce(x.op(i)));
      return GiNaC::mul(factors);
    }
    return x;
  };
  const ex reduced = reduce(e.expand());
  return changed ? reduced.expand() : reduced;
}

namespace {

// A unit axis with exact entries (0, +-1 exactly; anything else as its shortest decimal).
Vec3 axis_vector(const std::array<double, 3>& axis) {
  Vec3 v;
  for (int i = 0; i < 3; ++i)
    v[i] = (axis[i] == static_cast<long>(axis[i])) ? ex(static_cast<long>(axis[i])) : exact_decimal(axis[i]);
  return v;
}

// Rotation by the joint angle about a unit axis a: R = c E + s [a]x + (1 - c) a a^T.
Mat3 joint_rotation(const Vec3& a, const Coordinate& k) {
  const ex skew[3][3] = {{0, -a[2], a[1]}, {a[2], 0, -a[0]}, {-a[1], a[0], 0}};
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[i][j] = (i == j ? k.c : ex(0)) + k.s * skew[i][j] + (1 - k.c) * a[i] * a[j];
  return R;
}

}  // namespace

Kinematics compute_kinematics(const Model& model) {
  const int n = model.size();
  Kinematics kin;
  kin.inertial_axis_N.assign(n, zero3());
  std::vector<bool> below_revolute(model.bodies.size(), false);
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    BodyKinematics bk;
    const bool has_parent = body.parent >= 0;
    const BodyKinematics* parent = has_parent ? &kin.bodies[body.parent] : nullptr;
    const Mat3 R_NP = has_parent ? parent->R_NB : identity3();
    const Vec3 p_NP = has_parent ? parent->p_NB : zero3();

    // Pivot position in parent axes; a prismatic joint slides it along the mounted axis.
    Vec3 r_PB_P = body.origin;
    Mat3 R_joint = identity3();
    const Vec3 a = axis_vector(body.axis);
    if (body.coordinate >= 0) {
      const Coordinate& k = model.coordinates[body.coordinate];
      if (body.joint == JointType::Revolute) R_joint = joint_rotation(a, k);
      else r_PB_P = r_PB_P + k.q * (body.R_parent_mount * a);
    }
    bk.R_joint = R_joint;
    bk.R_PB = body.R_parent_mount * R_joint;
    bk.R_NB = R_NP * bk.R_PB;
    bk.p_NB = p_NP + R_NP * r_PB_P;
    below_revolute[b] = (has_parent && below_revolute[body.parent]) || body.joint == JointType::Revolute;

    // Jacobians: carried from the parent and rotated into B axes, plus this joint's column.
    bk.J_omega.assign(n, zero3());
    bk.J_v.assign(n, zero3());
    for (int j = 0; j < n && has_parent; ++j) {
      if (!is_zero(parent->J_omega[j])) bk.J_omega[j] = transpose_times(bk.R_PB, parent->J_omega[j]);
      const Vec3 v_P = parent->J_v[j] + cross(parent->J_omega[j], r_PB_P);
      if (!is_zero(v_P)) bk.J_v[j] = transpose_times(bk.R_PB, v_P);
    }
    if (body.coordinate >= 0) {
      const int k = body.coordinate;
      if (body.joint == JointType::Revolute) {
        bk.J_omega[k] = a;
      } else if (!below_revolute[b]) {
        kin.inertial_axis_N[k] = R_NP * (body.R_parent_mount * a);  // constant: no angle above it
      } else {
        bk.J_v[k] = a;
      }
    }
    kin.bodies.push_back(std::move(bk));
  }
  return kin;
}

}  // namespace ttgen
