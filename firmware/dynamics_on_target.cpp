// Firmware smoke test: the generated float code on a Cortex-M under QEMU (scripts/firmware).
// Calls, once each, M + C qd + g (three functions), the fused dynamics(q, qd, M, bias) and
// forward_dynamics(q, qd, tau, qdd) of the 18-DOF model, prints every value (compared with a host
// build by ../shared/firmware/check.sh) and counts emulator instructions per call: one
// fw_insn_begin/end region per function, after an empty region that measures the markers' cost.
#include "fw_io.h"
#include TTGEN_HEADER

namespace gen = ttgen_generated::TTGEN_NAMESPACE;
constexpr int N = gen::kSize;

static float q[N], qd[N], tau[N];
static float M[N * N], h[N], g[N];   // mass_matrix, coriolis_times_qd, gravity
static float dM[N * N], bias[N];     // dynamics
static float qdd[N];                 // forward_dynamics

// One noinline, extern "C" wrapper per measured call: the generated code is compiled into a
// symbol of its own (scripts/firmware reads its size with nm) and cannot be merged into main.
extern "C" {
__attribute__((noinline)) void fw_empty() { __asm__ volatile(""); }
__attribute__((noinline)) void fw_m_cqd_g() {
  gen::mass_matrix<float>(q, qd, M);
  gen::coriolis_times_qd<float>(q, qd, h);
  gen::gravity<float>(q, qd, g);
}
__attribute__((noinline)) void fw_dynamics() { gen::dynamics<float>(q, qd, dM, bias); }
__attribute__((noinline)) void fw_forward_dynamics() { gen::forward_dynamics<float>(q, qd, tau, qdd); }
}

static void print_all(const char* name, const float* v, int count) {
  char label[24] = {0};
  for (int k = 0; k < count; ++k) {
    int i = 0;
    for (const char* c = name; *c; ++c) label[i++] = *c;
    label[i++] = '[';
    label[i++] = char('0' + k / 100);
    label[i++] = char('0' + (k / 10) % 10);
    label[i++] = char('0' + k % 10);
    label[i++] = ']';
    label[i] = 0;
    fw_print_f32(label, v[k]);
  }
}

static uint32_t measure(void (*f)()) {
  fw_insn_begin();
  f();
  return fw_insn_end();
}

int main() {
  for (int i = 0; i < N; ++i) {
    q[i] = -1.3f + 0.17f * float(i);
    qd[i] = 0.5f - 0.05f * float(i);
    tau[i] = 0.2f - 0.03f * float(i);
  }
  qd[gen::k_gamma1] = 280.0f;
  qd[gen::k_gamma2] = -280.0f;
  qd[gen::k_gamma3] = 280.0f;
  qd[gen::k_gamma4] = -280.0f;

  // The region order is what scripts/firmware expects: empty, M + C qd + g, dynamics, forward_dynamics.
  const uint32_t n_empty = measure(fw_empty);
  const uint32_t n_mcg = measure(fw_m_cqd_g);
  const uint32_t n_dyn = measure(fw_dynamics);
  const uint32_t n_fwd = measure(fw_forward_dynamics);

  // Label prefix = the measured call (scripts/firmware groups the host comparison by it).
  print_all("mcg.M", M, N * N);
  print_all("mcg.h", h, N);
  print_all("mcg.g", g, N);
  print_all("dyn.M", dM, N * N);
  print_all("dyn.bias", bias, N);
  print_all("fwd.qdd", qdd, N);
  fw_print_u32("# empty region emulator instructions (SysTick, +-40):", n_empty);
  fw_print_u32("# M + Cqd + g emulator instructions (SysTick, +-40):", n_mcg);
  fw_print_u32("# dynamics emulator instructions (SysTick, +-40):", n_dyn);
  fw_print_u32("# forward_dynamics emulator instructions (SysTick, +-40):", n_fwd);
  return 0;
}
