// The one closed loop every experiment runs (the quarter copter's in quarter.hpp, the spherical and
// free copters' in attitude.hpp): the controller sampled at a fixed rate, its torques clipped at
// the motors' limits and held (zero-order hold) over the plant's integrator steps, each sample
// logged, and the run stopped at the first sample whose state is outside the experiment's envelope
// or not finite. What differs between the copters (the reference, what the controller is given,
// what a sample logs, the envelope) is the caller's `sample` function.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttgen::experiments {

// The rates of a run: the plant's integrator steps per controller sample must be a whole number.
struct LoopRates {
  double plant_hz = 10000.0;      // RK4 step 0.1 ms: the propeller turns 0.03 rad a step
  double controller_hz = 1000.0;  // zero-order hold between samples
  int substeps() const {
    const double ratio = plant_hz / controller_hz;
    const long n = std::lround(ratio);
    if (!(plant_hz > 0) || !(controller_hz > 0) || n < 1 || std::abs(ratio - static_cast<double>(n)) > 1e-9)
      throw std::invalid_argument("the plant rate must be an integer multiple of the controller rate");
    return static_cast<int>(n);
  }
  double step_s() const { return 1.0 / plant_hz; }
};

// One classical RK4 step of qdd = plant.acceleration(q, qd, tau), tau held over the step.
template <class Plant, class V>
void rk4_step(const Plant& plant, V& q, V& qd, const V& tau, double h) {
  const V k1q = qd, k1v = plant.acceleration(q, qd, tau);
  const V k2q = qd + 0.5 * h * k1v, k2v = plant.acceleration(q + 0.5 * h * k1q, k2q, tau);
  const V k3q = qd + 0.5 * h * k2v, k3v = plant.acceleration(q + 0.5 * h * k2q, k3q, tau);
  const V k4q = qd + h * k3v, k4v = plant.acceleration(q + h * k3q, k4q, tau);
  q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

// A plant given by its acceleration, stepped by RK4 (MuJoCo's plant steps itself).
template <class Plant>
struct Rk4 {
  const Plant& plant;
  template <class V>
  void step(V& q, V& qd, const V& tau, double h) const {
    rk4_step(plant, q, qd, tau, h);
  }
};

// A motor's torque at its limit (infinity where it has none), or as commanded.
inline double clip(double tau, double limit, bool saturate = true) {
  return saturate ? std::clamp(tau, -limit, limit) : tau;
}

// Runs samples k = first ... last at t = max(k, 0) / controller_hz (k < 0: a settling phase at the
// reference's start, which `sample` does not log). sample(k, t, q, qd, tau) sets the torques to
// hold, logs what it wants and returns whether the state is inside the envelope (and finite);
// then the plant steps substeps() times with tau held. Returns false when the run stopped at a
// sample outside, true when it reached `last`.
template <class Plant, class V, class Sample>
bool run_closed_loop(const Plant& plant, V& q, V& qd, const LoopRates& rates, long first, long last, Sample&& sample) {
  const int substeps = rates.substeps();
  const double h = rates.step_s();
  for (long k = first; k <= last; ++k) {
    const double t = static_cast<double>(std::max(k, 0L)) / rates.controller_hz;
    V tau = qd;  // sized like the state; sample() sets every entry
    if (!sample(k, t, q, qd, tau)) return false;
    if (k == last) break;
    for (int j = 0; j < substeps; ++j) plant.step(q, qd, tau, h);
  }
  return true;
}

}  // namespace ttgen::experiments
