#include "coriolis.hpp"

#include "progress.hpp"
#include "spatial.hpp"

#include <array>

namespace ttgen {
namespace {

// A linear map from motions to forces in one body's axes; column k is the image of the k-th unit
// motion (w_x, w_y, w_z, v_x, v_y, v_z).
using Operator = std::array<Force, 6>;

Operator zero_operator() {
  Operator A;
  A.fill(Force{zero3(), zero3()});
  return A;
}

Motion unit_motion(int k) {
  Motion m{zero3(), zero3()};
  (k < 3 ? m.w : m.v)[k % 3] = 1;
  return m;
}

ex component(const Motion& m, int k) { return k < 3 ? m.w[k] : m.v[k - 3]; }

Force image(const Operator& A, const Motion& m) {
  Force f{zero3(), zero3()};
  for (int k = 0; k < 6; ++k) {
    const ex c = component(m, k);
    if (!c.is_zero()) f = f + c * A[k];
  }
  return f;
}

// The body's B(v) m = 1/2 [v x* (I m) - I (v x m) + m x* (I v)], column by column.
Operator body_coriolis(const ex& mass, const Vec3& h, const Mat3& J, const Motion& v, Intermediates& lets) {
  const Force Iv = let(lets, momentum(mass, h, J, v));
  Operator B;
  for (int k = 0; k < 6; ++k) {
    const Motion e = unit_motion(k);
    const Force col = cross_star(v, momentum(mass, h, J, e)) - momentum(mass, h, J, cross(v, e)) + cross_star(e, Iv);
    B[k] = let(lets, GiNaC::numeric(1, 2) * col);
  }
  return B;
}

// A child's operator seen from its parent: X^T A X, X the motion transform from parent to child.
Operator operator_to_parent(const Operator& A, const Mat3& R_PB, const Vec3& r) {
  Operator P;
  for (int k = 0; k < 6; ++k) P[k] = to_parent(image(A, to_child(unit_motion(k), R_PB, r)), R_PB, r);
  return P;
}

bool is_zero(const Operator& A) {
  for (const Force& f : A)
    if (!ttgen::is_zero(f.n) || !ttgen::is_zero(f.f)) return false;
  return true;
}

// A joint's axis S and its rate dS/dt in some body's axes.
struct Column {
  int coordinate;
  Motion S, S_dot;
};

}  // namespace

Program coriolis_matrix(const Model& model, const Kinematics& kin, const GiNaC::exmap& constants) {
  Intermediates lets;
  const std::map<int, ex> entries = coriolis_entries(model, kin, {}, lets);
  return Program(lets.definitions, std::vector<std::pair<int, ex>>(entries.begin(), entries.end()), constants);
}

std::map<int, ex> coriolis_entries(const Model& model, const Kinematics& kin, const CoriolisOptions& options,
                                   Intermediates& lets) {
  const size_t bodies = model.bodies.size();
  const int n = model.size();
  const JointGeometry joints = joint_geometry(model);
  const auto speed = [&](int k) { return options.speed_kept.empty() || options.speed_kept[k] ? ex(model.coordinates[k].qd) : ex(0); };

  // Forward pass: each body's velocity and the axes (with their rates) of the joints from the root
  // down to it, all in its own axes. dS/dt = v x S for the body the joint moves.
  std::vector<Motion> v(bodies, Motion{zero3(), zero3()});
  std::vector<std::vector<Column>> columns(bodies);
  for (size_t b = 0; b < bodies; ++b) {
    progress::step(static_cast<long>(b + 1), static_cast<long>(bodies), "body");
    const Body& body = model.bodies[b];
    const Mat3& R = kin.bodies[b].R_PB;
    const Vec3& r = joints.r_PB[b];
    Motion vb{zero3(), zero3()};
    if (body.parent >= 0) {
      vb = to_child(v[body.parent], R, r);
      for (const Column& c : columns[body.parent])
        columns[b].push_back({c.coordinate, let(lets, to_child(c.S, R, r)), let(lets, to_child(c.S_dot, R, r))});
    }
    if (body.coordinate >= 0) {
      const Motion S = joint_motion(body, joints.axis[b]);
      vb = let(lets, vb + speed(body.coordinate) * S);
      columns[b].push_back({body.coordinate, S, let(lets, cross(vb, S))});
    }
    v[b] = let(lets, vb);
  }

  // Backward pass: each subtree's composite inertia and composite B, in its root's axes.
  std::vector<ex> mass(bodies, ex(0));
  std::vector<Vec3> h(bodies, zero3());
  std::vector<Mat3> J(bodies, Mat3{zero3(), zero3(), zero3()});
  std::vector<Operator> B(bodies, zero_operator());
  for (size_t b = 0; b < bodies; ++b) {
    own_inertia(model.bodies[b], mass[b], h[b], J[b]);
    if (!model.bodies[b].massless) B[b] = body_coriolis(mass[b], h[b], J[b], v[b], lets);
  }
  for (size_t b = bodies; b-- > 0;) {
    let_composite(lets, h[b], J[b]);
    for (Force& col : B[b]) col = let(lets, col);
    const int p = model.bodies[b].parent;
    if (p < 0) continue;
    add_to_parent(mass[b], h[b], J[b], kin.bodies[b].R_PB, joints.r_PB[b], lets, mass[p], h[p], J[p]);
    if (is_zero(B[b])) continue;
    const Operator up = operator_to_parent(B[b], kin.bodies[b].R_PB, joints.r_PB[b]);
    for (int k = 0; k < 6; ++k) B[p][k] = B[p][k] + up[k];
  }

  // Entries: row r against the joints at and above it in r's axes; column r (F_r) against the
  // joints above it.
  std::map<int, ex> entries;
  for (size_t b = 0; b < bodies && options.bodies; ++b) {
    if (model.bodies[b].coordinate < 0) continue;
    const std::vector<Column>& above = columns[b];
    const Column& own = above.back();
    const int r = own.coordinate;
    for (const Column& s : above) {
      if (s.coordinate == r) continue;
      entries[r * n + s.coordinate] += dot(own.S, momentum(mass[b], h[b], J[b], s.S_dot) + image(B[b], s.S));
    }
    const Force F = let(lets, momentum(mass[b], h[b], J[b], own.S_dot) + image(B[b], own.S));
    entries[r * n + r] += dot(own.S, F);
    for (const Column& a : above)
      if (a.coordinate != r) entries[a.coordinate * n + r] += dot(a.S, F);
  }
  // The gyroscopes: -w_i . (h x w_j) over the joints at and above the parent, w their angular axes;
  // skew in (i, j), so each pair is formed once and mirrored with its sign (exactly skew in floating
  // point too).
  for (const Gyroscope& g : options.gyroscopes) {
    if (model.bodies[g.body].parent < 0) continue;  // on the world: no joint above to couple
    const std::vector<Column>& above = columns[model.bodies[g.body].parent];
    for (size_t a = 0; a < above.size(); ++a)
      for (size_t b = a + 1; b < above.size(); ++b) {
        const int i = above[a].coordinate, j = above[b].coordinate;
        const ex e = lets.let(-dot(above[a].S.w, cross(g.h_parent, above[b].S.w)));
        entries[i * n + j] += e;
        entries[j * n + i] -= e;
      }
  }
  for (auto it = entries.begin(); it != entries.end();) it = it->second.is_zero() ? entries.erase(it) : std::next(it);
  return entries;
}

}  // namespace ttgen
