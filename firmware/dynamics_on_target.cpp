// Firmware smoke test: the generated float code on a Cortex-M under QEMU (scripts/firmware).
// Evaluates M, C qd and g of the 18-DOF model once, prints every value (compared with a host
// build by ../shared/firmware/check.sh) and counts emulator instructions per call.
#include "fw_io.h"
#include TTGEN_HEADER

namespace gen = ttgen_generated::TTGEN_NAMESPACE;
constexpr int N = gen::kSize;

static float q[N], qd[N], M[N * N], h[N], g[N];

static void print_all(const char* name, const float* v, int count) {
  char label[16] = {0};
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

int main() {
  for (int i = 0; i < N; ++i) {
    q[i] = -1.3f + 0.17f * float(i);
    qd[i] = 0.5f - 0.05f * float(i);
  }
  qd[gen::k_gamma1] = 280.0f;
  qd[gen::k_gamma2] = -280.0f;
  qd[gen::k_gamma3] = 280.0f;
  qd[gen::k_gamma4] = -280.0f;

  fw_insn_begin();
  gen::mass_matrix<float>(q, qd, M);
  gen::coriolis_times_qd<float>(q, qd, h);
  gen::gravity<float>(q, qd, g);
  const uint32_t insns = fw_insn_end();

  print_all("M", M, N * N);
  print_all("h", h, N);
  print_all("g", g, N);
  fw_print_u32("# M + Cqd + g emulator instructions (SysTick, +-40):", insns);
  return 0;
}
