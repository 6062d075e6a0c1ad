#include "equations.hpp"

#include "polynomial.hpp"

namespace ttgen {
namespace {

ExMatrix zeros(int n) { return ExMatrix(n, ExVector(n, ex(0))); }

// d e / d q_k for every coordinate k, trig-canonical: e is expanded once and differentiated as a
// polynomial (GiNaC's diff of the unexpanded products cost most of stage 4).
ExVector gradient(const Model& model, const ex& e) {
  const ex expanded = e.expand();
  const Ring ring(model, {&expanded});
  const Polynomial p = ring.from_ex(expanded);
  ExVector g;
  for (const auto& k : model.coordinates) g.push_back(ring.to_ex(ring.d_dq(p, k)));
  return g;
}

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
  std::array<ExVector, 3> d_first_moment_N;  // [r][j]
  for (int r = 0; r < 3; ++r) d_first_moment_N[r] = gradient(model, first_moment_N[r]);
  for (int i = 0; i < n; ++i) {
    if (!kin.is_inertial(i)) continue;
    for (int j = 0; j < n; ++j) {
      if (kin.is_inertial(j)) {
        if (j >= i) M[i][j] += inertial_mass * dot(kin.inertial_axis_N[i], kin.inertial_axis_N[j]);
      } else {
        const Vec3 dp = {d_first_moment_N[0][j], d_first_moment_N[1][j], d_first_moment_N[2][j]};
        const ex m_ij = dot(kin.inertial_axis_N[i], dp);
        if (j > i) M[i][j] += m_ij;
        else M[j][i] += m_ij;
      }
    }
  }
  // Expanded, and mirrored; euler_lagrange puts it into canonical form on polynomials.
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) M[i][j] = M[i][j].expand();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) M[i][j] = M[j][i];
  return M;
}

std::vector<const ex*> pointers(const ExMatrix& m) {
  std::vector<const ex*> v;
  for (const auto& row : m)
    for (const ex& e : row) v.push_back(&e);
  return v;
}

// C qd on polynomials: each C_ij shifted by its speed, summed.
ExVector times_qd(const Model& model, const Ring& ring, const std::vector<std::vector<Polynomial>>& C) {
  const int n = model.size();
  ExVector v(n);
  for (int i = 0; i < n; ++i) {
    PolynomialSum sum(ring);
    for (int j = 0; j < n; ++j) sum.add(C[i][j], GiNaC::numeric(1), ring.variable(model.coordinates[j].qd));
    v[i] = ring.to_ex(sum.finish());
  }
  return v;
}

}  // namespace

ExVector times_qd(const Model& model, const ExMatrix& C) {
  const Ring ring(model, pointers(C));
  std::vector<std::vector<Polynomial>> Cp(C.size());
  for (size_t i = 0; i < C.size(); ++i)
    for (const ex& e : C[i]) Cp[i].push_back(ring.from_ex(e));
  return times_qd(model, ring, Cp);
}

Equations euler_lagrange(const Model& model, const Kinematics& kin, const std::vector<BodyEnergy>& energies,
                         bool with_Cqd) {
  const int n = model.size();
  const auto& q = model.coordinates;
  Equations eq;
  eq.M = mass_matrix(model, kin, energies);

  // M's canonical form, read once as polynomials (c^2 -> 1 - s^2 as the terms are read):
  // identities such as I (c^2 + s^2) = I become visible, exact zeros become 0, and the emitted
  // program no longer depends on GiNaC's run-to-run term order. Then the Christoffel symbols from
  // its derivatives, on the same polynomials.
  const Ring ring(model, pointers(eq.M));
  std::vector<std::vector<Polynomial>> M(n, std::vector<Polynomial>(n));
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      M[i][j] = M[j][i] = ring.from_ex(eq.M[i][j]);
      eq.M[i][j] = eq.M[j][i] = ring.to_ex(M[i][j]);
    }
  std::vector<std::vector<std::vector<Polynomial>>> dM_dq(n);  // [k][i][j]; empty where M has no q_k
  for (int k = 0; k < n; ++k) {
    bool any = false;
    for (int i = 0; i < n && !any; ++i)
      for (int j = i; j < n && !any; ++j) any = ring.depends_on(M[i][j], q[k]);
    if (!any) continue;
    dM_dq[k].assign(n, std::vector<Polynomial>(n));
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) dM_dq[k][i][j] = dM_dq[k][j][i] = ring.d_dq(M[i][j], q[k]);
  }
  const GiNaC::numeric half(1, 2);
  std::vector<std::vector<Polynomial>> C(n, std::vector<Polynomial>(n));
  eq.C = zeros(n);
  eq.C_dropped = zeros(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      // c_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i), times qd_k
      PolynomialSum sum(ring);
      for (int k = 0; k < n; ++k) {
        const int qd_k = ring.variable(q[k].qd);
        if (!dM_dq[k].empty()) sum.add(dM_dq[k][i][j], half, qd_k);
        if (!dM_dq[j].empty()) sum.add(dM_dq[j][i][k], half, qd_k);
        if (!dM_dq[i].empty()) sum.add(dM_dq[i][j][k], -half, qd_k);
      }
      C[i][j] = sum.finish();
      eq.C[i][j] = ring.to_ex(C[i][j]);
    }
  if (with_Cqd) eq.Cqd = times_qd(model, ring, C);

  // Gravity.
  ex U = 0;
  for (const auto& e : energies) U += potential_energy(e, kin.bodies[e.body], model);
  eq.g = gradient(model, U);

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
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (const auto& k : model.coordinates)
        if (depends_on(eq.M[i][j], k)) Md[i][j] += d_dq(eq.M[i][j], k) * k.qd;
  return Md;
}

}  // namespace ttgen
