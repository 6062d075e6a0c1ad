// What every closed-loop experiment is, whichever copter flies it (the quarter copter's in
// quarter.hpp, the spherical and free copters' in attitude.hpp): a name, a duration and one
// reference path per commanded coordinate, each with its derivatives up to the fourth (the
// `full` references feed jerk and snap forward). The copters add only what their metrics need.
#pragma once

#include "profiles.hpp"

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

namespace ttgen::experiments {

// One coordinate's reference: `initial`, then the moves in turn (a cycloid of eq. 3.13 over
// [t0, t0 + T], holding in between), plus a spinning coordinate's angle: the integral from 0 of
// the rate `spin` + wobble sin(2 pi t / wobble_period_s) (a propeller at a varying speed).
struct Path {
  double initial = 0.0;
  std::vector<Move> moves;
  double spin = 0.0, wobble = 0.0, wobble_period_s = 1.0;

  // v[0..4]: the value and its first four time derivatives at t.
  void derivatives(double t, double v[5]) const {
    v[0] = initial;
    for (int k = 1; k < 5; ++k) v[k] = 0.0;
    for (const Move& m : moves) {
      if (t < m.t0) break;
      const double from = v[0];
      if (t >= m.t0 + m.T) {
        v[0] = m.to;
        continue;
      }
      const CycloidFraction c = cycloid(t, m.t0, m.T);
      const double d = m.to - from;
      v[0] = from + d * c.r;
      v[1] = d * c.rd;
      v[2] = d * c.rdd;
      v[3] = d * c.jerk;
      v[4] = d * c.snap;
      break;
    }
    if (spin == 0.0 && wobble == 0.0) return;
    const double w = 2.0 * kPi / wobble_period_s, s = std::sin(w * t), c = std::cos(w * t);
    v[0] += spin * t + wobble / w * (1.0 - c);
    v[1] += spin + wobble * s;
    v[2] += wobble * w * c;
    v[3] -= wobble * w * w * s;
    v[4] -= wobble * w * w * w * c;
  }
};

namespace detail {
template <class R, class = void>
struct has_jerk : std::false_type {};
template <class R>
struct has_jerk<R, std::void_t<decltype(R{}.qddd[0]), decltype(R{}.qdddd[0])>> : std::true_type {};
}  // namespace detail

// What happens to the plant, and not to the controller's model, during a run: at t_s a point mass
// of payload_fraction of the copter's mass is attached at payload_r_B (base frame), or arm
// failed_arm's propeller stops (no thrust, no drag, no motor torque; the controller is told).
struct Event {
  double t_s = INFINITY;
  double payload_fraction = 0.0, payload_r_B[3] = {0.0, 0.0, 0.0};
  int failed_arm = -1;
};

struct Experiment {
  std::string name;
  double duration = 0.0;  // s
  std::vector<Path> path;  // one per commanded coordinate, in the reference's order
  Event event;             // none by default

  // The reference at t, into any struct with arrays q, qd, qdd (and qddd, qdddd if it has them).
  template <class Reference>
  Reference at(double t) const {
    Reference r{};
    for (size_t k = 0; k < path.size(); ++k) {
      double v[5];
      path[k].derivatives(t, v);
      r.q[k] = v[0], r.qd[k] = v[1], r.qdd[k] = v[2];
      if constexpr (detail::has_jerk<Reference>::value) r.qddd[k] = v[3], r.qdddd[k] = v[4];
    }
    return r;
  }
};

}  // namespace ttgen::experiments
