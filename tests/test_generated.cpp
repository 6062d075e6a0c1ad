// The committed generated code, compiled here in double and float, against GiNaC's own
// evaluation (subs + evalf, not the Program the emitter printed) of the same expressions.
#include "test_support.hpp"

#include "double_pendulum_two_links_exact_offset.hpp"
#include "twist_tilt_full_exact_cad.hpp"
#include "twist_tilt_full_exact_ideal.hpp"
#include "twist_tilt_full_thesis_cad.hpp"
#include "twist_tilt_full_thesis_ideal.hpp"
#include "twist_tilt_quarter_exact_cad.hpp"
#include "twist_tilt_quarter_exact_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.hpp"
#include "twist_tilt_spherical_thesis_ideal.hpp"
#include "equations_of_motion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace ttgen::test {
namespace {

namespace gen = ttgen_generated;

// GiNaC's numeric value of every output at a state.
std::vector<std::vector<double>> ginac_values(const Derived& r, const State& s) {
  GiNaC::exmap at = r.model->parameter_values();
  const auto in = state_inputs(*r.model, s);
  for (const auto& k : r.model->coordinates)
    for (const GiNaC::realsymbol* sym : {&k.q, &k.qd, &k.s, &k.c}) at[*sym] = GiNaC::numeric(in.at(sym->get_name()));
  std::vector<std::vector<double>> out;
  for (const auto& eq : equation_outputs(r.d, euler_lagrange_reference(r.d))) {
    std::vector<double> v;
    for (const auto& e : eq.entries) v.push_back(GiNaC::ex_to<GiNaC::numeric>(e.subs(at).evalf()).to_double());
    out.push_back(v);
  }
  return out;
}

// Calls the six generated functions in the scalar T; Extra... is the Params struct, if any.
template <class G, typename T, typename... Extra>
std::vector<std::vector<double>> generated_values(const State& s, const Extra&... params) {
  const int n = G::kSize;
  std::vector<T> q(s.q.begin(), s.q.end()), qd(s.qd.begin(), s.qd.end());
  std::vector<std::vector<T>> out = {std::vector<T>(n * n), std::vector<T>(n * n), std::vector<T>(n),
                                     std::vector<T>(n), std::vector<T>(n), std::vector<T>(n)};
  G::mass_matrix(q.data(), qd.data(), params..., out[0].data());
  G::coriolis_matrix(q.data(), qd.data(), params..., out[1].data());
  G::coriolis_times_qd(q.data(), qd.data(), params..., out[2].data());
  G::thrust(q.data(), qd.data(), params..., out[3].data());
  G::drag(q.data(), qd.data(), params..., out[4].data());
  G::gravity(q.data(), qd.data(), params..., out[5].data());
  std::vector<std::vector<double>> r;
  for (const auto& o : out) r.emplace_back(o.begin(), o.end());
  return r;
}

// The largest relative_error over the six equations: the generated values (a) against GiNaC's (b).
double worst_relative(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b) {
  double worst = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const Eigen::VectorXd x = to_eigen(a[k]), y = to_eigen(b[k]);
    worst = std::max(worst, relative_error(x, y, 1e-9));
  }
  return worst;
}

template <class G, typename... Extra>
void check_at(const std::string& file, int states, const std::string& variant, const std::string& rules,
              const std::string& params, const Extra&... p) {
  const Derived r = derive_model(variant, rules, params, false, file);
  ASSERT_EQ(G::kSize, r.model->size());
  double worst_d = 0, worst_f = 0;
  for (const State& s : sample_states(*r.model, states, 99u)) {
    const auto exact = ginac_values(r, s);
    worst_d = std::max(worst_d, worst_relative(generated_values<G, double>(s, p.template as<double>()...), exact));
    worst_f = std::max(worst_f, worst_relative(generated_values<G, float>(s, p.template as<float>()...), exact));
  }
  EXPECT_LT(worst_d, 1e-12) << variant << " " << rules << " " << params << " (double)";
  EXPECT_LT(worst_f, 2e-5) << variant << " " << rules << " " << params << " (float)";
  std::printf("%s %s %s: double %.1e, float %.1e\n", variant.c_str(), rules.c_str(), params.c_str(), worst_d, worst_f);
}

template <class G, typename... Extra>
void check(const std::string& variant, const std::string& rules, const std::string& params, const Extra&... p) {
  check_at<G>("twist_tilt", 25, variant, rules, params, p...);
}

// The run-time parameters of the _runtime header, in the requested scalar.
struct RuntimeParams {
  template <typename T>
  gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::Params<T> as() const {
    return gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::default_params<T>();
  }
};

TEST(Generated, QuarterExactIdeal) { check<gen::twist_tilt_quarter_exact_ideal::Equations>("quarter", "exact", "ideal"); }
TEST(Generated, QuarterExactCad) { check<gen::twist_tilt_quarter_exact_cad::Equations>("quarter", "exact", "cad"); }
TEST(Generated, QuarterThesisCh3Ideal) {
  check<gen::twist_tilt_quarter_thesis_ch3_ideal::Equations>("quarter", "thesis-ch3", "ideal");
}
TEST(Generated, QuarterThesisCh3IdealRuntimeParams) {
  check<gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::Equations>("quarter", "thesis-ch3", "ideal", RuntimeParams{});
}
TEST(Generated, SphericalThesisIdeal) {
  check<gen::twist_tilt_spherical_thesis_ideal::Equations>("spherical", "thesis", "ideal");
}
TEST(Generated, FullThesisIdeal) { check<gen::twist_tilt_full_thesis_ideal::Equations>("full", "thesis", "ideal"); }
TEST(Generated, FullThesisCad) { check<gen::twist_tilt_full_thesis_cad::Equations>("full", "thesis", "cad"); }
// The largest header (about 10k operations): fewer states, GiNaC's own evaluation is slow.
TEST(Generated, FullExactIdeal) {
  check_at<gen::twist_tilt_full_exact_ideal::Equations>("twist_tilt", 3, "full", "exact", "ideal");
}
TEST(Generated, FullExactCad) { check_at<gen::twist_tilt_full_exact_cad::Equations>("twist_tilt", 3, "full", "exact", "cad"); }

// Run-time parameters: changing a value in the struct changes the result as re-deriving would.
// A model file that is not the copter's (generated/targets.txt lists targets of several files).
TEST(Generated, DoublePendulumExactOffset) {
  check_at<gen::double_pendulum_two_links_exact_offset::Equations>("double_pendulum", 25, "two_links", "exact", "offset");
}

TEST(Generated, RuntimeParamsFollowTheStruct) {
  namespace rt = gen::twist_tilt_quarter_thesis_ch3_ideal_runtime;
  auto p = rt::default_params<double>();
  const double q[3] = {0.3, 0.4, 0.1}, qd[3] = {0, 0, 300};
  double g1[3], g2[3];
  rt::gravity(q, qd, p, g1);
  p.m_P *= 2;
  rt::gravity(q, qd, p, g2);
  EXPECT_NEAR(g2[0], 2 * g1[0], 1e-15);
  EXPECT_NEAR(g2[1], 2 * g1[1], 1e-15);
}

// The Eigen adaptor in runtime/ over a generated header: inverse then forward dynamics round trip.
TEST(Generated, RuntimeAdaptorRoundTrip) {
  using Eom = runtime::EquationsOfMotion<gen::twist_tilt_full_thesis_ideal::Equations>;
  Eom::Vector q = Eom::Vector::LinSpaced(-0.5, 0.7), qd = Eom::Vector::LinSpaced(-1, 1), qdd = Eom::Vector::LinSpaced(2, -2);
  qd[gen::twist_tilt_full_thesis_ideal::k_gamma1] = 300;
  const Eom::Vector tau = Eom::inverse_dynamics(q, qd, qdd);
  EXPECT_LT((Eom::forward_dynamics(q, qd, tau) - qdd).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ((Eom::mass_matrix(q) - Eom::mass_matrix(q).transpose()).cwiseAbs().maxCoeff(), 0.0);  // mirrored
}


// The headers' sin_cos against the standard library: over the angles a joint takes and beyond,
// at the quadrant boundaries, on both sides of where it hands over to std::sin and std::cos, and
// at inf and NaN. Measured: 2.2e-16 (double) and 1.2e-7 (float) at most.
template <typename T>
void expect_sin_cos_near_std(T tolerance, T handover) {
  namespace g = gen::twist_tilt_full_thesis_ideal;
  std::mt19937_64 rng(3);
  std::vector<T> angles;
  for (const double range : {1.0, 4.0, 100.0, 1e4, 1e6, 4e6}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int i = 0; i < 20000; ++i) angles.push_back(static_cast<T>(u(rng)));
  }
  for (int k = -8; k <= 8; ++k)
    for (const T eps : {T(0), T(1e-7), T(-1e-7)}) angles.push_back(static_cast<T>(k * 0.78539816339744830962) + eps);
  for (const T x : {handover, std::nextafter(handover, T(0)), std::nextafter(handover, T(2) * handover)})
    angles.insert(angles.end(), {x, -x});
  T worst = 0;
  for (const T x : angles) {
    T s, c;
    g::sin_cos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, tolerance);
  T s, c;
  g::sin_cos(std::numeric_limits<T>::infinity(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  g::sin_cos(std::numeric_limits<T>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(Generated, SinCosEqualsTheStandardLibraryDouble) { expect_sin_cos_near_std<double>(2.5e-15, 1e6); }
TEST(Generated, SinCosEqualsTheStandardLibraryFloat) { expect_sin_cos_near_std<float>(1.2e-6f, 8192.0f); }

// The generated functions take all their angles' sin and cos from one sin_cos over an array (its
// loop vectorizes); it must give the one-at-a-time values bit for bit, on the polynomial path and
// on the standard library's, which one angle beyond the handover (or inf, NaN) sends all to.
template <typename T>
void expect_array_sin_cos_equals_scalar(T handover) {
  namespace g = gen::twist_tilt_full_thesis_ideal;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  constexpr int kCount = 15;
  const T outliers[] = {T(0), std::nextafter(handover, T(2) * handover), -T(2) * handover,
                        std::numeric_limits<T>::infinity(), std::numeric_limits<T>::quiet_NaN()};
  int compared = 0, mismatched = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    T x[kCount], s[kCount], c[kCount];
    for (T& xi : x) xi = static_cast<T>(u(rng) * (trial % 3 == 0 ? handover / 4 : T(1)));
    x[trial % kCount] = outliers[trial % 5];  // outliers[0] = 0 keeps the polynomial path
    g::sin_cos(x, s, c);
    for (int i = 0; i < kCount; ++i) {
      T s1, c1;
      g::sin_cos(x[i], s1, c1);
      const bool same = (std::isnan(s1) ? std::isnan(s[i]) : s[i] == s1) && (std::isnan(c1) ? std::isnan(c[i]) : c[i] == c1);
      mismatched += !same;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2000 * kCount);
  EXPECT_EQ(mismatched, 0);
}

TEST(Generated, SinCosOfAnArrayEqualsOneAtATimeDouble) { expect_array_sin_cos_equals_scalar<double>(1e6); }
TEST(Generated, SinCosOfAnArrayEqualsOneAtATimeFloat) { expect_array_sin_cos_equals_scalar<float>(8192.0f); }

}  // namespace
}  // namespace ttgen::test
