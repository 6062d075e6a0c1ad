/* The same state through the C99 output with run-time parameters. */
#include "double_pendulum_two_links_exact_offset_runtime.h"

#include <stdio.h>

int main(void) {
  const ttgen_real q[2] = {0.3, -0.2}, qd[2] = {0.5, 1.0}, tau[2] = {0, 0};
  ttgen_real M[4], bias[2], qdd[2];
  const double_pendulum_two_links_exact_offset_runtime_params p = double_pendulum_two_links_exact_offset_runtime_default_params();
  double_pendulum_two_links_exact_offset_runtime_dynamics(q, qd, &p, M, bias);
  double_pendulum_two_links_exact_offset_runtime_forward_dynamics(q, qd, tau, &p, qdd);
  printf("c M00 %.12g bias %.12g %.12g qdd %.12g %.12g\n", M[0], bias[0], bias[1], qdd[0], qdd[1]);
  return 0;
}
