// Firmware smoke test of the whole controller step: the free copter's HierarchicalController in
// float (firmware/flight_controller.hpp: thesis/ideal 18-DOF model, atan IK, `thesis` reference)
// on a Cortex-M under QEMU (scripts/firmware). One warm-up compute() initialises the set-points and
// the integral; the second call is counted in a fw_insn_begin/end region, after an empty region that
// measures the markers' cost. Every output is printed for ../shared/firmware/check.sh's comparison
// with a host build.
#include "flight_controller.hpp"
#include "fw_io.h"

namespace fw = ttgen::firmware;

static fw::FlightController controller;
static fw::FlightController::BaseReference reference;
static fw::FlightController::Output out;
static float q[18], qd[18];

// noinline, extern "C": the step is a symbol of its own (scripts/firmware reads its size with nm).
extern "C" {
__attribute__((noinline)) void fw_empty() { __asm__ volatile(""); }
__attribute__((noinline)) void fw_controller_step() { controller.compute(reference, q, qd, out); }
}

static void print_all(const char* name, const float* v, int count) {
  char label[24] = {0};
  for (int k = 0; k < count; ++k) {
    int i = 0;
    for (const char* c = name; *c; ++c) label[i++] = *c;
    label[i++] = '[';
    label[i++] = char('0' + k / 10);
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
  if (!controller.configure(fw::flight_controller_config())) return 1;
  fw::flight_test_state(reference, q, qd);
  fw_controller_step();  // warm-up: the first call starts the controller (set-points from q, qd)

  // The region order is what scripts/firmware expects: empty, controller step.
  const uint32_t n_empty = measure(fw_empty);
  const uint32_t n_step = measure(fw_controller_step);

  // Label prefix "ctl" = the measured call (scripts/firmware groups the host comparison by it).
  print_all("ctl.tau", out.tau, 18);
  print_all("ctl.wrench", out.wrench, 6);
  print_all("ctl.thrust", out.thrust, 12);
  print_all("ctl.q_d", out.q_d, 18);
  print_all("ctl.qd_d", out.qd_d, 18);
  print_all("ctl.qdd_d", out.qdd_d, 18);
  fw_print_u32("# empty region emulator instructions (SysTick, +-40):", n_empty);
  fw_print_u32("# controller step emulator instructions (SysTick, +-40):", n_step);
  return 0;
}
