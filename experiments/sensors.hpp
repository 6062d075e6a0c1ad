// The copter's sensors as the simulation sees them: what runtime/state_estimator.hpp is given,
// made from the true state (docs/ESTIMATION.md). One measure() per IMU period gives that period's
// SensorReadings: the IMU sample, the encoders and the ESCs' speeds always, and a motion-capture
// fix when one is delivered (SensorSpec::fix_latency after it was taken).
#pragma once

#include "profiles.hpp"  // kPi, kDeg
#include "state_estimator.hpp"

#include <cmath>
#include <deque>
#include <random>
#include <stdexcept>

namespace ttgen::experiments {

// Datasheet-like figures; each noise is per axis and independent.
struct SensorSpec {
  double rate_hz = 1000.0;  // IMU, encoders and ESC telemetry: one sample each per measure()
  double g0 = 9.80665;      // g_N = [0, 0, -g0] (m/s^2)
  // IMU at the base origin, axes along B: an ICM-42688-P-class MEMS IMU at 1 kHz output rate.
  double gyro_noise_density = 2.8e-3 * kDeg;    // rad/s/sqrt(Hz) (0.0028 dps/sqrt(Hz))
  double gyro_bias_walk = 2e-5;                 // rad/s^2/sqrt(Hz), rate random walk (MEMS-typical)
  double gyro_initial_bias = 0.5 * kDeg;        // rad/s, 1 sigma (zero-rate offset 0.5 dps)
  double accel_noise_density = 70e-6 * 9.80665;  // m/s^2/sqrt(Hz) (70 ug/sqrt(Hz))
  double accel_bias_walk = 1e-3;                 // m/s^3/sqrt(Hz) (MEMS-typical)
  double accel_initial_bias = 20e-3 * 9.80665;   // m/s^2, 1 sigma (zero-g offset 20 mg)
  // Motion capture (a Vicon/OptiTrack-class system) tracking the base: its origin and attitude.
  double fix_hz = 100.0;
  double fix_latency = 0.010;             // s, from the exposure to the copter's receiver
  double fix_position_sigma = 0.5e-3;     // m
  double fix_angle_sigma = 0.1 * kDeg;    // rad, a rotation about each body axis
  // Joint encoders on alpha and beta: a 12-bit magnetic encoder (AS5047P-class); its noise is below
  // one count, so the reading is the quantized angle.
  int encoder_counts = 4096;  // per revolution
  // Propeller speed: the ESC's eRPM telemetry (bidirectional DShot, BLHeli_32/AM32-class) in steps
  // of 100 eRPM of a 14-pole motor (7 pole pairs), with the noise of the commutation timing.
  double propeller_speed_sigma = 1.0;                          // rad/s
  double propeller_speed_step = 100.0 / 7.0 * 2.0 * kPi / 60.0;  // rad/s (1.50)
};

// The estimator's sensor model for sensors of this spec, in the estimator's scalar (its tuning left
// at the defaults).
template <typename T = double>
runtime::EstimatorConfig<T> estimator_config(const SensorSpec& s) {
  runtime::EstimatorConfig<T> c;
  c.dt = static_cast<T>(1.0 / s.rate_hz);
  c.g0 = static_cast<T>(s.g0);
  c.gyro_noise_density = static_cast<T>(s.gyro_noise_density);
  c.gyro_bias_walk = static_cast<T>(s.gyro_bias_walk);
  c.accel_noise_density = static_cast<T>(s.accel_noise_density);
  c.accel_bias_walk = static_cast<T>(s.accel_bias_walk);
  c.fix_position_sigma = static_cast<T>(s.fix_position_sigma);
  c.fix_angle_sigma = static_cast<T>(s.fix_angle_sigma);
  c.initial_gyro_bias_sigma = static_cast<T>(s.gyro_initial_bias);
  c.initial_accel_bias_sigma = static_cast<T>(s.accel_initial_bias);
  return c;
}

template <int NArms>
using Measurements = runtime::SensorReadings<NArms, double>;

// Base = 3 (the spherical copter: q = [psi, theta, phi, arms], the base origin the fixed pivot) or
// 6 (the free copter: q = [x, y, z, psi, theta, phi, arms]). Deterministic for a seed.
template <int Base, int NArms>
class Sensors {
 public:
  static_assert(Base == 3 || Base == 6, "the base: 3 angles or position and angles");
  static constexpr int kSize = Base + 3 * NArms;
  static constexpr int kRot = Base - 3;

  explicit Sensors(const SensorSpec& spec = {}, unsigned seed = 1) : spec_(spec), rng_(seed) {
    const double ratio = spec.rate_hz / spec.fix_hz;
    fix_period_ = std::lround(ratio);
    if (!(spec.rate_hz > 0) || fix_period_ < 1 || std::abs(ratio - static_cast<double>(fix_period_)) > 1e-9)
      throw std::invalid_argument("the sensor rate must be an integer multiple of the fix rate");
    if (!(spec.fix_latency >= 0) || spec.encoder_counts < 1)
      throw std::invalid_argument("the fix latency must be >= 0 and the encoder counts >= 1");
    for (int k = 0; k < 3; ++k) {
      gyro_bias_[k] = spec.gyro_initial_bias * unit_(rng_);
      accel_bias_[k] = Base == 6 ? spec.accel_initial_bias * unit_(rng_) : 0.0;
    }
  }

  // The readings at time t (s, on the grid of rate_hz; one call per period, in order) of the true
  // q, qd (kSize each) and the base's qdd (Base entries: the free copter's first three, the base
  // origin's acceleration in N, are used; the spherical copter's pivot does not accelerate, and
  // qdd_base may be null).
  Measurements<NArms> measure(double t, const double* q, const double* qd, const double* qdd_base) {
    const long tick = std::lround(t * spec_.rate_hz);
    const double dt = 1.0 / spec_.rate_hz;
    Measurements<NArms> m;
    const double psi = q[kRot], theta = q[kRot + 1], phi = q[kRot + 2];
    double R[3][3], q_NB[4];
    runtime::rotation::from_euler(psi, theta, phi, q_NB);
    runtime::rotation::to_matrix(q_NB, R);
    // omega_BN_B = J_w(theta, phi) [psi_dot, theta_dot, phi_dot].
    const double st = std::sin(theta), ct = std::cos(theta), sf = std::sin(phi), cf = std::cos(phi);
    const double* rates = qd + kRot;
    const double omega_BN_B[3] = {-st * rates[0] + rates[2], ct * sf * rates[0] + cf * rates[1],
                                  ct * cf * rates[0] - sf * rates[1]};
    // f_B = R_NB^T (a_N - g_N).
    double a_minus_g_N[3] = {0.0, 0.0, spec_.g0};
    if (Base == 6)
      for (int k = 0; k < 3; ++k) a_minus_g_N[k] += qdd_base[k];
    const double gyro_sigma = spec_.gyro_noise_density / std::sqrt(dt);
    const double accel_sigma = spec_.accel_noise_density / std::sqrt(dt);
    for (int i = 0; i < 3; ++i) {
      double f_B = 0.0;
      for (int j = 0; j < 3; ++j) f_B += R[j][i] * a_minus_g_N[j];
      m.gyro_B[i] = omega_BN_B[i] + gyro_bias_[i] + gyro_sigma * unit_(rng_);
      m.specific_force_B[i] = f_B + accel_bias_[i] + accel_sigma * unit_(rng_);
    }
    for (int k = 0; k < 3; ++k) {
      gyro_bias_[k] += spec_.gyro_bias_walk * std::sqrt(dt) * unit_(rng_);
      if (Base == 6) accel_bias_[k] += spec_.accel_bias_walk * std::sqrt(dt) * unit_(rng_);
    }
    if (tick % fix_period_ == 0) take_fix(tick, q, q_NB);
    if (!pending_.empty() && pending_.front().deliver_tick <= tick) {
      const Fix& f = pending_.front();
      m.fix = true;
      m.fix_age = static_cast<double>(tick - f.taken_tick) * dt;
      for (int k = 0; k < 3; ++k) m.fix_p_N[k] = f.p_N[k];
      for (int k = 0; k < 4; ++k) m.fix_q_NB[k] = f.q_NB[k];
      pending_.pop_front();
    }
    const double count = 2.0 * kPi / spec_.encoder_counts;
    for (int i = 0; i < NArms; ++i) {
      const int a = Base + 3 * i;
      for (int j = 0; j < 2; ++j) m.joint_angle[i][j] = count * std::round(q[a + j] / count);
      const double step = spec_.propeller_speed_step;
      const double speed = qd[a + 2] + spec_.propeller_speed_sigma * unit_(rng_);
      m.propeller_speed[i] = step > 0 ? step * std::round(speed / step) : speed;
    }
    return m;
  }

  // The IMU's current biases (in B): the truth the estimator's are compared with.
  const double* gyro_bias() const { return gyro_bias_; }
  const double* accel_bias() const { return accel_bias_; }

 private:
  struct Fix {
    long taken_tick, deliver_tick;
    double p_N[3], q_NB[4];
  };

  // A fix of the pose now, delivered fix_latency later: the position with white noise, the
  // attitude turned by a small random rotation about the body axes.
  void take_fix(long tick, const double* q, const double* q_NB) {
    Fix f{tick, tick + std::lround(spec_.fix_latency * spec_.rate_hz), {}, {}};
    for (int k = 0; k < 3; ++k) f.p_N[k] = (Base == 6 ? q[k] : 0.0) + spec_.fix_position_sigma * unit_(rng_);
    double noise[3], dq[4];
    for (int k = 0; k < 3; ++k) noise[k] = spec_.fix_angle_sigma * unit_(rng_);
    runtime::rotation::small_rotation(noise, dq);
    runtime::rotation::multiply(q_NB, dq, f.q_NB);
    pending_.push_back(f);
  }

  SensorSpec spec_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  long fix_period_ = 1;
  double gyro_bias_[3] = {}, accel_bias_[3] = {};
  std::deque<Fix> pending_;
};

}  // namespace ttgen::experiments
