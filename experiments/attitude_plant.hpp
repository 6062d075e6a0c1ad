// The spherical copter's exact/cad plant for the attitude experiments (attitude.hpp).
#pragma once

#include <Eigen/Dense>

namespace ttgen::experiments::attitude {

constexpr int kArms = 4;
constexpr int kN = 3 + 3 * kArms;
using Vec = Eigen::Matrix<double, kN, 1>;

// A committed header's model behind plain double functions, so that its large translation unit
// is compiled once, alone (the hierarchical controller calls these five and kSize).
struct CompiledModel {
  static constexpr int kSize = kN;
  static constexpr bool kRuntimeParams = false;
};
#define TTGEN_COMPILED_MODEL(NAME)                                              \
  struct NAME : CompiledModel {                                                 \
    static void mass_matrix(const double* q, const double* qd, double* M);      \
    static void coriolis_times_qd(const double* q, const double* qd, double* out); \
    static void thrust(const double* q, const double* qd, double* out);         \
    static void drag(const double* q, const double* qd, double* out);           \
    static void gravity(const double* q, const double* qd, double* out);        \
  }
// The plant's own model (exact/cad) as a controller's model: --controller-rules exact.
TTGEN_COMPILED_MODEL(ExactCadModel);
// The thesis's chapter-3 rules (no propeller angle, every Coriolis and centrifugal term kept), cad
// parameters: --controller-rules thesis-ch3.
TTGEN_COMPILED_MODEL(ThesisCh3CadModel);
#undef TTGEN_COMPILED_MODEL
// Their definitions, in the translation unit that includes the header GEN (Equations type).
#define TTGEN_DEFINE_COMPILED_MODEL(NAME, GEN)                                                       \
  void NAME::mass_matrix(const double* q, const double* qd, double* M) { GEN::mass_matrix(q, qd, M); }     \
  void NAME::coriolis_times_qd(const double* q, const double* qd, double* out) {                          \
    GEN::coriolis_times_qd(q, qd, out);                                                                  \
  }                                                                                                      \
  void NAME::thrust(const double* q, const double* qd, double* out) { GEN::thrust(q, qd, out); }          \
  void NAME::drag(const double* q, const double* qd, double* out) { GEN::drag(q, qd, out); }              \
  void NAME::gravity(const double* q, const double* qd, double* out) { GEN::gravity(q, qd, out); }

// The exact/cad model (generated/twist_tilt_spherical_exact_cad.hpp, compiled in attitude_plant.cpp
// alone: the header is large) as the plant: M(q) qdd = tau - (C qd + f + d + g), RK4.
struct ExactPlant {
  static Vec acceleration(const Vec& q, const Vec& qd, const Vec& tau);
  void step(Vec& q, Vec& qd, const Vec& tau, double h) const;
};

}  // namespace ttgen::experiments::attitude
