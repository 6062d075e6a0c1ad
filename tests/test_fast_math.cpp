// The headers' sin_cos compiled with -ffast-math, which may reassociate its Cody-Waite reduction
// (x - k P1) - k P2 - k P3 into x - k (P1 + P2 + P3): measured 4e-4 off in float at |x| < 5000
// without the header's __FAST_MATH__ guard, 1e-12 in double. With the guard it is std::sin and
// std::cos.
#include "twist_tilt_full_thesis_ideal.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace {

template <typename T>
T worst_sin_cos_error(double range) {
  namespace g = ttgen_generated::twist_tilt_full_thesis_ideal;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-range, range);
  T worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const T x = static_cast<T>(u(rng));
    T s, c;
    g::sin_cos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  return worst;
}

TEST(FastMath, SinCosStaysAccurate) {
  static_assert(__FAST_MATH__, "this test is compiled with -ffast-math");
  EXPECT_LT(worst_sin_cos_error<double>(1e4), 2.5e-15);
  EXPECT_LT(worst_sin_cos_error<float>(5000.0), 1.2e-6f);
}

}  // namespace
