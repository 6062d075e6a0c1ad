// Transcription of the PRINTED equations of motion of the twist-tilt quadrotor from
// T. A. McCown, "Multibody Dynamics, Control-Oriented Model, and 6-DOF Motion Control of a
// Thrust-Vectored Quadrotor", M.S. thesis, UCLA 2021 (plain-text copy: ../shared/spec/thesis.txt from the project root).
//
//   Chapter 4 (base on a spherical joint, 15 DOF), Eq. (4.224):
//       M(q) qdd + C(q,qd) qd + f(q,qd) + d(q,qd) + g(q) = tau
//     M   Eqs. (4.225)-(4.255)      C   Eqs. (4.256)-(4.276)
//     f   Eqs. (4.277)-(4.281)      d   Eqs. (4.282)-(4.286)      g   Eqs. (4.287)-(4.291)
//     q = [psi, theta, phi, alpha1, beta1, gamma1, ..., alpha4, beta4, gamma4]      (4.1)
//   Chapter 5 (free base, 18 DOF): translational rows Eq. (5.16) with m from (5.17) and the thrust
//     resultant (5.14)-(5.15); q = [x, y, z, psi, theta, phi, alpha1, ..., gamma4].
//
// Everything sits on the LEFT-hand side as in (4.224): f = -(thrust torque . axis),
// d = -(drag torque . axis) with the thesis's drag  tau_i = (-1)^i c_t gd_i^2 p3^i  (2.15),
// C qd = +sum_i sigma_Pi . axis (gyroscopic torques of the propellers, (3.49) moved left).
//
// spherical()/full()  : exactly what is printed (layout garbling resolved as documented in
//                       thesis_ch4_equations_notes.md; no mathematical "fixes").
// spherical_corrected()/full_corrected() : the same with the suspected misprints repaired
//                       (see the notes file for the list and the reasoning).
//
// Header-only; depends on Eigen and <cmath> only.
#pragma once

#include <Eigen/Dense>

#include <cmath>

namespace thesis_ch4 {

// Thesis symbols. I_S^{xz} (thesis) == I_S_x here (the thesis sets I_S^z := I_S^x, Eq. 3.30/4.33).
struct Params {
  double g0, c_p, c_t, l_A, l_S, l_P, m_B, m_A, m_S, m_P;
  double I_B_x, I_B_y, I_B_z, I_A_x, I_A_y, I_A_z, I_S_x, I_S_y, I_S_z, I_P_x, I_P_y, I_P_z;
};

struct Equations {
  Eigen::MatrixXd M, C;
  Eigen::VectorXd f, d, g;
};

// ------------------------------------------------------------------------------------------------
// Kinematic helpers exactly as the thesis defines them (not needed by the closed-form printed
// entries below, provided so that the transcription can be read against the text).
// ------------------------------------------------------------------------------------------------

// R_i of Eq. (2.6): elemental rotation of B about b3 by (i-1) pi/2, i = 1..4 (exact integers).
inline Eigen::Matrix3d R_i(int i) {
  static const double cs[4] = {1, 0, -1, 0}, sn[4] = {0, 1, 0, -1};
  Eigen::Matrix3d R;
  R << cs[i - 1], -sn[i - 1], 0, sn[i - 1], cs[i - 1], 0, 0, 0, 1;
  return R;
}

// Components of omega^{BN} in the B frame, Eq. (4.8), for q = [psi, theta, phi, ...].
inline Eigen::Vector3d omega_BN_in_B(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const double st = std::sin(q(1)), ct = std::cos(q(1)), sp = std::sin(q(2)), cp = std::cos(q(2));
  const double dpsi = qd(0), dth = qd(1), dphi = qd(2);
  return Eigen::Vector3d(-dpsi * st + dphi, dpsi * ct * sp + dth * cp, dpsi * ct * cp - dth * sp);
}

// Effective roll/pitch/yaw rates [Phi_i, Theta_i, Psi] of Eq. (4.14) (= R_i^T omega^{BN}).
// Arm 1: (4.64)-(4.66); arm 3: (4.92)-(4.94); arm 2: (4.142)-(4.144); arm 4: (4.172)-(4.174).
inline Eigen::Vector3d effective_rates(int i, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return R_i(i).transpose() * omega_BN_in_B(q, qd);
}

// R_NB of Eq. (2.5) (Z-Y-X yaw-pitch-roll).
inline Eigen::Matrix3d R_NB(double psi, double theta, double phi) {
  const double cps = std::cos(psi), sps = std::sin(psi), ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(phi), sp = std::sin(phi);
  Eigen::Matrix3d R;
  R << cps * ct, cps * st * sp - sps * cp, cps * st * cp + sps * sp,  //
      sps * ct, sps * st * sp + cps * cp, sps * st * cp - cps * sp,   //
      -st, ct * sp, ct * cp;
  return R;
}

namespace detail {

// corrected == false: as printed.  corrected == true: suspected misprints repaired (see notes).
inline Equations spherical_impl(const Params& p, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                bool corrected) {
  eigen_assert(q.size() == 15 && qd.size() == 15);
  using std::cos;
  using std::sin;

  // Index helpers: base coordinates 0..2, arm i (1..4) at 3i (alpha), 3i+1 (beta), 3i+2 (gamma).
  auto ia = [](int i) { return 3 * i; };
  auto ib = [](int i) { return 3 * i + 1; };
  enum { PSI = 0, TH = 1, PH = 2 };

  const double th = q(1), ph = q(2);
  const double s_t = sin(th), c_t = cos(th), s_p = sin(ph), c_p = cos(ph);
  double s_a[5], c_a[5], s_b[5], c_b[5], gd[5];
  for (int i = 1; i <= 4; ++i) {
    s_a[i] = sin(q(ia(i)));
    c_a[i] = cos(q(ia(i)));
    s_b[i] = sin(q(ib(i)));
    c_b[i] = cos(q(ib(i)));
    gd[i] = qd(3 * i + 2);  // \dot\gamma_i
  }
  // Roll-axis arms use combined angles: s_{phi+alpha1}, c_{phi+alpha1}, s_{phi-alpha3}, ...
  const double s_pa1 = sin(ph + q(ia(1))), c_pa1 = cos(ph + q(ia(1)));
  const double s_pa3 = sin(ph - q(ia(3))), c_pa3 = cos(ph - q(ia(3)));
  const double s_2pa1 = sin(2 * ph + 2 * q(ia(1)));
  const double s_2pa3 = sin(2 * ph - 2 * q(ia(3)));
  const double s_2p = sin(2 * ph);

  // Parameters with thesis names.
  const double IBx = p.I_B_x, IBy = p.I_B_y, IBz = p.I_B_z;
  const double IAx = p.I_A_x, IAy = p.I_A_y, IAz = p.I_A_z;
  const double ISx = p.I_S_x, ISy = p.I_S_y;
  // The printed M (4.227)-(4.232) writes I_S^z; the thesis's own derivation uses I_S^{xz} = I_S^x
  // there (4.79)-(4.83), (4.107)-(4.111), (4.158)-(4.162), (4.188)-(4.192).
  const double ISz = corrected ? p.I_S_x : p.I_S_z;
  const double IPz = p.I_P_z;
  const double mlsum = 2 * p.m_A * p.l_A * p.l_A + 2 * p.m_S * p.l_S * p.l_S;
  const double IAS_x = IAx + ISx, IAS_y = IAy + ISy, IAS_z = IAz + ISz;

  Equations E;
  E.M = Eigen::MatrixXd::Zero(15, 15);
  E.C = Eigen::MatrixXd::Zero(15, 15);
  E.f = Eigen::VectorXd::Zero(15);
  E.d = Eigen::VectorXd::Zero(15);
  E.g = Eigen::VectorXd::Zero(15);
  Eigen::MatrixXd& M = E.M;
  Eigen::MatrixXd& C = E.C;

  // Recurring pitch-axis-arm combinations.
  const double A2 = s_t * c_a[2] + c_t * c_p * s_a[2];  // (s_th c_a2 + c_th c_ph s_a2)
  const double B2 = s_t * s_a[2] - c_t * c_p * c_a[2];  // (s_th s_a2 - c_th c_ph c_a2)
  const double A4 = s_t * c_a[4] - c_t * c_p * s_a[4];  // (s_th c_a4 - c_th c_ph s_a4)
  const double B4 = s_t * s_a[4] + c_t * c_p * c_a[4];  // (s_th s_a4 + c_th c_ph c_a4)

  // ============================ Inertia matrix, (4.225)-(4.255) ============================
  // M_BB, (4.226)
  const double M_psipsi =                                                           // (4.227)
      IBx * s_t * s_t + (IBy * s_p * s_p + IBz * c_p * c_p) * c_t * c_t +
      mlsum * (1 + c_t * c_t * c_p * c_p) + (2 * IAx + 2 * ISx) * (s_t * s_t + c_t * c_t * s_p * s_p) +
      IAS_y * c_t * c_t * s_pa1 * s_pa1 + IAS_z * c_t * c_t * c_pa1 * c_pa1 +  //
      IAS_y * A2 * A2 + IAS_z * B2 * B2 +                                       //
      IAS_y * c_t * c_t * s_pa3 * s_pa3 + IAS_z * c_t * c_t * c_pa3 * c_pa3 +  //
      IAS_y * A4 * A4 + IAS_z * B4 * B4;
  const double M_psith =                                                            // (4.228)
      0.5 * (IBy - IBz) * c_t * s_2p - mlsum * c_t * s_p * c_p + (2 * IAx + 2 * ISx) * c_t * s_p * c_p +
      0.5 * (IAy - IAz) * (s_2pa1 + s_2pa3) * c_t + 0.5 * (ISy - ISz) * (s_2pa1 + s_2pa3) * c_t -
      IAS_y * A2 * s_p * s_a[2] + IAS_z * B2 * s_p * c_a[2] +  //
      IAS_y * A4 * s_p * s_a[4] - IAS_z * B4 * s_p * c_a[4];
  const double M_psiph =                                                            // (4.229)
      -(IBx + 2 * IAx + 2 * ISx) * s_t - mlsum * s_t -  //
      IAS_y * A2 * c_a[2] - IAS_z * B2 * s_a[2] -       //
      IAS_y * A4 * c_a[4] - IAS_z * B4 * s_a[4];
  const double M_thth =                                                             // (4.230)
      (IBy * c_p * c_p + IBz * s_p * s_p) + mlsum * (1 + s_p * s_p) + (2 * IAx + 2 * ISx) * c_p * c_p +
      IAS_y * c_pa1 * c_pa1 + IAS_z * s_pa1 * s_pa1 +                        //
      IAS_y * s_p * s_p * s_a[2] * s_a[2] + IAS_z * s_p * s_p * c_a[2] * c_a[2] +  //
      IAS_y * c_pa3 * c_pa3 + IAS_z * s_pa3 * s_pa3 +                        //
      IAS_y * s_p * s_p * s_a[4] * s_a[4] + IAS_z * s_p * s_p * c_a[4] * c_a[4];
  const double M_thph = (IAS_y - IAS_z) * (s_a[2] * c_a[2] - s_a[4] * c_a[4]) * s_p;  // (4.231)
  const double M_phph = (IBx + 2 * IAx + 2 * ISx) + 2 * p.m_A * p.l_A * p.l_A +        // (4.232)
                        2 * p.m_S * p.l_S * p.l_S + IAS_y * (c_a[2] * c_a[2] + c_a[4] * c_a[4]) +
                        IAS_z * (s_a[2] * s_a[2] + s_a[4] * s_a[4]);
  M(PSI, PSI) = M_psipsi;
  M(PSI, TH) = M(TH, PSI) = M_psith;
  M(PSI, PH) = M(PH, PSI) = M_psiph;
  M(TH, TH) = M_thth;
  M(TH, PH) = M(PH, TH) = M_thph;
  M(PH, PH) = M_phph;

  // Off-diagonal blocks M_{B A^i} (rows psi,theta,phi; cols alpha_i,beta_i,gamma_i) and their
  // printed transposes M_{A^i B}. Each printed pair "M_xy = M_yx" is entered in both places.
  auto setM = [&](int r, int c, double v) { M(r, c) = v; M(c, r) = v; };
  // Arm 1, (4.233)-(4.237)
  setM(PSI, ia(1), -IAS_x * s_t);             // (4.234)
  setM(PSI, ib(1), ISy * c_t * s_pa1);        // (4.235)
  setM(TH, ib(1), ISy * c_pa1);               // (4.236)
  setM(PH, ia(1), IAS_x);                     // (4.237)
  // Arm 2, (4.238)-(4.243)
  setM(PSI, ia(2), IAS_x * c_t * s_p);        // (4.239)
  setM(PSI, ib(2), ISy * A2);                 // (4.240)
  setM(TH, ia(2), IAS_x * c_p);               // (4.241)
  setM(TH, ib(2), -ISy * s_p * s_a[2]);       // (4.242)
  setM(PH, ib(2), -ISy * c_a[2]);             // (4.243)
  // Arm 3, (4.244)-(4.248)
  setM(PSI, ia(3), IAS_x * s_t);              // (4.245)
  setM(PSI, ib(3), -ISy * c_t * s_pa3);       // (4.246)
  setM(TH, ib(3), -ISy * c_pa3);              // (4.247)
  setM(PH, ia(3), -IAS_x);                    // (4.248)
  // Arm 4, (4.249)-(4.254)
  setM(PSI, ia(4), -IAS_x * c_t * s_p);       // (4.250)
  setM(PSI, ib(4), -ISy * A4);                // (4.251)
  setM(TH, ia(4), -IAS_x * c_p);              // (4.252)
  setM(TH, ib(4), -ISy * s_p * s_a[4]);       // (4.253)
  setM(PH, ib(4), ISy * c_a[4]);              // (4.254)
  // Diagonal arm blocks, (4.255)
  for (int i = 1; i <= 4; ++i) {
    M(ia(i), ia(i)) = IAx + ISx;
    M(ib(i), ib(i)) = ISy;
    M(3 * i + 2, 3 * i + 2) = IPz;
  }

  // ============================ Coupling matrix, (4.256)-(4.276) ============================
  // C_BB = sum_i C_BB^i, (4.257); each is I_P^z gd_i times a skew matrix.
  auto addBB = [&](double k, double c_psith, double c_psiph, double c_thph) {
    C(PSI, TH) += k * c_psith;  C(TH, PSI) -= k * c_psith;
    C(PSI, PH) += k * c_psiph;  C(PH, PSI) -= k * c_psiph;
    C(TH, PH) += k * c_thph;    C(PH, TH) -= k * c_thph;
  };
  // (4.258)
  addBB(IPz * gd[1], -c_t * s_b[1] - s_t * c_b[1] * c_pa1, -c_t * c_b[1] * s_pa1, -c_b[1] * c_pa1);
  // (4.259)-(4.262)
  addBB(IPz * gd[2], -s_t * s_p * s_b[2] - c_t * s_a[2] * c_b[2] - s_t * c_p * c_a[2] * c_b[2],
        c_t * (c_p * s_b[2] - s_p * c_a[2] * c_b[2]), -s_p * s_b[2] - c_p * c_a[2] * c_b[2]);
  // (4.263)
  addBB(IPz * gd[3], c_t * s_b[3] - s_t * c_b[3] * c_pa3, -c_t * c_b[3] * s_pa3, -c_b[3] * c_pa3);
  // (4.264)-(4.267)
  addBB(IPz * gd[4], s_t * s_p * s_b[4] + c_t * s_a[4] * c_b[4] - s_t * c_p * c_a[4] * c_b[4],
        -c_t * (c_p * s_b[4] + s_p * c_a[4] * c_b[4]), s_p * s_b[4] - c_p * c_a[4] * c_b[4]);

  // C_{B A^i}: 3x2 (alpha, beta columns; the gamma column is printed as zeros).
  // C_{A^i B}: 2x3 (alpha, beta rows; the gamma row is printed as zeros).
  auto setBA = [&](int i, double k, const double (&cba)[3][2], const double (&cab)[2][3]) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 2; ++c) C(r, 3 * i + c) = k * cba[r][c];
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) C(3 * i + r, c) = k * cab[r][c];
  };
  {  // Arm 1: (4.268), (4.269)
    const double cba[3][2] = {{-c_t * c_b[1] * s_pa1, -s_t * c_b[1] - c_t * s_b[1] * c_pa1},
                              {-c_b[1] * c_pa1, s_b[1] * s_pa1},
                              {0, c_b[1]}};
    const double cab[2][3] = {{c_t * c_b[1] * s_pa1, c_b[1] * c_pa1, 0},
                              {s_t * c_b[1] + c_t * s_b[1] * c_pa1, -s_b[1] * s_pa1, -c_b[1]}};
    setBA(1, IPz * gd[1], cba, cab);
  }
  {  // Arm 2: (4.270), (4.271)
    const double cba[3][2] = {
        {-c_b[2] * A2, c_t * s_p * c_b[2] + s_t * s_a[2] * s_b[2] - c_t * c_p * c_a[2] * s_b[2]},
        {s_p * s_a[2] * c_b[2], c_p * c_b[2] + s_p * c_a[2] * s_b[2]},
        {c_a[2] * c_b[2], -s_a[2] * s_b[2]}};
    const double cab[2][3] = {
        {c_b[2] * A2, -s_p * s_a[2] * c_b[2], -c_a[2] * c_b[2]},
        {-c_t * s_p * c_b[2] - s_t * s_a[2] * s_b[2] + c_t * c_p * c_a[2] * s_b[2],
         -c_p * c_b[2] - s_p * c_a[2] * s_b[2], s_a[2] * s_b[2]}};
    setBA(2, IPz * gd[2], cba, cab);
  }
  {  // Arm 3: (4.272), (4.273)
    const double cba[3][2] = {{c_t * c_b[3] * s_pa3, s_t * c_b[3] - c_t * s_b[3] * c_pa3},
                              {c_b[3] * c_pa3, s_b[3] * s_pa3},
                              {0, -c_b[3]}};
    const double cab[2][3] = {{-c_t * c_b[3] * s_pa3, -c_b[3] * c_pa3, 0},
                              {-s_t * c_b[3] + c_t * s_b[3] * c_pa3, -s_b[3] * s_pa3, c_b[3]}};
    setBA(3, IPz * gd[3], cba, cab);
  }
  {  // Arm 4: (4.274), (4.275)
    const double cba[3][2] = {
        {c_b[4] * A4, -s_t * s_a[4] * s_b[4] - c_t * s_p * c_b[4] - c_t * c_p * c_a[4] * s_b[4]},
        {s_p * s_a[4] * c_b[4], -c_p * c_b[4] + s_p * c_a[4] * s_b[4]},
        {-c_a[4] * c_b[4], s_a[4] * s_b[4]}};
    const double cab[2][3] = {
        {-c_b[4] * A4, -s_p * s_a[4] * c_b[4], c_a[4] * c_b[4]},
        {s_t * s_a[4] * s_b[4] + c_t * s_p * c_b[4] + c_t * c_p * c_a[4] * s_b[4],
         c_p * c_b[4] - s_p * c_a[4] * s_b[4], -s_a[4] * s_b[4]}};
    setBA(4, IPz * gd[4], cba, cab);
  }
  // Diagonal arm blocks, (4.276)
  for (int i = 1; i <= 4; ++i) {
    C(ia(i), ib(i)) = IPz * gd[i] * c_b[i];
    C(ib(i), ia(i)) = -IPz * gd[i] * c_b[i];
  }

  // ============================ Thrust-induced torques, (4.277)-(4.281) ======================
  // Only the base rows are nonzero.
  const double kf1 = p.c_p * p.l_S * gd[1] * gd[1], kf2 = p.c_p * p.l_S * gd[2] * gd[2];
  const double kf3 = p.c_p * p.l_S * gd[3] * gd[3], kf4 = p.c_p * p.l_S * gd[4] * gd[4];
  Eigen::Vector3d f1(c_t * c_b[1] * s_pa1, c_b[1] * c_pa1, 0);                            // (4.278)
  Eigen::Vector3d f2(c_b[2] * A2, -s_p * s_a[2] * c_b[2], -c_a[2] * c_b[2]);              // (4.279)
  Eigen::Vector3d f3(-c_t * c_b[3] * s_pa3, -c_b[3] * c_pa3, 0);                          // (4.280)
  Eigen::Vector3d f4(-c_b[4] * A4, -s_p * s_a[4] * c_b[4], c_a[4] * c_b[4]);              // (4.281)
  E.f.head<3>() = kf1 * f1 + kf2 * f2 + kf3 * f3 + kf4 * f4;                            // (4.277)

  // ============================ Drag-induced torques, (4.282)-(4.286) =======================
  const double kd1 = p.c_t * gd[1] * gd[1], kd2 = p.c_t * gd[2] * gd[2];
  const double kd3 = p.c_t * gd[3] * gd[3], kd4 = p.c_t * gd[4] * gd[4];
  {  // d_1, (4.283). Printed theta row: +c_b1 s_{phi+alpha1}; corrected: -c_b1 s_{phi+alpha1}.
    const double th_row = (corrected ? -1.0 : 1.0) * c_b[1] * s_pa1;
    E.d(PSI) += kd1 * (-s_t * s_b[1] + c_t * c_b[1] * c_pa1);
    E.d(TH) += kd1 * th_row;
    E.d(PH) += kd1 * s_b[1];
    E.d(ia(1)) += kd1 * s_b[1];
    E.d(3 * 1 + 2) += kd1 * 1.0;
  }
  {  // d_2, (4.284)
    E.d(PSI) += kd2 * (s_t * s_a[2] * c_b[2] - c_t * s_p * s_b[2] - c_t * c_p * c_a[2] * c_b[2]);
    E.d(TH) += kd2 * (-c_p * s_b[2] + s_p * c_a[2] * c_b[2]);
    E.d(PH) += kd2 * (-s_a[2] * c_b[2]);
    E.d(ia(2)) += kd2 * (-s_b[2]);
    E.d(3 * 2 + 2) += kd2 * (-1.0);
  }
  {  // d_3, (4.285)
    E.d(PSI) += kd3 * (s_t * s_b[3] + c_t * c_b[3] * c_pa3);
    E.d(TH) += kd3 * (-c_b[3] * s_pa3);
    E.d(PH) += kd3 * (-s_b[3]);
    E.d(ia(3)) += kd3 * s_b[3];
    E.d(3 * 3 + 2) += kd3 * 1.0;
  }
  {  // d_4, (4.286)
    E.d(PSI) += kd4 * (-s_t * s_a[4] * c_b[4] + c_t * s_p * s_b[4] - c_t * c_p * c_a[4] * c_b[4]);
    E.d(TH) += kd4 * (c_p * s_b[4] + s_p * c_a[4] * c_b[4]);
    E.d(PH) += kd4 * (s_a[4] * c_b[4]);
    E.d(ia(4)) += kd4 * (-s_b[4]);
    E.d(3 * 4 + 2) += kd4 * (-1.0);
  }

  // ============================ Gravitational torques, (4.287)-(4.291) ======================
  const double kg = p.m_P * p.g0, lP = p.l_P;
  // g_1, (4.288)
  E.g(TH) += kg * (-lP * (c_t * s_b[1] + s_t * c_b[1] * c_pa1));
  E.g(PH) += kg * (-lP * c_t * c_b[1] * s_pa1);
  E.g(ia(1)) += kg * (-lP * c_t * c_b[1] * s_pa1);
  E.g(ib(1)) += kg * (-lP * (s_t * c_b[1] + c_t * s_b[1] * c_pa1));
  // g_2, (4.289)
  E.g(TH) += kg * (-lP * (s_t * s_p * s_b[2] + c_t * s_a[2] * c_b[2] + s_t * c_p * c_a[2] * c_b[2]));
  E.g(PH) += kg * (lP * (c_t * c_p * s_b[2] - c_t * s_p * c_a[2] * c_b[2]));
  E.g(ia(2)) += kg * (-lP * (s_t * c_a[2] * c_b[2] + c_t * c_p * s_a[2] * c_b[2]));
  E.g(ib(2)) += kg * (lP * (c_t * s_p * c_b[2] + s_t * s_a[2] * s_b[2] - c_t * c_p * c_a[2] * s_b[2]));
  // g_3, (4.290)  (printed "m_P g_0 = m_P [...]"; read as m_P g_0 [...])
  E.g(TH) += kg * (lP * (c_t * s_b[3] - s_t * c_b[3] * c_pa3));
  E.g(PH) += kg * (-lP * c_t * c_b[3] * s_pa3);
  E.g(ia(3)) += kg * (lP * c_t * c_b[3] * s_pa3);
  E.g(ib(3)) += kg * (lP * (s_t * c_b[3] - c_t * s_b[3] * c_pa3));
  // g_4, (4.291)  (printed "m_P g_0 = m_P [...]"; read as m_P g_0 [...])
  E.g(TH) += kg * (lP * (s_t * s_p * s_b[4] + c_t * s_a[4] * c_b[4] - s_t * c_p * c_a[4] * c_b[4]));
  E.g(PH) += kg * (-lP * (c_t * c_p * s_b[4] + c_t * s_p * c_a[4] * c_b[4]));
  E.g(ia(4)) += kg * (lP * (s_t * c_a[4] * c_b[4] - c_t * c_p * s_a[4] * c_b[4]));
  E.g(ib(4)) += kg * (-lP * (c_t * s_p * c_b[4] + s_t * s_a[4] * s_b[4] + c_t * c_p * c_a[4] * s_b[4]));

  return E;
}

// Thrust resultant of (5.14) in the B frame, using the printed collected form (last three lines
// of 5.14, which are free of the index slips in the intermediate lines; see notes).
inline Eigen::Vector3d thrust_resultant_B(const Params& p, const Eigen::VectorXd& q_arm_and_base,
                                          const Eigen::VectorXd& qd_arm_and_base) {
  // q_arm_and_base / qd_arm_and_base: the 15-vectors of Chapter 4 ordering.
  const Eigen::VectorXd& q = q_arm_and_base;
  const Eigen::VectorXd& qd = qd_arm_and_base;
  double sa[5], ca[5], sb[5], cb[5], g2[5];
  for (int i = 1; i <= 4; ++i) {
    sa[i] = std::sin(q(3 * i));
    ca[i] = std::cos(q(3 * i));
    sb[i] = std::sin(q(3 * i + 1));
    cb[i] = std::cos(q(3 * i + 1));
    g2[i] = qd(3 * i + 2) * qd(3 * i + 2);
  }
  const double F_b1 = p.c_p * (g2[1] * sb[1] - g2[3] * sb[3] + g2[2] * sa[2] * cb[2] - g2[4] * sa[4] * cb[4]);
  const double F_b2 = p.c_p * (-g2[1] * sa[1] * cb[1] + g2[3] * sa[3] * cb[3] + g2[2] * sb[2] - g2[4] * sb[4]);
  const double F_b3 = p.c_p * (g2[1] * ca[1] * cb[1] + g2[2] * ca[2] * cb[2] + g2[3] * ca[3] * cb[3] +
                               g2[4] * ca[4] * cb[4]);
  return Eigen::Vector3d(F_b1, F_b2, F_b3);
}

inline Equations full_impl(const Params& p, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                           bool corrected) {
  eigen_assert(q.size() == 18 && qd.size() == 18);
  const Eigen::VectorXd qs = q.tail(15), qds = qd.tail(15);
  const Equations S = spherical_impl(p, qs, qds, corrected);

  Equations E;
  E.M = Eigen::MatrixXd::Zero(18, 18);
  E.C = Eigen::MatrixXd::Zero(18, 18);
  E.f = Eigen::VectorXd::Zero(18);
  E.d = Eigen::VectorXd::Zero(18);
  E.g = Eigen::VectorXd::Zero(18);
  E.M.bottomRightCorner(15, 15) = S.M;
  E.C.bottomRightCorner(15, 15) = S.C;
  E.f.tail(15) = S.f;
  E.d.tail(15) = S.d;
  E.g.tail(15) = S.g;

  // (5.16): m [xdd, ydd, zdd] + m g0 [0,0,1] = [F_x, F_y, F_z], with m from (5.17) and
  // Xi = [F_x, F_y, F_z] = R_NB [F_b1, F_b2, F_b3] (5.15). Moved to the left-hand side: f = -Xi.
  const double m = p.m_B + 4 * p.m_A + 4 * p.m_S + 4 * p.m_P;  // (5.17)
  E.M.topLeftCorner(3, 3) = m * Eigen::Matrix3d::Identity();
  E.g(2) = m * p.g0;
  const Eigen::Vector3d Xi = R_NB(q(3), q(4), q(5)) * thrust_resultant_B(p, qs, qds);
  E.f.head<3>() = -Xi;
  return E;
}

}  // namespace detail

// 15-DOF spherical-joint model, exactly as printed in (4.225)-(4.291).
inline Equations spherical(const Params& p, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return detail::spherical_impl(p, q, qd, false);
}

// 18-DOF model: [x,y,z] rows from (5.16)-(5.17), (5.14)-(5.15); rows/cols 3..17 = spherical().
inline Equations full(const Params& p, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return detail::full_impl(p, q, qd, false);
}

// Same with the suspected misprints repaired (see thesis_ch4_equations_notes.md):
//   * d_1 theta row (4.283): sign flipped to -c_{beta1} s_{phi+alpha1}, as required by (4.126),
//     by the arm-1 <-> arm-3 substitution rule the thesis states, and by d_3 (4.285);
//   * I_S^z in the printed M_BB (4.227)-(4.232) taken as I_S^{xz} = I_S_x, as in the thesis's
//     own intermediate partials (only matters if I_S_z != I_S_x is passed in).
inline Equations spherical_corrected(const Params& p, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return detail::spherical_impl(p, q, qd, true);
}

inline Equations full_corrected(const Params& p, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return detail::full_impl(p, q, qd, true);
}

}  // namespace thesis_ch4
