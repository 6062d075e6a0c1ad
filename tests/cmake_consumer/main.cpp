// Prints the gravity torque and the free-fall accelerations of the derived double pendulum at a
// fixed state: the test compares them before and after a parameter change.
#include "double_pendulum_two_links_exact_offset.hpp"
#include "controllers.hpp"  // the installed runtime (ttgen::runtime): compiles outside the source tree

#include <cstdio>

int main() {
  namespace eom = ttgen_generated::double_pendulum_two_links_exact_offset;
  const double q[eom::kSize] = {0.3, -0.2}, qd[eom::kSize] = {0.5, 1.0}, tau[eom::kSize] = {0, 0};
  double M[eom::kSize * eom::kSize], bias[eom::kSize], qdd[eom::kSize];
  eom::dynamics(q, qd, M, bias);
  eom::forward_dynamics(q, qd, tau, qdd);
  std::printf("cpp M00 %.12g bias %.12g %.12g qdd %.12g %.12g\n", M[0], bias[0], bias[1], qdd[0], qdd[1]);
  return 0;
}
