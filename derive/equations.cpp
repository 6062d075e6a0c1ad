#include "equations.hpp"

namespace ttgen {
namespace {

ExMatrix zeros(int n) { return ExMatrix(n, ExVector(n, ex(0))); }

bool depends_on(const ex& e, const Coordinate& k) {
  return k.type == JointType::Prismatic ? e.has(k.q) : (e.has(k.s) || e.has(k.c));
}

// 1/2 m |v_com|^2 + 1/2 w^T I w  ->  M, body by body. Columns that are structurally zero for a
// body (joints not above it) contribute nothing and are skipped.
ExMatrix mass_matrix(const Model& model, const Kinematics& kin, const std::vector<BodyEnergy>& energies) {
  const int n = model.size();
  ExMatrix M = zeros(n);
  Vec3 first_moment_N = zero3();  // sum m p_com: its derivatives couple the inertial columns
  ex inertial_mass = 0;
  for (const auto& e : energies) {
    const BodyKinematics& bk = kin.bodies[e.body];
    inertial_mass += e.mass;
    if (e.translation == BodyEnergy::Translation::Full) {
      first_moment_N = first_moment_N + e.mass * com_position_N(e, bk);
      const Jacobian Jv = com_jacobian(e, bk);
      for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j)
          if (!is_zero(Jv[i]) && !is_zero(Jv[j])) M[i][j] += e.mass * dot(Jv[i], Jv[j]);
    }
    if (e.rotation == BodyEnergy::Rotation::Full) {
      for (int i = 0; i < n; ++i) {
        if (is_zero(bk.J_omega[i])) continue;
        const Vec3 Iw = e.inertia * bk.J_omega[i];
        for (int j = 0; j < n; ++j)
          if (j >= i && !is_zero(bk.J_omega[j])) M[i][j] += dot(Iw, bk.J_omega[j]);
      }
    } else {
      // Spin only: 1/2 (a^T I a) gd^2 about the body's own joint axis.
      const int k = model.bodies[e.body].coordinate;
      const Vec3& a = bk.J_omega[k];
      M[k][k] += dot(a, e.inertia * a);
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!kin.is_inertial(i)) continue;
    for (int j = 0; j < n; ++j) {
      if (kin.is_inertial(j)) {
        if (j >= i) M[i][j] += inertial_mass * dot(kin.inertial_axis_N[i], kin.inertial_axis_N[j]);
      } else {
        Vec3 dp;
        for (int r = 0; r < 3; ++r) dp[r] = d_dq(first_moment_N[r], model.coordinates[j]);
        const ex m_ij = dot(kin.inertial_axis_N[i], dp);
        if (j > i) M[i][j] += m_ij;
        else M[j][i] += m_ij;
      }
    }
  }
  // Canonical form: identities such as I (c^2 + s^2) = I become visible, exact zeros become 0,
  // and the emitted program no longer depends on GiNaC's run-to-run term order.
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) M[i][j] = trig_canonical(M[i][j], model);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) M[i][j] = M[j][i];
  return M;
}

}  // namespace

ExVector times_qd(const Model& model, const ExMatrix& C) {
  const int n = model.size();
  ExVector v(n, ex(0));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) v[i] += C[i][j] * model.coordinates[j].qd;
    v[i] = trig_canonical(v[i], model);
  }
  return v;
}

Equations euler_lagrange(const Model& model, const Kinematics& kin, const std::vector<BodyEnergy>& energies) {
  const int n = model.size();
  const auto& q = model.coordinates;
  Equations eq;
  eq.M = mass_matrix(model, kin, energies);

  // Christoffel symbols from the derivatives of M.
  eq.dM_dq.assign(n, ExMatrix());
  for (int k = 0; k < n; ++k) {
    bool any = false;
    for (int i = 0; i < n && !any; ++i)
      for (int j = i; j < n && !any; ++j) any = depends_on(eq.M[i][j], q[k]);
    if (!any) continue;
    eq.dM_dq[k] = zeros(n);
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j)
        if (depends_on(eq.M[i][j], q[k])) eq.dM_dq[k][i][j] = eq.dM_dq[k][j][i] = d_dq(eq.M[i][j], q[k]);
  }
  const auto dM = [&](int k, int i, int j) -> ex { return eq.dM_dq[k].empty() ? ex(0) : eq.dM_dq[k][i][j]; };
  eq.C = zeros(n);
  eq.C_dropped = zeros(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const ex c_ijk = (dM(k, i, j) + dM(j, i, k) - dM(i, j, k)) / 2;
        if (!c_ijk.is_zero()) eq.C[i][j] += c_ijk * q[k].qd;
      }
      eq.C[i][j] = trig_canonical(eq.C[i][j], model);
    }
  eq.Cqd = times_qd(model, eq.C);

  // Gravity.
  ex U = 0;
  for (const auto& e : energies) U += potential_energy(e, kin.bodies[e.body], model);
  eq.g.assign(n, ex(0));
  for (int k = 0; k < n; ++k) eq.g[k] = trig_canonical(d_dq(U, q[k]), model);

  // Thrust at the hub along the joint axis, drag about it: generalized forces by virtual work.
  eq.f.assign(n, ex(0));
  eq.d.assign(n, ex(0));
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    if (!body.propeller || body.coordinate < 0) continue;
    const BodyKinematics& bk = kin.bodies[b];
    const Coordinate& spin = q[body.coordinate];
    const Vec3& a = bk.J_omega[body.coordinate];
    const Vec3 F_B = (body.propeller->thrust * GiNaC::pow(spin.qd, 2)) * a;
    const Vec3 tau_B = (-body.propeller->drag * spin.qd * GiNaC::abs(spin.qd)) * a;
    const Vec3 F_N = bk.R_NB * F_B;
    for (int j = 0; j < n; ++j) {
      eq.f[j] -= kin.is_inertial(j) ? dot(kin.inertial_axis_N[j], F_N) : dot(bk.J_v[j], F_B);
      eq.d[j] -= dot(bk.J_omega[j], tau_B);
    }
  }
  for (int j = 0; j < n; ++j) {
    eq.f[j] = trig_canonical(eq.f[j], model);
    eq.d[j] = trig_canonical(eq.d[j], model);
  }
  return eq;
}

ExMatrix mass_matrix_derivative(const Model& model, const Equations& eq) {
  const int n = model.size();
  ExMatrix Md = zeros(n);
  for (int k = 0; k < n; ++k) {
    if (eq.dM_dq[k].empty()) continue;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Md[i][j] += eq.dM_dq[k][i][j] * model.coordinates[k].qd;
  }
  return Md;
}

}  // namespace ttgen
