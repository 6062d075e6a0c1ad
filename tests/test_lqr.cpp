// Tests for the CARE solver / LQR gain design (runtime/lqr.hpp).
#include "lqr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ttgen::runtime::lqr;
using ttgen::runtime::LqrResult;
namespace detail = ttgen::runtime::lqr_detail;

namespace {

MatrixXd diag(std::initializer_list<double> d) {
  VectorXd v(static_cast<Eigen::Index>(d.size()));
  Eigen::Index i = 0;
  for (double x : d) v(i++) = x;
  return v.asDiagonal();
}

MatrixXd random_matrix(std::mt19937& gen, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> nd(0.0, 1.0);
  MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = nd(gen);
  return M;
}

double relative_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                         const MatrixXd& P) {
  return detail::care_relative_residual(A, B, Q, R, P);
}

// Properties every solution must have: residual, symmetry, PSD, Hurwitz closed loop, K = R^-1 B^T P.
void check_solution(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const LqrResult& s, const char* label, double tol = 1e-9) {
  const Eigen::Index n = A.rows(), m = B.cols();
  ASSERT_EQ(s.P.rows(), n);
  ASSERT_EQ(s.P.cols(), n);
  ASSERT_EQ(s.K.rows(), m);
  ASSERT_EQ(s.K.cols(), n);
  const double res = relative_residual(A, B, Q, R, s.P);
  std::printf("  [%s] relative CARE residual = %.3e\n", label, res);
  EXPECT_LT(res, tol) << label;
  EXPECT_EQ((s.P - s.P.transpose()).cwiseAbs().maxCoeff(), 0.0) << label;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(s.P);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-10 * es.eigenvalues().cwiseAbs().maxCoeff()) << label;
  Eigen::EigenSolver<MatrixXd> cl(A - B * s.K, false);
  EXPECT_LT(cl.eigenvalues().real().maxCoeff(), 0.0) << label;
  const MatrixXd Kref = R.llt().solve(B.transpose() * s.P);
  EXPECT_LE((s.K - Kref).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + Kref.cwiseAbs().maxCoeff())) << label;
}

template <typename F>
void expect_invalid_argument_containing(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument containing \"" << needle << "\"";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

// Closed form of the double-integrator LQR: K = [sqrt(q1/r), sqrt(q2/r + 2 sqrt(q1/r))],
// P = [[p12 p22 / r, p12], [p12, p22]], p12 = sqrt(q1 r), p22 = sqrt(r (q2 + 2 p12)).
struct DoubleIntegratorCase {
  double q1, q2, r;
};

}  // namespace

TEST(Lqr, DoubleIntegratorClosedForm) {
  const std::vector<DoubleIntegratorCase> cases = {
      {1.0, 1.0, 1.0},   {10.0, 0.1, 0.1},  // thesis weights
      {1e-6, 1.0, 1e-3},                   // thesis weights
      {2.0, 0.0, 0.5},   {1e-6, 1e-6, 1.0}, {100.0, 3.0, 1e-2}, {0.3, 7.0, 4.0}, {1e4, 1e2, 1e-4},
  };
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (const auto& c : cases) {
    const MatrixXd Q = diag({c.q1, c.q2});
    const MatrixXd R = MatrixXd::Constant(1, 1, c.r);
    const LqrResult s = lqr(A, B, Q, R);
    const double k1 = std::sqrt(c.q1 / c.r);
    const double k2 = std::sqrt(c.q2 / c.r + 2.0 * std::sqrt(c.q1 / c.r));
    const double p12 = std::sqrt(c.q1 * c.r), p22 = std::sqrt(c.r * (c.q2 + 2.0 * p12));
    const double p11 = p12 * p22 / c.r;
    char label[96];
    std::snprintf(label, sizeof label, "double integrator q=(%g,%g) r=%g", c.q1, c.q2, c.r);
    std::printf("  [%s] |K - K_exact| = (%.2e, %.2e)\n", label, std::abs(s.K(0, 0) - k1),
                std::abs(s.K(0, 1) - k2));
    // 1e-10 absolute, relative for entries larger than 1.
    EXPECT_NEAR(s.K(0, 0), k1, 1e-10 * std::max(1.0, k1)) << label;
    EXPECT_NEAR(s.K(0, 1), k2, 1e-10 * std::max(1.0, k2)) << label;
    EXPECT_NEAR(s.P(0, 0), p11, 1e-10 * std::max(1.0, p11)) << label;
    EXPECT_NEAR(s.P(0, 1), p12, 1e-10 * std::max(1.0, p12)) << label;
    EXPECT_NEAR(s.P(1, 1), p22, 1e-10 * std::max(1.0, p22)) << label;
    check_solution(A, B, Q, R, s, label);
  }
}

TEST(Lqr, ScalarClosedForm) {
  struct Case {
    double a, b, q, r;
  };
  const std::vector<Case> cases = {
      {1.0, 1.0, 1.0, 1.0}, {-2.0, 0.5, 3.0, 0.1}, {5.0, 2.0, 0.0, 1.0},  // q = 0, unstable a: p = 2 a r / b^2
      {-1.0, 1.0, 0.0, 1.0},                                               // q = 0, stable a: p = 0
      {0.0, 1.0, 4.0, 1.0},  {1e-3, 10.0, 1e3, 1e-2}, {3.0, -1.5, 2.0, 7.0},
  };
  for (const auto& c : cases) {
    const MatrixXd A = MatrixXd::Constant(1, 1, c.a), B = MatrixXd::Constant(1, 1, c.b);
    const MatrixXd Q = MatrixXd::Constant(1, 1, c.q), R = MatrixXd::Constant(1, 1, c.r);
    const LqrResult s = lqr(A, B, Q, R);
    const double p = (c.a * c.r + std::sqrt(c.a * c.a * c.r * c.r + c.b * c.b * c.q * c.r)) / (c.b * c.b);
    char label[96];
    std::snprintf(label, sizeof label, "scalar a=%g b=%g q=%g r=%g", c.a, c.b, c.q, c.r);
    EXPECT_NEAR(s.P(0, 0), p, 1e-12 * std::max(1.0, std::abs(p))) << label;
    EXPECT_NEAR(s.K(0, 0), c.b * p / c.r, 1e-12 * std::max(1.0, std::abs(c.b * p / c.r))) << label;
    check_solution(A, B, Q, R, s, label);
  }
}

TEST(Lqr, Random6State3Input) {
  for (unsigned seed : {1u, 2u, 3u, 42u, 2024u}) {
    std::mt19937 gen(seed);
    const MatrixXd A = random_matrix(gen, 6, 6);
    const MatrixXd B = random_matrix(gen, 6, 3);
    const MatrixXd C = random_matrix(gen, 4, 6);
    const MatrixXd Q = C.transpose() * C;  // rank 4: PSD, not PD
    const MatrixXd N = random_matrix(gen, 3, 3);
    const MatrixXd R = N * N.transpose() + 0.1 * MatrixXd::Identity(3, 3);
    const LqrResult s = lqr(A, B, Q, R);
    const std::string label = "random 6x3 seed " + std::to_string(seed);
    check_solution(A, B, Q, R, s, label.c_str());
  }
}

TEST(Lqr, RandomLarger) {
  // Up to ~40 states (the design-tool range); lightly damped/unstable random A.
  for (int n : {12, 25, 40}) {
    std::mt19937 gen(1000u + static_cast<unsigned>(n));
    const int m = n / 4;
    const MatrixXd A = random_matrix(gen, n, n) / std::sqrt(static_cast<double>(n));
    const MatrixXd B = random_matrix(gen, n, m);
    const MatrixXd Q = MatrixXd::Identity(n, n);
    const MatrixXd R = MatrixXd::Identity(m, m);
    const LqrResult s = lqr(A, B, Q, R);
    const std::string label = "random n=" + std::to_string(n) + " m=" + std::to_string(m);
    check_solution(A, B, Q, R, s, label.c_str());
  }
}

TEST(Lqr, BlockDoubleIntegrator3Axis) {
  const MatrixXd I3 = MatrixXd::Identity(3, 3), Z3 = MatrixXd::Zero(3, 3);
  MatrixXd A(6, 6), B(6, 3);
  A << Z3, I3, Z3, Z3;
  B << Z3, I3;
  const MatrixXd Q = diag({10, 10, 1e-6, 0.1, 0.1, 1});
  const MatrixXd R = diag({0.1, 1e-3, 1e-3});
  const LqrResult s = lqr(A, B, Q, R);
  check_solution(A, B, Q, R, s, "block 3-axis double integrator");
  // The axes decouple: each is a double integrator with its own closed form.
  for (int i = 0; i < 3; ++i) {
    const double q1 = Q(i, i), q2 = Q(i + 3, i + 3), r = R(i, i);
    const double k1 = std::sqrt(q1 / r), k2 = std::sqrt(q2 / r + 2.0 * std::sqrt(q1 / r));
    EXPECT_NEAR(s.K(i, i), k1, 1e-10 * std::max(1.0, k1)) << "axis " << i;
    EXPECT_NEAR(s.K(i, i + 3), k2, 1e-10 * std::max(1.0, k2)) << "axis " << i;
    for (int j = 0; j < 6; ++j) {
      if (j != i && j != i + 3) {
        EXPECT_NEAR(s.K(i, j), 0.0, 1e-10) << "axis " << i << " col " << j;
      }
    }
  }
}

TEST(Lqr, StableUncontrollableModeIsFine) {
  // diag(-1, 1) with only the unstable mode actuated: stabilizable.
  const MatrixXd A = diag({-1.0, 1.0});
  MatrixXd B(2, 1);
  B << 0, 1;
  const LqrResult s = lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  check_solution(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), s, "stable uncontrollable mode");
  EXPECT_NEAR(s.P(0, 0), 0.5, 1e-12);  // -2 p11 + 1 = 0
  EXPECT_NEAR(s.K(0, 0), 0.0, 1e-12);
}

TEST(Lqr, LyapunovSolverMatchesKronecker) {
  std::mt19937 gen(7);
  const int n = 5;
  MatrixXd F = random_matrix(gen, n, n) - 4.0 * MatrixXd::Identity(n, n);
  const MatrixXd Cm = random_matrix(gen, n, n);
  const MatrixXd C = Cm + Cm.transpose();
  const MatrixXd X = detail::solve_lyapunov(F, C);
  // vec(F^T X + X F) = (I kron F^T + F^T kron I) vec(X)
  MatrixXd Kr = MatrixXd::Zero(n * n, n * n);
  const MatrixXd I = MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Kr.block(i * n, j * n, n, n) += I(i, j) * F.transpose();
      Kr.block(i * n, j * n, n, n) += F(j, i) * I;
    }
  const VectorXd x = Kr.fullPivLu().solve(Eigen::Map<const VectorXd>(C.data(), n * n));
  const MatrixXd Xk = Eigen::Map<const MatrixXd>(x.data(), n, n);
  EXPECT_LT((X - Xk).norm(), 1e-12 * Xk.norm());
  EXPECT_LT((F.transpose() * X + X * F - C).norm(), 1e-12 * C.norm());
}

TEST(LqrErrors, UnstabilizablePair) {
  const MatrixXd A = diag({1.0, -1.0});
  MatrixXd B(2, 1);
  B << 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)); },
                                     "(A,B) is not stabilizable: the mode at lambda = 1 ");
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)); },
                                     "stable invariant subspace of the Hamiltonian is singular");
}

TEST(LqrErrors, UncontrollableModeOnImaginaryAxis) {
  const MatrixXd A = diag({0.0, -1.0});
  MatrixXd B(2, 1);
  B << 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)); },
                                     "(A,B) is not stabilizable: the mode at lambda = 0 ");
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)); },
                                     "imaginary axis");
}

TEST(LqrErrors, UndetectableOscillator) {
  // Undamped oscillator with Q = 0: the +-i modes are unobservable, Hamiltonian has eigenvalues +-i.
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, -1, 0;
  B << 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1)); },
                                     "imaginary axis");
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1)); },
                                     "(Q,A) is not detectable: the mode at lambda = ");
}

TEST(LqrErrors, DoubleIntegratorWithoutPositionWeight) {
  // Position unobservable through Q: the double eigenvalue 0 stays on the axis.
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1)); },
                                     "(Q,A) is not detectable");
  expect_invalid_argument_containing([&] { lqr(A, B, diag({0.0, 1.0}), MatrixXd::Identity(1, 1)); },
                                     "(Q,A) is not detectable");
  // A tiny but nonzero position weight is fine.
  EXPECT_NO_THROW(lqr(A, B, diag({1e-10, 1.0}), MatrixXd::Identity(1, 1)));
}

TEST(LqrErrors, RNotPositiveDefinite) {
  MatrixXd A(2, 2), B(2, 2);
  A << 0, 1, 0, 0;
  B << 1, 0, 0, 1;
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  expect_invalid_argument_containing([&] { lqr(A, B, Q, diag({1.0, 0.0})); }, "R is not positive definite");
  expect_invalid_argument_containing([&] { lqr(A, B, Q, diag({1.0, -1.0})); }, "R is not positive definite");
  MatrixXd Rn(2, 2);
  Rn << 1, 0.5, 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, Q, Rn); }, "R is not symmetric");
}

TEST(LqrErrors, QNotPositiveSemidefinite) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const MatrixXd R = MatrixXd::Identity(1, 1);
  expect_invalid_argument_containing([&] { lqr(A, B, diag({1.0, -0.1}), R); }, "Q is not positive semidefinite");
  MatrixXd Qn(2, 2);
  Qn << 1, 0.2, 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, Qn, R); }, "Q is not symmetric");
}

TEST(LqrErrors, WrongDimensions) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  expect_invalid_argument_containing([&] { lqr(MatrixXd::Zero(2, 3), B, Q, R); }, "A must be");
  expect_invalid_argument_containing([&] { lqr(MatrixXd(), MatrixXd(), MatrixXd(), MatrixXd()); }, "A must be");
  expect_invalid_argument_containing([&] { lqr(A, MatrixXd::Zero(3, 1), Q, R); }, "B must be");
  expect_invalid_argument_containing([&] { lqr(A, MatrixXd::Zero(2, 0), Q, MatrixXd()); }, "B must be");
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Identity(3, 3), R); }, "Q must be");
  expect_invalid_argument_containing([&] { lqr(A, B, Q, MatrixXd::Identity(2, 2)); }, "R must be");
}

TEST(LqrErrors, NonFiniteInput) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, std::nan("");
  B << 0, 1;
  expect_invalid_argument_containing([&] { lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)); },
                                     "finite");
}
