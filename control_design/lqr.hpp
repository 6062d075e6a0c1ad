// Continuous-time LQR gain design: solves the continuous algebraic Riccati equation (CARE)
//
//     A^T P + P A - P B R^{-1} B^T P + Q = 0
//
// for its stabilizing solution P (symmetric positive semidefinite, A - B K Hurwitz) and returns
// K = R^{-1} B^T P, so that u = -K x minimizes  integral of x^T Q x + u^T R u.
//
// This is the host-side design tool: it allocates freely (Eigen dynamic matrices). The heap-free
// rule applies to the generated code and controllers, not to this function.
//
// Method (chosen for robustness, Eigen having no Schur reordering):
//   1. Hamiltonian H = [[A, -G], [-Q, -A^T]], G = B R^{-1} B^T (G and Q rescaled by a power of two
//      to balance them, P rescaled back afterwards). Its eigenvalues are checked first:
//      any eigenvalue on/near the imaginary axis means no stabilizing solution exists
//      ((A,B) not stabilizable or (Q,A) has unobservable modes on the imaginary axis).
//   2. Matrix sign function W = sign(H) by the Newton iteration with determinant scaling,
//          Z_{k+1} = (Z_k / c + c Z_k^{-1}) / 2,   c = |det Z_k|^{1/(2n)},
//      (scaling switched off once the iteration is in its quadratic phase). The stable invariant
//      subspace of H is the null space of W + I, so [I; P] spans it iff
//          [W12; W22 + I] P = -[W11 + I; W21]                      (Byers / Roberts)
//      which is solved by least squares. That 2n x n matrix is rank deficient exactly when the
//      stable-subspace basis [X1; X2] has singular X1, i.e. no stabilizing solution exists.
//      The sign iteration needs no eigenvector computations and copes with (near-)repeated and
//      defective eigenvalues, which trouble the eigenvector method.
//   3. P is symmetrized and refined with up to two Newton-Kleinman steps in defect-correction
//      form: with A_k = A - G P and residual Res(P), solve the Lyapunov equation
//          A_k^T E + E A_k = -Res(P),  P <- P + E,
//      keeping a step only if it lowers the residual. The Lyapunov equation is solved by
//      Bartels-Stewart on the complex Schur form of A_k^T (O(n^3); fine far beyond ~40 states).
//   4. Final checks: A - B K Hurwitz, P positive semidefinite, relative residual small.
//
// Errors: std::invalid_argument for bad input (dimensions, non-finite entries, Q not symmetric
// PSD, R not symmetric PD) and for problems without a stabilizing solution; the message says
// which. std::runtime_error only if the numerics fail on an otherwise valid problem.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ttgen::runtime {

struct LqrResult {
  Eigen::MatrixXd K;  // m x n optimal state-feedback gain, u = -K x
  Eigen::MatrixXd P;  // n x n stabilizing CARE solution (symmetric PSD)
};

namespace lqr_detail {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Tolerances (all relative to the scale of the matrix concerned).
constexpr double kSymTol = 1e-10;      // |X - X^T|_max <= kSymTol * |X|_max
// |Re(lambda(H))| <= kAxisTol * ||H||_1 counts as "on the axis". Deliberately tight (a few
// rounding units, so that badly scaled but solvable problems are not rejected); eigenvalues
// that rounding has pushed further off the axis (defective ones move by ~sqrt(eps)) are caught by
// the later checks: singular sign iterate, singular subspace basis, closed loop not Hurwitz.
constexpr double kAxisTol = 100.0 * kEps;
constexpr double kRankTol = 1e-13;     // sigma_min / sigma_max of [W12; W22+I] below: singular
constexpr double kResidualFail = 1e-6; // relative CARE residual above this: numerical failure
constexpr int kSignMaxIter = 100;
constexpr int kNewtonKleinmanSteps = 2;

inline double norm1(const Eigen::MatrixXd& X) {  // induced 1-norm (max column sum)
  return X.size() == 0 ? 0.0 : X.cwiseAbs().colwise().sum().maxCoeff();
}

// (X + X^T) / 2 into a fresh matrix: exactly symmetric. (Never "X = 0.5 * (X + X.transpose())"
// in place: Eigen would read X while overwriting it.)
inline Eigen::MatrixXd symmetrize(const Eigen::MatrixXd& X) {
  Eigen::MatrixXd S = 0.5 * (X + X.transpose());
  return S;
}

inline std::string shape(const Eigen::MatrixXd& X) {
  std::ostringstream s;
  s << X.rows() << "x" << X.cols();
  return s.str();
}

inline bool is_symmetric(const Eigen::MatrixXd& X) {
  const double scale = X.cwiseAbs().maxCoeff();
  return (X - X.transpose()).cwiseAbs().maxCoeff() <= kSymTol * scale;
}

// G = B R^{-1} B^T (symmetric), given the Cholesky factor of R.
inline Eigen::MatrixXd gain_matrix(const Eigen::MatrixXd& B, const Eigen::LLT<Eigen::MatrixXd>& Rllt) {
  return symmetrize(B * Rllt.solve(B.transpose()));
}

// Riccati residual A^T P + P A - P G P + Q.
inline Eigen::MatrixXd care_residual_matrix(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& P) {
  Eigen::MatrixXd AtP = A.transpose() * P;
  return symmetrize(AtP + AtP.transpose() - P * G * P + Q);
}

// Relative residual ||Res||_F / (||Q||_F + 2 ||A^T P||_F + ||P G P||_F); absolute if that is 0.
inline double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                     const Eigen::MatrixXd& Q, const Eigen::MatrixXd& P) {
  const double res = care_residual_matrix(A, G, Q, P).norm();
  const double denom = Q.norm() + 2.0 * (A.transpose() * P).norm() + (P * G * P).norm();
  return denom > 0.0 ? res / denom : res;
}

// Same, from B and R (convenience for callers and tests).
inline double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                     const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                     const Eigen::MatrixXd& P) {
  Eigen::LLT<Eigen::MatrixXd> Rllt(symmetrize(R));
  return care_relative_residual(A, gain_matrix(B, Rllt), symmetrize(Q), P);
}

// Solves F^T X + X F = C for X (C symmetric) by Bartels-Stewart on the complex Schur form.
// Requires lambda_i(F) + conj(lambda_j(F)) != 0 for all i, j (true for Hurwitz F).
// With S = F^T = U T U^H (T upper triangular) the equation is S X + X S^H = C, i.e.
// T Y + Y T^H = D with Y = U^H X U, D = U^H C U, solved column by column from the last:
//     (T + conj(T_jj) I) y_j = d_j - sum_{k>j} conj(T_jk) y_k.
inline Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& F, const Eigen::MatrixXd& C) {
  using Cplx = std::complex<double>;
  const Eigen::Index n = F.rows();
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(F.transpose().cast<Cplx>());
  if (schur.info() != Eigen::Success) throw std::runtime_error("lqr: complex Schur decomposition failed");
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd D = U.adjoint() * C.cast<Cplx>() * U;
  Eigen::MatrixXcd Y(n, n);
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    Eigen::VectorXcd rhs = D.col(j);
    for (Eigen::Index k = j + 1; k < n; ++k) rhs -= std::conj(T(j, k)) * Y.col(k);
    Eigen::MatrixXcd Tj = T;
    Tj.diagonal().array() += std::conj(T(j, j));
    for (Eigen::Index i = 0; i < n; ++i) {
      if (std::abs(Tj(i, i)) == 0.0)
        throw std::runtime_error("lqr: singular Lyapunov equation (closed loop not Hurwitz)");
    }
    Y.col(j) = Tj.triangularView<Eigen::Upper>().solve(rhs);
  }
  return symmetrize((U * Y * U.adjoint()).real());
}

// Names the likely cause once the Hamiltonian test has failed, by the PBH rank tests:
// (A,B) stabilizable iff rank [A - lambda I, B] = n for every eigenvalue with Re(lambda) >= 0;
// a stabilizing solution further needs rank [A - lambda I; Q] = n for eigenvalues on the axis.
// Diagnostic only (the decision was already made on the Hamiltonian); returns the clause that
// follows "lqr: " in the error message.
inline std::string diagnose_no_solution(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                        const Eigen::MatrixXd& Q) {
  using Cplx = std::complex<double>;
  const Eigen::Index n = A.rows(), m = B.cols();
  const double tiny = std::numeric_limits<double>::min();
  const double scale_a = std::max(norm1(A), tiny);
  const double scale_c = std::max(scale_a, norm1(B));  // for [A - lambda I, B]
  const double scale_o = std::max(scale_a, norm1(Q));  // for [A - lambda I; Q]
  const double axis = 1e-6 * scale_a;  // generous: defective eigenvalues are computed to ~sqrt(eps)
  const double rank_tol = 1e-6;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) return "(A,B) is not stabilizable or (Q,A) is not detectable";
  const Eigen::VectorXcd lam = es.eigenvalues();
  const Eigen::MatrixXcd Ac = A.cast<Cplx>(), Bc = B.cast<Cplx>(), Qc = Q.cast<Cplx>();
  const Eigen::MatrixXcd In = Eigen::MatrixXcd::Identity(n, n);
  auto fmt = [](Cplx l) {
    std::ostringstream s;
    s << l.real();
    if (l.imag() != 0.0) s << (l.imag() > 0 ? "+" : "-") << std::abs(l.imag()) << "i";
    return s.str();
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    if (lam(i).real() < -axis) continue;
    Eigen::MatrixXcd M(n, n + m);
    M << Ac - lam(i) * In, Bc;
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues();
    if (sv(n - 1) <= rank_tol * scale_c)
      return "(A,B) is not stabilizable: the mode at lambda = " + fmt(lam(i)) +
             " is not strictly stable and is uncontrollable from B";
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::abs(lam(i).real()) > axis) continue;
    Eigen::MatrixXcd M(2 * n, n);
    M << Ac - lam(i) * In, Qc;
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues();
    if (sv(n - 1) <= rank_tol * scale_o)
      return "(Q,A) is not detectable: the mode at lambda = " + fmt(lam(i)) +
             " lies on the imaginary axis and is unobservable through Q";
  }
  return "(A,B) is not stabilizable or (Q,A) is not detectable";
}

// Matrix sign function by scaled Newton iteration. Throws if an iterate becomes (numerically)
// singular or the iteration does not converge: both mean eigenvalues on/near the imaginary axis.
// `cause` is computed only on failure and prefixes the message.
template <typename Cause>
inline Eigen::MatrixXd matrix_sign(const Eigen::MatrixXd& H, Cause&& cause) {
  const Eigen::Index N = H.rows();
  auto axis_msg = [&] {
    return "lqr: " + cause() + " (the Hamiltonian matrix has eigenvalues on/near the imaginary axis";
  };
  Eigen::MatrixXd Z = H;
  bool scale = true;
  int extra = -1;  // iterations left once converged to the quadratic phase
  for (int it = 0; it < kSignMaxIter; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    const Eigen::MatrixXd& LU = lu.matrixLU();
    double logdet = 0.0;
    for (Eigen::Index i = 0; i < N; ++i) {
      const double d = std::abs(LU(i, i));
      if (!(d > 0.0) || !std::isfinite(d)) throw std::invalid_argument(axis_msg() + ": singular sign-iterate)");
      logdet += std::log(d);
    }
    if (lu.rcond() < 10.0 * kEps) throw std::invalid_argument(axis_msg() + ": near-singular sign-iterate)");
    const Eigen::MatrixXd Zinv = lu.inverse();
    const double c = scale ? std::exp(logdet / static_cast<double>(N)) : 1.0;
    Eigen::MatrixXd Znew = 0.5 * (Z / c + c * Zinv);
    if (!Znew.allFinite()) throw std::invalid_argument(axis_msg() + ": sign iteration diverged)");
    const double rel = norm1(Znew - Z) / norm1(Znew);
    Z.swap(Znew);
    if (rel < 1e-2) scale = false;  // quadratic phase: scaling would only slow it down
    if (extra >= 0) {
      if (extra-- == 0) return Z;
    } else if (rel <= 1e3 * kEps * static_cast<double>(N)) {
      return Z;
    } else if (rel < 1e-9) {
      extra = 1;  // one more step reaches rounding level (quadratic convergence)
    }
  }
  throw std::invalid_argument(axis_msg() + ": sign iteration did not converge)");
}

}  // namespace lqr_detail

inline LqrResult lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R) {
  using namespace lqr_detail;
  // ---- Input validation ------------------------------------------------------------------
  const Eigen::Index n = A.rows();
  const Eigen::Index m = B.cols();
  if (n == 0 || A.cols() != n)
    throw std::invalid_argument("lqr: A must be a non-empty square matrix, got " + shape(A));
  if (B.rows() != n || m == 0)
    throw std::invalid_argument("lqr: B must be " + std::to_string(n) + "xm with m >= 1 (A is " + shape(A) +
                                "), got " + shape(B));
  if (Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument("lqr: Q must be " + std::to_string(n) + "x" + std::to_string(n) + ", got " +
                                shape(Q));
  if (R.rows() != m || R.cols() != m)
    throw std::invalid_argument("lqr: R must be " + std::to_string(m) + "x" + std::to_string(m) +
                                " (B has " + std::to_string(m) + " columns), got " + shape(R));
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite())
    throw std::invalid_argument("lqr: A, B, Q and R must have finite entries (NaN or Inf found)");

  if (!is_symmetric(Q)) throw std::invalid_argument("lqr: Q is not symmetric");
  const Eigen::MatrixXd Qs = symmetrize(Q);
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Qs, Eigen::EigenvaluesOnly);
    const double lo = es.eigenvalues().minCoeff();
    const double hi = es.eigenvalues().cwiseAbs().maxCoeff();
    if (lo < -100.0 * static_cast<double>(n) * kEps * hi) {
      std::ostringstream s;
      s << "lqr: Q is not positive semidefinite (smallest eigenvalue " << lo << ")";
      throw std::invalid_argument(s.str());
    }
  }
  if (!is_symmetric(R)) throw std::invalid_argument("lqr: R is not symmetric");
  const Eigen::MatrixXd Rs = symmetrize(R);
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Rs, Eigen::EigenvaluesOnly);
    const double lo = es.eigenvalues().minCoeff();
    const double hi = es.eigenvalues().cwiseAbs().maxCoeff();
    if (!(lo > 100.0 * static_cast<double>(m) * kEps * hi)) {
      std::ostringstream s;
      s << "lqr: R is not positive definite (smallest eigenvalue " << lo << ")";
      throw std::invalid_argument(s.str());
    }
  }
  const Eigen::LLT<Eigen::MatrixXd> Rllt(Rs);
  if (Rllt.info() != Eigen::Success) throw std::invalid_argument("lqr: R is not positive definite (Cholesky failed)");
  const Eigen::MatrixXd G = gain_matrix(B, Rllt);

  // ---- Hamiltonian and its spectrum ------------------------------------------------------
  // Balance the off-diagonal blocks: with P = sigma * Pt the CARE becomes one in Pt with
  // G -> sigma G, Q -> Q / sigma. sigma = sqrt(||Q|| / ||G||), rounded to a power of two so the
  // scaling is exact; this keeps H (and the sign iterates) from being needlessly ill-conditioned
  // when Q and B R^-1 B^T differ by orders of magnitude.
  auto cause = [&] { return diagnose_no_solution(A, B, Qs); };
  double sigma = 1.0;
  {
    const double q = norm1(Qs), g = norm1(G);
    if (q > 0.0 && g > 0.0)
      sigma = std::exp2(std::clamp(std::round(0.5 * (std::log2(q) - std::log2(g))), -500.0, 500.0));
  }
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -sigma * G, -Qs / sigma, -A.transpose();
  {
    Eigen::EigenSolver<Eigen::MatrixXd> es(H, false);
    if (es.info() != Eigen::Success) throw std::runtime_error("lqr: eigenvalues of the Hamiltonian did not converge");
    const Eigen::VectorXd re = es.eigenvalues().real();
    const double min_abs_re = re.cwiseAbs().minCoeff();
    const Eigen::Index n_stable = (re.array() < 0.0).count();
    if (min_abs_re <= kAxisTol * norm1(H) || n_stable != n) {
      std::ostringstream s;
      s << "lqr: " << cause() << " (the Hamiltonian matrix has eigenvalues on/near the imaginary axis: "
           "min |Re(lambda)| = "
        << min_abs_re << ", ||H||_1 = " << norm1(H) << ")";
      throw std::invalid_argument(s.str());
    }
  }

  // ---- Stable invariant subspace from sign(H), P by least squares ------------------------
  const Eigen::MatrixXd W = matrix_sign(H, cause);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd M(2 * n, n), rhs(2 * n, n);
  M << W.topRightCorner(n, n), W.bottomRightCorner(n, n) + I;
  rhs << -(W.topLeftCorner(n, n) + I), -W.bottomLeftCorner(n, n);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv(n - 1) > kRankTol * sv(0))) {
    std::ostringstream s;
    s << "lqr: " << cause() << " (the basis of the stable invariant subspace of the Hamiltonian is "
         "singular: sigma_min/sigma_max = "
      << sv(n - 1) / sv(0) << ")";
    throw std::invalid_argument(s.str());
  }
  Eigen::MatrixXd P = symmetrize(sigma * svd.solve(rhs));

  auto closed_loop_max_re = [&](const Eigen::MatrixXd& Pc) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(A - G * Pc, false);
    return es.eigenvalues().real().maxCoeff();
  };
  if (!P.allFinite() || !(closed_loop_max_re(P) < 0.0))
    throw std::invalid_argument("lqr: " + cause() +
                                " (the computed Riccati solution does not stabilize A - B K)");

  // ---- Newton-Kleinman refinement (defect correction) ------------------------------------
  double res = care_relative_residual(A, G, Qs, P);
  for (int step = 0; step < kNewtonKleinmanSteps && res > 0.0; ++step) {
    Eigen::MatrixXd Pn;
    try {
      Pn = symmetrize(P + solve_lyapunov(A - G * P, -care_residual_matrix(A, G, Qs, P)));
    } catch (const std::runtime_error&) {
      break;
    }
    if (!Pn.allFinite()) break;
    const double rn = care_relative_residual(A, G, Qs, Pn);
    if (!(rn < res) || !(closed_loop_max_re(Pn) < 0.0)) break;
    P.swap(Pn);
    res = rn;
  }

  // ---- Final checks ----------------------------------------------------------------------
  if (!(res <= kResidualFail)) {
    std::ostringstream s;
    s << "lqr: numerical failure, relative Riccati residual " << res << " (problem too ill-conditioned)";
    throw std::runtime_error(s.str());
  }
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P, Eigen::EigenvaluesOnly);
    const double lo = es.eigenvalues().minCoeff();
    const double hi = es.eigenvalues().cwiseAbs().maxCoeff();
    if (lo < -std::sqrt(kEps) * hi) {
      std::ostringstream s;
      s << "lqr: numerical failure, Riccati solution is not positive semidefinite (smallest eigenvalue " << lo
        << ")";
      throw std::runtime_error(s.str());
    }
  }
  LqrResult out;
  out.P = P;
  out.K = Rllt.solve(B.transpose() * P);
  return out;
}

}  // namespace ttgen::runtime
