// The models of the hierarchical controller's closed loops (attitude.hpp): equations compiled for
// any model file at run time (LoadedModel, what `ttgen simulate` flies), and the committed copter's
// generated headers compiled in, each in a translation unit of its own: the tests' references and
// defaults (the spherical copter, 15 coordinates, and the free one, 18), which the product does not
// link.
#pragma once

#include "closed_loop.hpp"
#include "compiled_equations.hpp"

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace ttgen::experiments::attitude {

constexpr int kArms = 4;
constexpr int kN = 3 + 3 * kArms;      // the spherical copter: psi, theta, phi, then the arms
constexpr int kNFull = 6 + 3 * kArms;  // the free copter: x, y, z first
template <int N>
using VecN = Eigen::Matrix<double, N, 1>;
using Vec = VecN<kN>;

// A committed header's model behind plain double functions, so that its large translation unit
// is compiled once, alone (the hierarchical controller calls these five and kSize).
template <int N>
struct CompiledModel {
  static constexpr int kSize = N;
  static constexpr bool kRuntimeParams = false;
};
#define TTGEN_COMPILED_MODEL(NAME, N)                                           \
  struct NAME : CompiledModel<N> {                                              \
    static void mass_matrix(const double* q, const double* qd, double* M);      \
    static void coriolis_times_qd(const double* q, const double* qd, double* out); \
    static void thrust(const double* q, const double* qd, double* out);         \
    static void drag(const double* q, const double* qd, double* out);           \
    static void gravity(const double* q, const double* qd, double* out);        \
  }
// The spherical plant's own model (exact/cad); also a controller's model: --controller-rules exact.
TTGEN_COMPILED_MODEL(ExactCadModel, kN);
// The thesis's chapter-3 rules (no propeller angle, every Coriolis and centrifugal term kept), cad
// parameters: --controller-rules thesis-ch3.
TTGEN_COMPILED_MODEL(ThesisCh3CadModel, kN);
// The same two for the free copter (--variant full).
TTGEN_COMPILED_MODEL(FullExactCadModel, kNFull);
TTGEN_COMPILED_MODEL(FullThesisCh3CadModel, kNFull);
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

// The free copter's exact/cad model with its parameters given at run time (the --runtime-params
// header, compiled in flight_scaled_model.cpp): the Monte Carlo runs' plant.
struct ScaledFullCadModel : CompiledModel<kNFull> {
  // The header's parameters but g0 and the torque limits (the plant's physical ones), and their
  // values in the model file's cad set.
  static const std::vector<std::string>& parameter_names();
  static std::vector<double> nominal();
  std::vector<double> values = nominal();  // per parameter_names()
  void mass_matrix(const double* q, const double* qd, double* M) const;
  void coriolis_times_qd(const double* q, const double* qd, double* out) const;
  void thrust(const double* q, const double* qd, double* out) const;
  void drag(const double* q, const double* qd, double* out) const;
  void gravity(const double* q, const double* qd, double* out) const;
};

// Equations compiled at run time (compiled_equations.hpp) as a model of size N: a controller's
// model or a plant's. `params` empty for an object with the values baked in, else the values of
// its parameter_names() (the Monte Carlo runs scale them).
template <int N>
struct LoadedModel : CompiledModel<N> {
  std::shared_ptr<const CompiledEquations> eq;
  std::vector<double> params;
  const double* p() const { return params.empty() ? nullptr : params.data(); }
  void mass_matrix(const double* q, const double* qd, double* M) const { eq->mass_matrix(p(), q, qd, M); }
  void coriolis_times_qd(const double* q, const double* qd, double* out) const { eq->coriolis_times_qd(p(), q, qd, out); }
  void thrust(const double* q, const double* qd, double* out) const { eq->thrust(p(), q, qd, out); }
  void drag(const double* q, const double* qd, double* out) const { eq->drag(p(), q, qd, out); }
  void gravity(const double* q, const double* qd, double* out) const { eq->gravity(p(), q, qd, out); }
};

// A model as the plant: M(q) qdd = tau - (C qd + f + d + g), RK4.
template <class Model>
struct RigidPlant {
  static constexpr int N = Model::kSize;
  using V = VecN<N>;
  Model model{};
  V acceleration(const V& q, const V& qd, const V& tau) const {
    Eigen::Matrix<double, N, N, Eigen::RowMajor> M;
    V cqd, f, d, g;
    model.mass_matrix(q.data(), qd.data(), M.data());
    model.coriolis_times_qd(q.data(), qd.data(), cqd.data());
    model.thrust(q.data(), qd.data(), f.data());
    model.drag(q.data(), qd.data(), d.data());
    model.gravity(q.data(), qd.data(), g.data());
    return M.llt().solve(tau - cqd - f - d - g);
  }
  void step(V& q, V& qd, const V& tau, double h) const { rk4_step(*this, q, qd, tau, h); }
};
using ExactPlant = RigidPlant<ExactCadModel>;          // generated/twist_tilt_spherical_exact_cad.hpp
using FullExactPlant = RigidPlant<FullExactCadModel>;  // generated/twist_tilt_full_exact_cad.hpp
using ScaledFullPlant = RigidPlant<ScaledFullCadModel>;  // generated/twist_tilt_full_exact_cad_runtime.hpp

}  // namespace ttgen::experiments::attitude
