// Self-test of tests/reference_dynamics.hpp: the reference must be right before it can judge the
// symbolic derivation. Checks are structural (symmetry, definiteness, Lagrange identities) or
// closed forms that hold exactly for the ideal parameter set.
#include "reference_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#ifndef TTGEN_SOURCE_DIR
#define TTGEN_SOURCE_DIR "."
#endif

namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Params = std::map<std::string, double>;

const char* const kVariants[] = {"full", "spherical", "quarter"};
const char* const kSets[] = {"ideal", "cad"};

std::string yaml_path() {
  const std::string p = std::string(TTGEN_SOURCE_DIR) + "/models/twist_tilt.yaml";
  return std::ifstream(p).good() ? p : "models/twist_tilt.yaml";
}

const Params& params(const std::string& set) {
  static std::map<std::string, Params> cache;
  auto it = cache.find(set);
  if (it == cache.end()) it = cache.emplace(set, reference::load_parameter_set(yaml_path(), set)).first;
  return it->second;
}

int dofs(const std::string& v) { return v == "full" ? 18 : v == "spherical" ? 15 : 3; }

// Random state; theta (pitch) is kept away from +-90 deg where the Euler rates are singular.
void random_state(const std::string& v, std::mt19937& rng, VectorXd& q, VectorXd& qd) {
  std::uniform_real_distribution<double> ang(-3.0, 3.0), pos(-1.0, 1.0), pitch(-1.2, 1.2),
      rate(-2.0, 2.0), spin(-300.0, 300.0);
  const int n = dofs(v), off = v == "full" ? 0 : v == "spherical" ? 3 : 6;
  q.resize(n);
  qd.resize(n);
  for (int j = 0; j < n; ++j) {
    const int k = j + off;  // index in the full 18-vector
    q[j] = k < 3 ? pos(rng) : k == 4 ? pitch(rng) : ang(rng);
    qd[j] = (k >= 6 && (k - 6) % 3 == 2) ? spin(rng) : rate(rng);
  }
}

TEST(ReferenceDynamics, LoaderAppliesInherit) {
  const Params& cad = params("cad");
  const Params& ideal = params("ideal");
  EXPECT_DOUBLE_EQ(cad.at("d_A_y"), 0.04866);
  EXPECT_EQ(ideal.at("d_A_y"), 0.0);                // overridden
  EXPECT_DOUBLE_EQ(ideal.at("m_A"), cad.at("m_A"));  // inherited
  EXPECT_EQ(ideal.size(), cad.size());
  EXPECT_EQ(ideal.count("inherit"), 0u);
}

TEST(ReferenceDynamics, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937 rng(12345);
  for (const char* set : kSets)
    for (const char* v : kVariants)
      for (int trial = 0; trial < 10; ++trial) {
        VectorXd q, qd;
        random_state(v, rng, q, qd);
        const MatrixXd M = reference::compute(v, params(set), q, qd).M;
        ASSERT_EQ(M.rows(), dofs(v));
        EXPECT_LE((M - M.transpose()).norm(), 1e-13 * M.norm()) << set << " " << v;
        Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (M + M.transpose()));
        EXPECT_GT(es.eigenvalues().minCoeff(), 1e-9 * es.eigenvalues().maxCoeff()) << set << " " << v;
      }
}

// Lagrange: Cqd = Mdot qd - dT/dq with T = 0.5 qd^T M qd, hence qd^T Cqd = 0.5 qd^T Mdot qd.
// Mdot and dT/dq come from central differences of M (the only finite differences anywhere).
TEST(ReferenceDynamics, VelocityProductsMatchLagrange) {
  std::mt19937 rng(777);
  for (const char* set : kSets)
    for (const char* v : kVariants)
      for (int trial = 0; trial < 5; ++trial) {
        VectorXd q, qd;
        random_state(v, rng, q, qd);
        const Params& p = params(set);
        auto M = [&](const VectorXd& x) { return reference::compute(v, p, x, qd).M; };
        // Spin rates reach 300 rad/s, so scale the time step to keep the q step near 1e-5.
        const double ht = 1e-5 / qd.norm(), h = 1e-5;
        const MatrixXd Mdot = (M(q + ht * qd) - M(q - ht * qd)) / (2 * ht);
        VectorXd dTdq(q.size());
        for (int k = 0; k < q.size(); ++k) {
          VectorXd e = VectorXd::Zero(q.size());
          e[k] = h;
          dTdq[k] = 0.5 * qd.dot((M(q + e) - M(q - e)) * qd) / (2 * h);
        }
        const VectorXd Cqd = reference::compute(v, p, q, qd).Cqd;
        const double scale = (Mdot * qd).norm() + dTdq.norm();
        EXPECT_LE((Cqd - (Mdot * qd - dTdq)).norm(), 1e-6 * scale) << set << " " << v;
        EXPECT_NEAR(qd.dot(Cqd), 0.5 * qd.dot(Mdot * qd), 1e-6 * scale * qd.norm()) << set << " " << v;
      }
}

TEST(ReferenceDynamics, GravityIsGradientOfPotential) {
  std::mt19937 rng(4242);
  const double h = 1e-6;
  for (const char* set : kSets)
    for (const char* v : kVariants)
      for (int trial = 0; trial < 5; ++trial) {
        VectorXd q, qd;
        random_state(v, rng, q, qd);
        const Params& p = params(set);
        const VectorXd g = reference::compute(v, p, q, qd).g;
        for (int k = 0; k < q.size(); ++k) {
          VectorXd e = VectorXd::Zero(q.size());
          e[k] = h;
          const double dU = (reference::potential_energy(v, p, q + e) -
                             reference::potential_energy(v, p, q - e)) / (2 * h);
          EXPECT_NEAR(g[k], dU, 1e-7 * (1.0 + g.norm())) << set << " " << v << " k=" << k;
        }
      }
}

// Quarter copter, ideal set: the arc and shaft CoMs lie on the twist axis and the propeller CoM is
// the hub, so only the propeller mass has a gravity lever, and the thrust line meets all three
// joint axes.
TEST(ReferenceDynamics, QuarterIdealClosedForms) {
  const Params& p = params("ideal");
  const double mP = p.at("m_P"), g0 = p.at("g0"), lP = p.at("l_P"), ct = p.at("c_t");
  std::mt19937 rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    VectorXd q, qd;
    random_state("quarter", rng, q, qd);
    const double a = q[0], b = q[1], gd = qd[2];
    const reference::Dynamics D = reference::compute("quarter", p, q, qd);
    const double tol = 1e-14;
    EXPECT_NEAR(D.g[0], -mP * g0 * lP * std::sin(a) * std::cos(b), tol);
    EXPECT_NEAR(D.g[1], -mP * g0 * lP * std::cos(a) * std::sin(b), tol);
    EXPECT_NEAR(D.g[2], 0.0, tol);
    const double k = ct * gd * std::abs(gd);
    EXPECT_NEAR(D.d[0], k * std::sin(b), 1e-12 * std::abs(k));
    EXPECT_NEAR(D.d[1], 0.0, 1e-12 * std::abs(k));
    EXPECT_NEAR(D.d[2], k, 1e-12 * std::abs(k));
    EXPECT_LE(D.f.norm(), 1e-13 * p.at("c_p") * gd * gd);
    // A few inertia entries that are short in closed form.
    const double Ipzz = p.at("I_P_zz");
    EXPECT_NEAR(D.M(2, 2), Ipzz, 1e-15);
    EXPECT_NEAR(D.M(0, 2), Ipzz * std::sin(b), 1e-15);
    EXPECT_NEAR(D.M(1, 2), 0.0, 1e-15);
    // The propeller is not axisymmetric (I_P_xx != I_P_yy), so its tilt inertia depends on gamma.
    const double sg = std::sin(q[2]), cg = std::cos(q[2]);
    EXPECT_NEAR(D.M(1, 1),
                p.at("I_S_yy") + mP * lP * lP + p.at("I_P_xx") * sg * sg + p.at("I_P_yy") * cg * cg,
                1e-14);
  }
}

TEST(ReferenceDynamics, FullTranslationalBlock) {
  std::mt19937 rng(2024);
  for (const char* set : kSets) {
    const Params& p = params(set);
    const double m = p.at("m_B") + 4 * (p.at("m_A") + p.at("m_S") + p.at("m_P"));
    for (int trial = 0; trial < 10; ++trial) {
      VectorXd q, qd;
      random_state("full", rng, q, qd);
      const reference::Dynamics D = reference::compute("full", p, q, qd);
      EXPECT_LE((D.M.topLeftCorner(3, 3) - m * Eigen::Matrix3d::Identity()).norm(), 1e-14) << set;
      EXPECT_LE((D.g.head(3) - Vector3d(0, 0, m * p.at("g0"))).norm(), 1e-13) << set;
      EXPECT_LE(D.d.head(3).norm(), 1e-16) << set;  // drag is a pure torque
    }
  }
}

// Full copter with level base (Euler angles 0, base frame = N up to translation): thrust and drag
// generalized forces from hand-written hub positions and thrust directions. The arm rows hold
// in any attitude and for either parameter set (they only involve the hub and the joint axes).
TEST(ReferenceDynamics, FullThrustAndDragClosedForms) {
  std::mt19937 rng(31);
  for (const char* set : kSets) {
    const Params& p = params(set);
    const double lS = p.at("l_S"), lP = p.at("l_P"), cp = p.at("c_p"), ct = p.at("c_t");
    for (int trial = 0; trial < 10; ++trial) {
      VectorXd q, qd;
      random_state("full", rng, q, qd);
      const reference::Dynamics Dany = reference::compute("full", p, q, qd);
      q.segment(3, 3).setZero();
      const reference::Dynamics D = reference::compute("full", p, q, qd);
      Vector3d force = Vector3d::Zero(), moment = Vector3d::Zero(), drag = Vector3d::Zero();
      double scale = 0;
      for (int i = 0; i < 4; ++i) {
        const double a = q[6 + 3 * i], b = q[7 + 3 * i], gd = qd[8 + 3 * i];
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(i * M_PI / 2, Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(a, Vector3d::UnitX())).toRotationMatrix();
        const Vector3d dir = R * Vector3d(std::sin(b), 0, std::cos(b));
        const Vector3d hub = R * Vector3d(lS + lP * std::sin(b), 0, lP * std::cos(b));
        const Vector3d F = cp * gd * gd * dir;
        force += F;
        moment += hub.cross(F);
        drag += -ct * gd * std::abs(gd) * dir;
        scale += cp * gd * gd;
        for (const reference::Dynamics* X : {&D, &Dany}) {
          EXPECT_NEAR(X->f[6 + 3 * i], 0, 1e-14 * scale);
          EXPECT_NEAR(X->f[7 + 3 * i], 0, 1e-14 * scale);
          EXPECT_NEAR(X->f[8 + 3 * i], 0, 1e-14 * scale);
          const double k = ct * gd * std::abs(gd);
          EXPECT_NEAR(X->d[6 + 3 * i], k * std::sin(b), 1e-13 * std::abs(k));
          EXPECT_NEAR(X->d[7 + 3 * i], 0, 1e-13 * std::abs(k));
          EXPECT_NEAR(X->d[8 + 3 * i], k, 1e-13 * std::abs(k));
        }
      }
      // Rows psi, theta, phi are about z, y, x when the Euler angles are zero.
      const Vector3d f_rot(D.f[5], D.f[4], D.f[3]), d_rot(D.d[5], D.d[4], D.d[3]);
      EXPECT_LE((D.f.head(3) + force).norm(), 1e-13 * scale) << set;
      EXPECT_LE((f_rot + moment).norm(), 1e-13 * scale) << set;
      EXPECT_LE((d_rot + drag).norm(), 1e-13 * scale) << set;
    }
  }
}

// Spherical = full with x = y = z = 0: same rows and columns.
TEST(ReferenceDynamics, SphericalIsFullRestricted) {
  std::mt19937 rng(5);
  const Params& p = params("cad");
  for (int trial = 0; trial < 5; ++trial) {
    VectorXd q, qd;
    random_state("spherical", rng, q, qd);
    VectorXd qf = VectorXd::Zero(18), qdf = VectorXd::Zero(18);
    qf.tail(15) = q;
    qdf.tail(15) = qd;
    const reference::Dynamics S = reference::compute("spherical", p, q, qd);
    const reference::Dynamics F = reference::compute("full", p, qf, qdf);
    EXPECT_LE((S.M - F.M.bottomRightCorner(15, 15)).norm(), 1e-13);
    EXPECT_LE((S.Cqd - F.Cqd.tail(15)).norm(), 1e-12 * (1 + S.Cqd.norm()));
    EXPECT_LE((S.g - F.g.tail(15)).norm(), 1e-13);
    EXPECT_LE((S.f - F.f.tail(15)).norm(), 1e-13 * (1 + S.f.norm()));
    EXPECT_LE((S.d - F.d.tail(15)).norm(), 1e-13 * (1 + S.d.norm()));
  }
}

}  // namespace
