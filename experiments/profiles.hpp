// Units and the reference profile the experiments share (simulate's set-points, compare's
// prescribed trajectories).
#pragma once

#include <cmath>

namespace ttgen::experiments {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;       // rad per degree
constexpr double kRpm = 2.0 * kPi / 60.0;  // rad/s per RPM

// Eq. 3.13 as intended, a rest-to-rest move over [t0, t0 + T] with the cycloid velocity profile:
// the fraction done r = s - sin(2 pi s) / (2 pi), s = (t - t0) / T, and its time derivatives.
// (The printed 3.13 lacks the 1/(2 pi) on the sine; without it r is not a cycloid and r'(0) != 0.)
struct CycloidFraction {
  double r = 0.0, rd = 0.0, rdd = 0.0, jerk = 0.0, snap = 0.0;
};
inline CycloidFraction cycloid(double t, double t0, double T) {
  const double s = (t - t0) / T;
  if (s <= 0.0) return {};
  if (s >= 1.0) return {1.0, 0.0, 0.0, 0.0, 0.0};
  const double a = 2.0 * kPi * s, w = 2.0 * kPi / T;
  return {s - std::sin(a) / (2.0 * kPi), (1.0 - std::cos(a)) / T, w * std::sin(a) / T, w * w * std::cos(a) / T,
          -w * w * w * std::sin(a) / T};
}

// A move to `to` over [t0, t0 + T] with the cycloid profile of eq. 3.13 (cycloid).
struct Move {
  double t0, T, to;
};

}  // namespace ttgen::experiments
