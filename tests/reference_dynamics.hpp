// Independent numeric reference for the twist-tilt copter's equations of motion.
//
// Tests use this to check the symbolic derivation, so it deliberately shares no code with the
// project: the kinematic tree is hard-coded here from models/twist_tilt.yaml (only the parameter
// *values* are read from the YAML), and everything is computed numerically in double precision
// with recursive Newton-Euler (RNEA) in world coordinates -- exact to round-off, no finite
// differences.
//
// Convention:  M(q) qdd + C(q,qd) qd + f + d + g = tau, where
//   M   joint-space inertia matrix   (columns of RNEA with unit qdd, qd = 0, gravity off)
//   Cqd velocity-product bias        (RNEA with qdd = 0, gravity off)
//   g   gravity generalized force    (RNEA with qd = qdd = 0, gravity on)  = dU/dq
//   f   -sum_i J_hub_i^T F_i         (thrust c_p gd^2 along propeller +z, applied at the hub)
//   d   -sum_i J_omega_i^T tau_i     (drag torque -c_t gd|gd| about propeller z)
//
// Variants (coordinate order):
//   full      [x, y, z, psi, theta, phi, alpha1, beta1, gamma1, ..., alpha4, beta4, gamma4]
//   spherical [psi, theta, phi, alpha1, ..., gamma4]           (x = y = z = 0)
//   quarter   [alpha1, beta1, gamma1]                          (base fixed, arms 2-4 removed)
#pragma once

#include <Eigen/Dense>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace reference {

struct Dynamics {
  Eigen::MatrixXd M;
  Eigen::VectorXd Cqd;
  Eigen::VectorXd g;
  Eigen::VectorXd f;
  Eigen::VectorXd d;
};

namespace detail {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr int kFullDofs = 18;  // every body below has one joint; its coordinate indexes this vector

// One rigid body and the 1-DOF joint attaching it to its parent. The joint frame is the parent
// frame translated by `origin` and rotated by `mount`; the joint then rotates about (or slides
// along) `axis`, given in the joint frame (a joint's own motion leaves its axis fixed).
struct Body {
  int parent = -1;  // index into Tree::bodies (parents always precede children); -1 = world N
  Vec3 origin = Vec3::Zero();
  Mat3 mount = Mat3::Identity();
  bool prismatic = false;
  Vec3 axis = Vec3::UnitZ();
  int coord = -1;  // index into the full 18-vector
  double mass = 0.0;
  Vec3 com = Vec3::Zero();          // in the body frame
  Mat3 inertia = Mat3::Zero();      // about the CoM, in the body frame
  bool propeller = false;
};

struct Tree {
  std::vector<Body> bodies;
  std::vector<int> free_coords;  // full index of each variant coordinate, in variant order
  double c_p = 0, c_t = 0, g0 = 0;
};

inline double param(const std::map<std::string, double>& p, const std::string& name) {
  auto it = p.find(name);
  if (it == p.end()) throw std::out_of_range("reference: missing parameter '" + name + "'");
  return it->second;
}

inline Mat3 inertia_tensor(const std::map<std::string, double>& p, const std::string& b) {
  const double xx = param(p, "I_" + b + "_xx"), yy = param(p, "I_" + b + "_yy");
  const double zz = param(p, "I_" + b + "_zz"), xy = param(p, "I_" + b + "_xy");
  const double xz = param(p, "I_" + b + "_xz"), yz = param(p, "I_" + b + "_yz");
  Mat3 I;
  I << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return I;
}

inline Tree build_tree(const std::string& variant, const std::map<std::string, double>& p) {
  Tree t;
  t.c_p = param(p, "c_p");
  t.c_t = param(p, "c_t");
  t.g0 = param(p, "g0");
  int arms = 4;
  if (variant == "full") {
    for (int k = 0; k < kFullDofs; ++k) t.free_coords.push_back(k);
  } else if (variant == "spherical") {
    for (int k = 3; k < kFullDofs; ++k) t.free_coords.push_back(k);
  } else if (variant == "quarter") {
    t.free_coords = {6, 7, 8};
    arms = 1;
  } else {
    throw std::invalid_argument("reference: unknown variant '" + variant + "'");
  }
  // Base: x, y, z prismatic along N's axes, then yaw/pitch/roll through massless frames, so that
  // R_NB = Rz(psi) Ry(theta) Rx(phi). Fixed coordinates stay in the tree, held at zero.
  const Vec3 axes[6] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(),
                        Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitX()};
  for (int k = 0; k < 6; ++k) {
    Body b;
    b.parent = k - 1;
    b.prismatic = k < 3;
    b.axis = axes[k];
    b.coord = k;
    t.bodies.push_back(b);
  }
  const int base = 5;
  t.bodies[base].mass = param(p, "m_B");
  t.bodies[base].inertia = inertia_tensor(p, "B");
  // Arms: mount = Rz((i-1) 90 deg) written with exact cos/sin so no 6e-17 residues leak in.
  const double cs[4] = {1, 0, -1, 0}, sn[4] = {0, 1, 0, -1};
  for (int i = 0; i < arms; ++i) {
    Body arc;
    arc.parent = base;
    arc.mount << cs[i], -sn[i], 0, sn[i], cs[i], 0, 0, 0, 1;
    arc.axis = Vec3::UnitX();
    arc.coord = 6 + 3 * i;
    arc.mass = param(p, "m_A");
    arc.com = Vec3(param(p, "l_A") + param(p, "d_A_x"), param(p, "d_A_y"), param(p, "d_A_z"));
    arc.inertia = inertia_tensor(p, "A");
    t.bodies.push_back(arc);

    Body shaft;
    shaft.parent = static_cast<int>(t.bodies.size()) - 1;
    shaft.origin = Vec3(param(p, "l_S"), 0, 0);
    shaft.axis = Vec3::UnitY();
    shaft.coord = arc.coord + 1;
    shaft.mass = param(p, "m_S");
    shaft.com = Vec3(param(p, "d_S_x"), param(p, "d_S_y"), param(p, "d_S_z"));
    shaft.inertia = inertia_tensor(p, "S");
    t.bodies.push_back(shaft);

    Body prop;
    prop.parent = static_cast<int>(t.bodies.size()) - 1;
    prop.origin = Vec3(0, 0, param(p, "l_P"));  // the hub
    prop.axis = Vec3::UnitZ();
    prop.coord = arc.coord + 2;
    prop.mass = param(p, "m_P");
    prop.com = Vec3(param(p, "d_P_x"), param(p, "d_P_y"), param(p, "d_P_z"));
    prop.inertia = inertia_tensor(p, "P");
    prop.propeller = true;
    t.bodies.push_back(prop);
  }
  return t;
}

// World pose of every body frame and its joint axis, for the full coordinate vector.
struct Kinematics {
  std::vector<Mat3> R;     // body frame orientation in N
  std::vector<Vec3> p;     // body frame origin (the joint pivot) in N
  std::vector<Vec3> axis;  // joint axis in N
};

inline Kinematics kinematics(const Tree& t, const Eigen::VectorXd& q) {
  const size_t n = t.bodies.size();
  Kinematics k{std::vector<Mat3>(n), std::vector<Vec3>(n), std::vector<Vec3>(n)};
  for (size_t i = 0; i < n; ++i) {
    const Body& b = t.bodies[i];
    const Mat3 Rp = b.parent < 0 ? Mat3::Identity() : k.R[b.parent];
    const Vec3 pp = b.parent < 0 ? Vec3::Zero() : k.p[b.parent];
    const Mat3 Rj = Rp * b.mount;  // joint frame
    const double qi = q[b.coord];
    k.axis[i] = Rj * b.axis;
    k.p[i] = pp + Rp * b.origin + (b.prismatic ? Vec3(k.axis[i] * qi) : Vec3::Zero());
    k.R[i] = b.prismatic ? Rj : Mat3(Rj * Eigen::AngleAxisd(qi, b.axis).toRotationMatrix());
  }
  return k;
}

// Recursive Newton-Euler in world coordinates: returns the full-length joint force vector needed
// to produce qdd at velocity qd. Gravity enters as an upward acceleration g0 of the world frame.
inline Eigen::VectorXd rnea(const Tree& t, const Kinematics& k, const Eigen::VectorXd& qd,
                            const Eigen::VectorXd& qdd, double gravity) {
  const size_t n = t.bodies.size();
  std::vector<Vec3> w(n), wd(n), a(n), F(n), N(n);  // a = acceleration of the frame origin
  for (size_t i = 0; i < n; ++i) {
    const Body& b = t.bodies[i];
    const bool root = b.parent < 0;
    const Vec3 wp = root ? Vec3::Zero() : w[b.parent];
    const Vec3 wdp = root ? Vec3::Zero() : wd[b.parent];
    const Vec3 ap = root ? Vec3(0, 0, gravity) : a[b.parent];
    const Vec3 r = k.p[i] - (root ? Vec3::Zero() : k.p[b.parent]);
    const Vec3& e = k.axis[i];  // fixed in the parent, so de/dt = wp x e
    const double v = qd[b.coord], acc = qdd[b.coord];
    a[i] = ap + wdp.cross(r) + wp.cross(wp.cross(r));
    if (b.prismatic) {
      w[i] = wp;
      wd[i] = wdp;
      a[i] += e * acc + 2.0 * wp.cross(e) * v;  // relative acceleration + Coriolis
    } else {
      w[i] = wp + e * v;
      wd[i] = wdp + e * acc + wp.cross(e) * v;
    }
    // Newton-Euler for the body about its CoM.
    const Vec3 rc = k.R[i] * b.com;
    const Mat3 Iw = k.R[i] * b.inertia * k.R[i].transpose();
    const Vec3 ac = a[i] + wd[i].cross(rc) + w[i].cross(w[i].cross(rc));
    F[i] = b.mass * ac;
    N[i] = Iw * wd[i] + w[i].cross(Iw * w[i]) + rc.cross(F[i]);  // now about the frame origin
  }
  // Backward pass: F[i], N[i] become the wrench (about p[i]) transmitted by joint i.
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(kFullDofs);
  for (size_t i = n; i-- > 0;) {
    const Body& b = t.bodies[i];
    tau[b.coord] = k.axis[i].dot(b.prismatic ? F[i] : N[i]);
    if (b.parent >= 0) {
      F[b.parent] += F[i];
      N[b.parent] += N[i] + (k.p[i] - k.p[b.parent]).cross(F[i]);
    }
  }
  return tau;
}

inline Eigen::VectorXd full_vector(const Tree& t, const Eigen::VectorXd& x, const char* what) {
  if (x.size() != static_cast<Eigen::Index>(t.free_coords.size()))
    throw std::invalid_argument(std::string("reference: wrong size of ") + what);
  Eigen::VectorXd full = Eigen::VectorXd::Zero(kFullDofs);
  for (size_t j = 0; j < t.free_coords.size(); ++j) full[t.free_coords[j]] = x[j];
  return full;
}

inline Eigen::VectorXd select(const Tree& t, const Eigen::VectorXd& full) {
  Eigen::VectorXd x(t.free_coords.size());
  for (size_t j = 0; j < t.free_coords.size(); ++j) x[j] = full[t.free_coords[j]];
  return x;
}

}  // namespace detail

inline Dynamics compute(const std::string& variant, const std::map<std::string, double>& params,
                        const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  using namespace detail;
  const Tree t = build_tree(variant, params);
  const Eigen::VectorXd qf = full_vector(t, q, "q"), qdf = full_vector(t, qd, "qd");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(kFullDofs);
  const Kinematics k = kinematics(t, qf);
  const int n = static_cast<int>(t.free_coords.size());

  Dynamics out;
  out.M.resize(n, n);
  for (int j = 0; j < n; ++j) {  // column j = joint forces for a unit acceleration of q_j
    Eigen::VectorXd e = zero;
    e[t.free_coords[j]] = 1.0;
    out.M.col(j) = select(t, rnea(t, k, zero, e, 0.0));
  }
  out.Cqd = select(t, rnea(t, k, qdf, zero, 0.0));
  out.g = select(t, rnea(t, k, zero, zero, t.g0));

  // External effects: explicit Jacobian transposes, walking from each propeller to the root.
  Eigen::VectorXd f = zero, d = zero;
  for (size_t b = 0; b < t.bodies.size(); ++b) {
    if (!t.bodies[b].propeller) continue;
    const double gd = qdf[t.bodies[b].coord];
    const Vec3 z = k.R[b].col(2);
    const Vec3 hub = k.p[b];
    const Vec3 thrust = t.c_p * gd * gd * z;
    const Vec3 drag = -t.c_t * gd * std::abs(gd) * z;
    for (int j = static_cast<int>(b); j >= 0; j = t.bodies[j].parent) {
      const Body& J = t.bodies[j];
      const Vec3& e = k.axis[j];
      if (J.prismatic) {
        f[J.coord] -= e.dot(thrust);  // J_v column = e, J_omega column = 0
      } else {                        // J_v column = e x (hub - pivot), J_omega column = e
        f[J.coord] -= e.cross(hub - k.p[j]).dot(thrust);
        d[J.coord] -= e.dot(drag);
      }
    }
  }
  out.f = select(t, f);
  out.d = select(t, d);
  return out;
}

// Potential energy U = sum m g0 z_com (not part of the brief's API; lets tests check g = dU/dq).
inline double potential_energy(const std::string& variant,
                               const std::map<std::string, double>& params,
                               const Eigen::VectorXd& q) {
  using namespace detail;
  const Tree t = build_tree(variant, params);
  const Kinematics k = kinematics(t, full_vector(t, q, "q"));
  double U = 0.0;
  for (size_t i = 0; i < t.bodies.size(); ++i)
    U += t.bodies[i].mass * t.g0 * (k.p[i] + k.R[i] * t.bodies[i].com).z();
  return U;
}

namespace detail {
inline std::map<std::string, double> load_set(const YAML::Node& sets, const std::string& name,
                                              int depth) {
  if (depth > 16) throw std::runtime_error("reference: inherit cycle at '" + name + "'");
  const YAML::Node node = sets[name];
  if (!node || !node.IsMap())
    throw std::runtime_error("reference: no parameter set '" + name + "'");
  std::map<std::string, double> out;
  if (node["inherit"]) out = load_set(sets, node["inherit"].as<std::string>(), depth + 1);
  for (const auto& kv : node) {  // the inheriting set's own values override inherited ones
    const std::string key = kv.first.as<std::string>();
    if (key != "inherit") out[key] = kv.second.as<double>();
  }
  return out;
}
}  // namespace detail

inline std::map<std::string, double> load_parameter_set(const std::string& yaml_path,
                                                        const std::string& set) {
  const YAML::Node root = YAML::LoadFile(yaml_path);
  const YAML::Node sets = root["parameter_sets"];
  if (!sets) throw std::runtime_error("reference: no parameter_sets in " + yaml_path);
  return detail::load_set(sets, set, 0);
}

}  // namespace reference
