// The exact model against an independent Newton-Euler computation (reference_dynamics.hpp,
// hand-coded from the thesis's geometry, sharing nothing with derive/ but the parameter values),
// for every variant and both parameter sets, at random states.
#include "reference_dynamics.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

struct Case {
  std::string variant, params;
  int states;
};

class Independent : public ::testing::TestWithParam<Case> {};

TEST_P(Independent, ExactModelMatchesNewtonEuler) {
  const Case& c = GetParam();
  const Derived r = derive_model(c.variant, "exact", c.params);
  const Evaluator eval(r);
  const auto params = reference::load_parameter_set(model_path(), c.params);
  double worst_M = 0, worst_h = 0, worst_f = 0, worst_d = 0;
  for (const State& s : sample_states(*r.model, c.states, 2024u)) {
    const Numeric ours = eval(s);
    const reference::Dynamics ref = reference::compute(c.variant, params, to_eigen(s.q), to_eigen(s.qd));
    worst_M = std::max(worst_M, relative_error(ours.M, ref.M));
    worst_h = std::max(worst_h, relative_error(ours.Cqd + ours.g, ref.Cqd + ref.g));
    // f vanishes for the quarter copter: compare against the size of one propeller's thrust
    // moment (c_p gd^2 l_S ~ 1 N m) rather than against round-off.
    worst_f = std::max(worst_f, relative_error(ours.f, ref.f, 1.0));
    worst_d = std::max(worst_d, relative_error(ours.d, ref.d));
    // C qd as a separate product: C itself (not only C qd) must be consistent.
    EXPECT_LT(relative_error(ours.C * to_eigen(s.qd), ours.Cqd), 1e-12);
  }
  EXPECT_LT(worst_M, 1e-12) << "M";
  EXPECT_LT(worst_h, 1e-11) << "C qd + g";
  EXPECT_LT(worst_f, 1e-12) << "f";
  EXPECT_LT(worst_d, 1e-12) << "d";
  std::printf("%s/%s: max relative error M %.1e, Cqd+g %.1e, f %.1e, d %.1e over %d states\n", c.variant.c_str(),
              c.params.c_str(), worst_M, worst_h, worst_f, worst_d, c.states);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, Independent,
                         ::testing::Values(Case{"quarter", "ideal", 100}, Case{"quarter", "cad", 100},
                                           Case{"spherical", "ideal", 40}, Case{"spherical", "cad", 40},
                                           Case{"full", "ideal", 40}, Case{"full", "cad", 40}),
                         [](const auto& info) { return info.param.variant + "_" + info.param.params; });

}  // namespace
}  // namespace ttgen::test
