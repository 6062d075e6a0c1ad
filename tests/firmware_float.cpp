// Built with -fno-exceptions -fno-rtti -Wdouble-promotion -Wfloat-conversion -Werror: the
// generated code must compile as firmware would use it, in float, and produce finite numbers.
#include "twist_tilt_full_thesis_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal.hpp"
#include "twist_tilt_quarter_thesis_ch3_ideal_runtime.hpp"

#include <cmath>
#include <cstdio>

namespace gen = ttgen_generated;

template <class G, typename... P>
static bool finite_outputs(const P&... p) {
  float q[G::kSize], qd[G::kSize], M[G::kSize * G::kSize], h[G::kSize], tau[G::kSize], qdd[G::kSize];
  for (int k = 0; k < G::kSize; ++k) {
    q[k] = 0.1f * static_cast<float>(k + 1);
    qd[k] = 0.5f;
  }
  G::mass_matrix(q, qd, p..., M);
  G::coriolis_times_qd(q, qd, p..., h);
  bool ok = true;
  for (float v : M) ok = ok && std::isfinite(v);
  for (float v : h) ok = ok && std::isfinite(v);
  // The fused functions: M and bias in one pass, tau = M qdd + h, and back to qdd.
  G::dynamics(q, qd, p..., M, h);
  G::inverse_dynamics(q, qd, qd, p..., tau);
  G::forward_dynamics(q, qd, tau, p..., qdd);
  for (float v : tau) ok = ok && std::isfinite(v);
  for (float v : qdd) ok = ok && std::isfinite(v);
  for (float v : M) ok = ok && std::isfinite(v);
  for (float v : h) ok = ok && std::isfinite(v);
  return ok;
}

int main() {
  const bool ok = finite_outputs<gen::twist_tilt_quarter_thesis_ch3_ideal::Equations>() &&
                  finite_outputs<gen::twist_tilt_full_thesis_ideal::Equations>() &&
                  finite_outputs<gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::Equations>(
                      gen::twist_tilt_quarter_thesis_ch3_ideal_runtime::default_params<float>());
  std::printf(ok ? "1 passed, 0 failed\n" : "0 passed, 1 failed\n");
  return ok ? 0 : 1;
}
