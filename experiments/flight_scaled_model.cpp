// The free copter's exact/cad model with run-time parameters (ScaledFullCadModel, attitude_plant.hpp):
// the committed --runtime-params header, in a translation unit of its own (it is the largest).
#include "attitude_plant.hpp"
#include "twist_tilt_full_exact_cad_runtime.hpp"

#include <cstring>

namespace ttgen::experiments::attitude {
namespace {

namespace gen = ttgen_generated::twist_tilt_full_exact_cad_runtime;
using Params = gen::Params<double>;
static_assert(gen::Equations::kSize == kNFull, "the free copter: 18 coordinates");

// The header's parameters by name (any order): the scaled ones. A parameter added to or removed
// from the header without this list fails to compile (the size check) or to assign (the names).
#define TTGEN_SCALED(X)                                                                                   \
  X(c_p) X(c_t) X(l_A) X(l_S) X(l_P) X(m_B) X(I_B_xx) X(I_B_yy) X(I_B_zz) X(m_A) X(d_A_y) X(d_A_z) X(I_A_xx) \
      X(I_A_yy) X(I_A_zz) X(I_A_xy) X(I_A_xz) X(I_A_yz) X(m_S) X(d_S_y) X(d_S_z) X(I_S_xx) X(I_S_yy)        \
          X(I_S_zz) X(I_S_xy) X(I_S_xz) X(I_S_yz) X(m_P) X(d_P_x) X(I_P_xx) X(I_P_yy) X(I_P_zz) X(I_P_xz)
#define TTGEN_COUNT(name) +1
constexpr int kScaled = 0 TTGEN_SCALED(TTGEN_COUNT);
#undef TTGEN_COUNT
// The unscaled four: gravity and the motors' torque limits.
static_assert(sizeof(Params) == (kScaled + 4) * sizeof(double), "a parameter of the header is missing from TTGEN_SCALED");

Params params_of(const std::vector<double>& v) {
  Params p = gen::default_params<double>();
  int i = 0;
#define TTGEN_SET(name) p.name = v[static_cast<size_t>(i++)];
  TTGEN_SCALED(TTGEN_SET)
#undef TTGEN_SET
  return p;
}

}  // namespace

const std::vector<std::string>& ScaledFullCadModel::parameter_names() {
#define TTGEN_NAME(name) #name,
  static const std::vector<std::string> names = {TTGEN_SCALED(TTGEN_NAME)};
#undef TTGEN_NAME
  return names;
}

std::vector<double> ScaledFullCadModel::nominal() {
  const Params p = gen::default_params<double>();
#define TTGEN_VALUE(name) p.name,
  return {TTGEN_SCALED(TTGEN_VALUE)};
#undef TTGEN_VALUE
}

void ScaledFullCadModel::mass_matrix(const double* q, const double* qd, double* M) const {
  gen::Equations::mass_matrix(q, qd, params_of(values), M);
}
void ScaledFullCadModel::coriolis_times_qd(const double* q, const double* qd, double* out) const {
  gen::Equations::coriolis_times_qd(q, qd, params_of(values), out);
}
void ScaledFullCadModel::thrust(const double* q, const double* qd, double* out) const {
  gen::Equations::thrust(q, qd, params_of(values), out);
}
void ScaledFullCadModel::drag(const double* q, const double* qd, double* out) const {
  gen::Equations::drag(q, qd, params_of(values), out);
}
void ScaledFullCadModel::gravity(const double* q, const double* qd, double* out) const {
  gen::Equations::gravity(q, qd, params_of(values), out);
}

#undef TTGEN_SCALED
}  // namespace ttgen::experiments::attitude
