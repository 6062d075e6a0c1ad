// experiments/payload.hpp held to the derivation itself: tests/models/payload.yaml derived with the
// payload on a fixed joint of the base and without it; at random states M_with = M_without + dM and
// the summed bias (C qd + f + d + g) with it = without it + dbias + dg, on the free base and the
// spherical one. A payload at the wrong place misses by far, and a plant carrying the payload
// accelerates as the derived model with it.
#include "attitude_plant.hpp"
#include "evaluator.hpp"
#include "payload.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace ttgen::test {
namespace {

using experiments::add_payload;
using experiments::PointMass;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

const std::string kPayloadModel = std::string(TTGEN_SOURCE_DIR) + "/tests/models/payload.yaml";

// One variant of the test model, derived exactly, evaluated by the derivation's own program.
struct DerivedEquations {
  Model model;
  Derivation derivation;  // points at model: not copyable
  NumericEquations numeric;
  DerivedEquations(const std::string& variant, const std::string& params)
      : model(load_model(kPayloadModel, variant, params)),
        derivation(derive(model, parse_rule_set("exact"), false)),
        numeric(derivation) {}
  DerivedEquations(const DerivedEquations&) = delete;

  int size() const { return model.size(); }
  // M and the summed bias C qd + f + d + g.
  void evaluate(const double* q, const double* qd, RowMajor& M, Eigen::VectorXd& bias) const {
    const int n = size();
    M.resize(n, n);
    Eigen::VectorXd cqd(n), f(n), d(n), g(n);
    numeric.evaluate(q, qd, M.data(), cqd.data(), f.data(), d.data(), g.data());
    bias = cqd + f + d + g;
  }
};

// The payload as the model file gives it.
PointMass payload_of(const Model& model) {
  const auto& v = model.parameter_set.values;
  return {v.at("m_p"), {v.at("r_x"), v.at("r_y"), v.at("r_z")}, v.at("g0")};
}

struct Agreement {
  double M = 0, bias = 0;  // max over the states of max |added - derived| / max |derived|
};

// The model without the payload plus add_payload against the model derived with it, at 25 random states.
Agreement agreement(const DerivedEquations& with, const DerivedEquations& without, const PointMass& payload,
                    int base_size) {
  Agreement worst;
  RowMajor M_with, M_added;
  Eigen::VectorXd bias_with, bias_added;
  for (const State& s : sample_states(without.model, 25, 11u)) {
    with.evaluate(s.q.data(), s.qd.data(), M_with, bias_with);
    without.evaluate(s.q.data(), s.qd.data(), M_added, bias_added);
    add_payload(payload, base_size, s.q.data(), s.qd.data(), without.size(), M_added.data(), bias_added.data());
    worst.M = std::max(worst.M, relative_error(M_added, M_with));
    worst.bias = std::max(worst.bias, relative_error(bias_added, bias_with));
  }
  return worst;
}

struct Base {
  const char* with_payload;
  const char* without;
  int base_size;
};
constexpr Base kFree{"free_with_payload", "free", 6}, kSpherical{"spherical_with_payload", "spherical", 3};

// Measured at most 2.7e-16 (M) and 7.7e-16 (bias), on the spherical base.
void expect_exact(const Base& base) {
  const DerivedEquations with(base.with_payload, "with_payload"), without(base.without, "without_payload");
  ASSERT_EQ(with.size(), without.size());
  ASSERT_EQ(with.size(), base.base_size + 2);
  const Agreement a = agreement(with, without, payload_of(with.model), base.base_size);
  std::printf("  [%s] max relative |added - derived|: M %.2e, bias %.2e\n", base.without, a.M, a.bias);
  EXPECT_LE(a.M, 1e-14);
  EXPECT_LE(a.bias, 1e-14);
}

TEST(Payload, FreeBaseEqualsTheDerivedRigidAttachment) { expect_exact(kFree); }

TEST(Payload, SphericalBaseEqualsTheDerivedRigidAttachment) { expect_exact(kSpherical); }

// The comparison can fail: the payload at the wrong place (r_B's x flipped) misses by far. (A payload
// mirrored through the pivot would not show in the spherical base's M: a point's inertia about
// the pivot is even in r_B.)
TEST(Payload, AWrongOffsetMissesByFar) {
  for (const Base& base : {kFree, kSpherical}) {
    const DerivedEquations with(base.with_payload, "with_payload"), without(base.without, "without_payload");
    PointMass misplaced = payload_of(with.model);
    misplaced.r_B[0] = -misplaced.r_B[0];
    const Agreement a = agreement(with, without, misplaced, base.base_size);
    std::printf("  [%s] r_B's x flipped: M %.2e, bias %.2e\n", base.without, a.M, a.bias);
    EXPECT_GT(a.M, 1e-3) << base.without;
    EXPECT_GT(a.bias, 1e-3) << base.without;
  }
}

// A derived model behind the five functions RigidPlant calls.
template <int N>
struct DerivedModel {
  static constexpr int kSize = N;
  const DerivedEquations* equations = nullptr;
  void mass_matrix(const double* q, const double* qd, double* M) const {
    std::vector<double> cqd(N), f(N), d(N), g(N);
    equations->numeric.evaluate(q, qd, M, cqd.data(), f.data(), d.data(), g.data());
  }
  void coriolis_times_qd(const double* q, const double* qd, double* out) const { part(q, qd, 0, out); }
  void thrust(const double* q, const double* qd, double* out) const { part(q, qd, 1, out); }
  void drag(const double* q, const double* qd, double* out) const { part(q, qd, 2, out); }
  void gravity(const double* q, const double* qd, double* out) const { part(q, qd, 3, out); }

 private:
  // One of C qd, f, d, g (in that order).
  void part(const double* q, const double* qd, int which, double* out) const {
    std::vector<double> M(N * N), cqd(N), f(N), d(N), g(N);
    equations->numeric.evaluate(q, qd, M.data(), cqd.data(), f.data(), d.data(), g.data());
    const std::vector<double>* parts[] = {&cqd, &f, &d, &g};
    std::copy(parts[which]->begin(), parts[which]->end(), out);
  }
};

// The plant as the payload experiment flies it: the model without the payload until attached, then
// the model with it. Measured at most 2.0e-16 relative.
TEST(Payload, PlantAcceleratesAsTheDerivedModelOnceAttached) {
  constexpr int n = 8;
  const DerivedEquations with(kFree.with_payload, "with_payload"), without(kFree.without, "without_payload");
  ASSERT_EQ(with.size(), n);
  experiments::attitude::RigidPlant<experiments::Disturbed<DerivedModel<n>>> carrying;
  carrying.model.equations = &without;
  carrying.model.payload = payload_of(with.model);
  const experiments::attitude::RigidPlant<DerivedModel<n>> derived_without{{&without}}, derived_with{{&with}};
  double worst_detached = 0, worst_attached = 0;
  for (const State& s : sample_states(without.model, 25, 13u)) {
    using V = Eigen::Matrix<double, n, 1>;
    const V q = Eigen::Map<const V>(s.q.data()), qd = Eigen::Map<const V>(s.qd.data());
    const V tau = V::LinSpaced(-1.0, 1.0);
    carrying.model.attached = false;
    worst_detached = std::max(worst_detached, relative_error(carrying.acceleration(q, qd, tau),
                                                             derived_without.acceleration(q, qd, tau)));
    carrying.model.attached = true;
    worst_attached = std::max(worst_attached, relative_error(carrying.acceleration(q, qd, tau),
                                                             derived_with.acceleration(q, qd, tau)));
  }
  std::printf("  max relative |qdd - derived qdd|: detached %.2e, attached %.2e\n", worst_detached, worst_attached);
  EXPECT_EQ(worst_detached, 0.0);
  EXPECT_LE(worst_attached, 2e-15);
}

}  // namespace
}  // namespace ttgen::test
