// The spherical copter's exact/cad plant for the attitude experiments (attitude.hpp).
#pragma once

#include <Eigen/Dense>

namespace ttgen::experiments::attitude {

constexpr int kArms = 4;
constexpr int kN = 3 + 3 * kArms;
using Vec = Eigen::Matrix<double, kN, 1>;

// The exact/cad model (generated/twist_tilt_spherical_exact_cad.hpp, compiled in attitude_plant.cpp
// alone: the header is large) as the plant: M(q) qdd = tau - (C qd + f + d + g), RK4.
struct ExactPlant {
  // The plant's own model as a controller's model (--controller-rules exact): the generated
  // functions the hierarchical controller calls, in double (a perfectly known plant).
  struct Model {
    static constexpr int kSize = kN;
    static constexpr bool kRuntimeParams = false;
    static void mass_matrix(const double* q, const double* qd, double* M);
    static void coriolis_times_qd(const double* q, const double* qd, double* out);
    static void thrust(const double* q, const double* qd, double* out);
    static void drag(const double* q, const double* qd, double* out);
    static void gravity(const double* q, const double* qd, double* out);
  };
  static Vec acceleration(const Vec& q, const Vec& qd, const Vec& tau);
  void step(Vec& q, Vec& qd, const Vec& tau, double h) const;
};

}  // namespace ttgen::experiments::attitude
