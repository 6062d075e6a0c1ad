// The C99 output (ttgen derive --language c, derived when the tests are built and compiled as
// strict C99 in double) against the committed C++ headers of the same model, at random states:
// every function, the fused ones too, and the run-time parameters struct.
#include "test_support.hpp"

extern "C" {
#include "double_pendulum_two_links_exact_offset.h"
#include "twist_tilt_full_exact_cad.h"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.h"
}
#include "double_pendulum_two_links_exact_offset.hpp"
#include "twist_tilt_full_exact_cad.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <type_traits>
#include <vector>

namespace ttgen::test {
namespace {

namespace gen = ttgen_generated;
static_assert(std::is_same_v<ttgen_real, double>, "the C library of this test is built in double");

// The same programs printed twice; measured 0 (same operations in the same order).
constexpr double kTolerance = 1e-12;

using Fn = std::function<void(const double* q, const double* qd, const double* x, double* out1, double* out2)>;

// Calls every function of both languages at the states; returns the largest relative difference.
double worst(const std::string& file, const std::string& variant, const std::string& params,
             const std::vector<std::pair<Fn, Fn>>& pairs, int out1, int out2) {
  const Model model = load_model(model_path(file), variant, params);
  const int n = model.size();
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> u(-5, 5);
  double w = 0;
  for (const State& s : sample_states(model, 30, 17u)) {
    std::vector<double> x(n);
    for (double& v : x) v = u(rng);
    for (const auto& [c, cpp] : pairs) {
      std::vector<double> a1(out1), a2(out2), b1(out1), b2(out2);
      c(s.q.data(), s.qd.data(), x.data(), a1.data(), a2.data());
      cpp(s.q.data(), s.qd.data(), x.data(), b1.data(), b2.data());
      double diff = 0, scale = 0;
      for (int k = 0; k < out1; ++k) diff = std::max(diff, std::abs(a1[k] - b1[k])), scale = std::max(scale, std::abs(b1[k]));
      for (int k = 0; k < out2; ++k) diff = std::max(diff, std::abs(a2[k] - b2[k])), scale = std::max(scale, std::abs(b2[k]));
      w = std::max(w, scale > 0 ? diff / scale : diff);
    }
  }
  return w;
}

// The nine functions of a baked header, C against C++.
#define BAKED_PAIRS(C, NS)                                                                                          \
  std::vector<std::pair<Fn, Fn>> {                                                                                  \
    {[](auto q, auto qd, auto, auto o, auto) { C##_mass_matrix(q, qd, o); },                                        \
     [](auto q, auto qd, auto, auto o, auto) { gen::NS::mass_matrix(q, qd, o); }},                                  \
        {[](auto q, auto qd, auto, auto o, auto) { C##_coriolis_matrix(q, qd, o); },                                \
         [](auto q, auto qd, auto, auto o, auto) { gen::NS::coriolis_matrix(q, qd, o); }},                          \
        {[](auto q, auto qd, auto, auto o, auto) { C##_coriolis_times_qd(q, qd, o); },                              \
         [](auto q, auto qd, auto, auto o, auto) { gen::NS::coriolis_times_qd(q, qd, o); }},                        \
        {[](auto q, auto qd, auto, auto o, auto) { C##_thrust(q, qd, o); },                                         \
         [](auto q, auto qd, auto, auto o, auto) { gen::NS::thrust(q, qd, o); }},                                   \
        {[](auto q, auto qd, auto, auto o, auto) { C##_drag(q, qd, o); },                                           \
         [](auto q, auto qd, auto, auto o, auto) { gen::NS::drag(q, qd, o); }},                                     \
        {[](auto q, auto qd, auto, auto o, auto) { C##_gravity(q, qd, o); },                                        \
         [](auto q, auto qd, auto, auto o, auto) { gen::NS::gravity(q, qd, o); }},                                  \
        {[](auto q, auto qd, auto, auto o1, auto o2) { C##_dynamics(q, qd, o1, o2); },                              \
         [](auto q, auto qd, auto, auto o1, auto o2) { gen::NS::dynamics(q, qd, o1, o2); }},                        \
        {[](auto q, auto qd, auto x, auto o, auto) { C##_inverse_dynamics(q, qd, x, o); },                          \
         [](auto q, auto qd, auto x, auto o, auto) { gen::NS::inverse_dynamics(q, qd, x, o); }},                    \
        {[](auto q, auto qd, auto x, auto o, auto) { C##_forward_dynamics(q, qd, x, o); },                          \
         [](auto q, auto qd, auto x, auto o, auto) { gen::NS::forward_dynamics(q, qd, x, o); }},                    \
  }

TEST(COutput, FullExactCadEqualsTheCppHeader) {
  static_assert(twist_tilt_full_exact_cad_size == 18);
  static_assert(int{twist_tilt_full_exact_cad_k_gamma4} == int{gen::twist_tilt_full_exact_cad::k_gamma4});
  const double w = worst("twist_tilt", "full", "cad", BAKED_PAIRS(twist_tilt_full_exact_cad, twist_tilt_full_exact_cad),
                         18 * 18, 18);
  EXPECT_LT(w, kTolerance);
  std::printf("  full/exact/cad: C vs C++ max rel. difference %.1e\n", w);
}

// The model file's numbers a controller needs, as the C++ header has them: the set's parameter
// values and each coordinate's torque limit (infinite where there is none).
TEST(COutput, ParametersAndTorqueLimitsEqualTheCppHeader) {
  namespace cpp = gen::twist_tilt_full_exact_cad;
  EXPECT_EQ(TWIST_TILT_FULL_EXACT_CAD_P_m_P, cpp::ParameterSet::m_P);
  EXPECT_EQ(TWIST_TILT_FULL_EXACT_CAD_P_c_p, cpp::ParameterSet::c_p);
  EXPECT_EQ(TWIST_TILT_FULL_EXACT_CAD_P_I_B_xy, 0.0);  // a structural zero of the set is there too
  const double limits[twist_tilt_full_exact_cad_size] = TWIST_TILT_FULL_EXACT_CAD_TORQUE_LIMITS;
  int finite = 0;
  for (int k = 0; k < twist_tilt_full_exact_cad_size; ++k) {
    EXPECT_EQ(limits[k], cpp::kTorqueLimit[k]) << k;
    finite += std::isfinite(limits[k]);
  }
  EXPECT_EQ(finite, 12);  // the arms' 12 joints; the base's 6 coordinates have no motor
}

TEST(COutput, DoublePendulumEqualsTheCppHeader) {
  const double w = worst("double_pendulum", "two_links", "offset",
                         BAKED_PAIRS(double_pendulum_two_links_exact_offset, double_pendulum_two_links_exact_offset), 4, 2);
  EXPECT_LT(w, kTolerance);
  std::printf("  double_pendulum/two_links/exact/offset: C vs C++ max rel. difference %.1e\n", w);
}

// Run-time parameters: the C struct's defaults are the C++ ones, and a changed value changes
// both results alike.
TEST(COutput, RuntimeParamsEqualTheCppHeader) {
  namespace rt = gen::twist_tilt_quarter_thesis_ch3_ideal_runtime;
  for (double scale : {1.0, 2.0}) {
    twist_tilt_quarter_thesis_ch3_ideal_runtime_params pc = twist_tilt_quarter_thesis_ch3_ideal_runtime_default_params();
    rt::Params<double> pp = rt::default_params<double>();
    pc.m_P *= scale;
    pp.m_P *= scale;
    const std::vector<std::pair<Fn, Fn>> pairs = {
        {[&](auto q, auto qd, auto, auto o, auto) { twist_tilt_quarter_thesis_ch3_ideal_runtime_mass_matrix(q, qd, &pc, o); },
         [&](auto q, auto qd, auto, auto o, auto) { rt::mass_matrix(q, qd, pp, o); }},
        {[&](auto q, auto qd, auto, auto o, auto) { twist_tilt_quarter_thesis_ch3_ideal_runtime_gravity(q, qd, &pc, o); },
         [&](auto q, auto qd, auto, auto o, auto) { rt::gravity(q, qd, pp, o); }},
        {[&](auto q, auto qd, auto, auto o1, auto o2) { twist_tilt_quarter_thesis_ch3_ideal_runtime_dynamics(q, qd, &pc, o1, o2); },
         [&](auto q, auto qd, auto, auto o1, auto o2) { rt::dynamics(q, qd, pp, o1, o2); }},
        {[&](auto q, auto qd, auto x, auto o, auto) {
           twist_tilt_quarter_thesis_ch3_ideal_runtime_inverse_dynamics(q, qd, x, &pc, o);
         },
         [&](auto q, auto qd, auto x, auto o, auto) { rt::inverse_dynamics(q, qd, x, pp, o); }},
        {[&](auto q, auto qd, auto x, auto o, auto) {
           twist_tilt_quarter_thesis_ch3_ideal_runtime_forward_dynamics(q, qd, x, &pc, o);
         },
         [&](auto q, auto qd, auto x, auto o, auto) { rt::forward_dynamics(q, qd, x, pp, o); }},
    };
    const double w = worst("twist_tilt", "quarter", "ideal", pairs, 9, 3);
    EXPECT_LT(w, kTolerance) << "m_P x " << scale;
    std::printf("  quarter/thesis-ch3/ideal (run-time parameters, m_P x %g): C vs C++ max rel. difference %.1e\n", scale, w);
  }
}

}  // namespace
}  // namespace ttgen::test
