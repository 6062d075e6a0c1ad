// The sensor models (experiments/sensors.hpp) and the state estimator (runtime/state_estimator.hpp)
// on a synthetic truth: the base's position and Z-Y-X angles and the arms' joints as sums of
// sinusoids with exact derivatives, fed through the sensors at their default levels. The measured
// errors are printed; the bounds are ~10x them, and the negative controls (the fix's latency not
// compensated, the encoders differentiated raw) must break the same bounds (docs/ESTIMATION.md).
#include "sensors.hpp"
#include "state_estimator.hpp"

#include "heap_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

namespace rt = ttgen::runtime;
namespace ex = ttgen::experiments;
using ex::kDeg;

constexpr int kArms = 4;
constexpr double kDuration = 20.0;  // s of each run
constexpr double kSettle = 2.0;     // s left out of the errors: the filter's convergence

// The bounds every estimate must meet after kSettle, ~10x the errors FreeCopterTracksTheTruth
// measured (RMS / max: position 0.23 / 0.51 mm, velocity 0.97 / 2.1 mm/s, attitude 0.012 / 0.025
// deg, angle rates 0.0027 / 0.0080 rad/s, arm angles 0.27 / 1.25 mrad, arm rates 0.021 / 0.075
// rad/s, propeller speeds 0.36 / 1.75 rad/s; the gyro bias 1.0e-4 rad/s off at the end).
constexpr double kPositionRms = 2e-3, kPositionMax = 5e-3;                // m
constexpr double kVelocityRms = 1e-2, kVelocityMax = 2e-2;                // m/s
constexpr double kAttitudeRms = 0.1 * kDeg, kAttitudeMax = 0.25 * kDeg;  // rad (Euler coordinates)
constexpr double kAngleRateRms = 0.03, kAngleRateMax = 0.08;              // rad/s
constexpr double kArmAngleRms = 3e-3, kArmAngleMax = 1.2e-2;              // rad
constexpr double kArmRateRms = 0.2, kArmRateMax = 0.75;                   // rad/s
constexpr double kPropellerRms = 3.5, kPropellerMax = 17.5;               // rad/s
constexpr double kGyroBiasError = 1e-3;                                   // rad/s, at the end
constexpr double kAccelBiasError = 2e-2;  // m/s^2, at the end (BiasesConverge measured 1.7e-3)
// The float instantiation's largest differences from the double one, ~10x those measured
// (FloatAgreesWithDouble: 2.4e-6 m, 1.6e-5 m/s, 1.8e-5 rad, 1.0e-5 rad/s; arms 1.2e-7 rad,
// 8.4e-6 rad/s, propellers 6.1e-5 rad/s).
constexpr double kFloatPosition = 3e-5, kFloatVelocity = 2e-4, kFloatAngle = 2e-4, kFloatRate = 1e-4;
constexpr double kFloatArmAngle = 2e-6, kFloatArmRate = 1e-4, kFloatSpeed = 6e-4;

// a sin(w t + phase)
struct Wave {
  double amplitude, omega, phase;
};
// One coordinate of the truth: offset + rate t + its waves, with exact derivatives.
struct Path {
  double offset = 0, rate = 0;
  std::vector<Wave> waves;
  void at(double t, double& x, double& xd, double& xdd) const {
    x = offset + rate * t;
    xd = rate;
    xdd = 0;
    for (const Wave& w : waves) {
      const double s = std::sin(w.omega * t + w.phase), c = std::cos(w.omega * t + w.phase);
      x += w.amplitude * s;
      xd += w.amplitude * w.omega * c;
      xdd -= w.amplitude * w.omega * w.omega * s;
    }
  }
};

template <int Base>
struct Motion {
  static constexpr int kSize = Base + 3 * kArms;
  std::array<Path, kSize> path;
  void at(double t, double* q, double* qd, double* qdd) const {
    for (int k = 0; k < kSize; ++k) path[k].at(t, q[k], qd[k], qdd[k]);
  }
};

// The base turning through more than a full yaw turn (psi is unwrapped), pitching and rolling at
// up to ~0.6 rad/s, the free base moving at up to ~0.6 m/s; the arms swinging at up to ~2 rad/s^2,
// the propellers at +-270 rad/s with 15 rad/s of speed changes.
template <int Base>
Motion<Base> motion() {
  Motion<Base> m;
  if constexpr (Base == 6) {
    m.path[0].waves = {{0.4, 0.7, 0.0}, {0.1, 2.9, 1.0}};
    m.path[1].waves = {{0.3, 0.5, 0.4}, {0.08, 3.7, 0.0}};
    m.path[2].offset = 1.0;
    m.path[2].waves = {{0.2, 0.9, 0.2}};
  }
  constexpr int r = Base - 3;
  m.path[r].rate = 0.4;
  m.path[r].waves = {{0.3, 1.1, 0.0}};
  m.path[r + 1].waves = {{0.3, 0.8, 0.5}, {0.05, 5.0, 0.0}};
  m.path[r + 2].waves = {{0.25, 1.2, 1.0}, {0.05, 6.0, 0.3}};
  for (int i = 0; i < kArms; ++i) {
    const int a = Base + 3 * i;
    m.path[a].waves = {{0.2, 0.9, 1.0 * i}, {0.03, 4.1, 2.0 * i}};
    m.path[a + 1].waves = {{0.35, 1.3, 0.7 * i}, {0.04, 6.3, 1.0 * i}};
    m.path[a + 2].rate = i % 2 == 0 ? 270.0 : -270.0;
    m.path[a + 2].waves = {{15.0 / 2.1, 2.1, 1.0 * i}};
  }
  return m;
}

// The sensors' readings of a run and the truth at each of them.
template <int Base>
struct Recording {
  static constexpr int kSize = Base + 3 * kArms;
  std::vector<ex::Measurements<kArms>> readings;
  std::vector<std::array<double, kSize>> q, qd;
  std::array<double, 3> gyro_bias_end{}, accel_bias_end{};  // the IMU's true biases at the end
  double dt = 0;
};

template <int Base>
Recording<Base> record(const Motion<Base>& truth, const ex::SensorSpec& spec = {}, unsigned seed = 1,
                       double duration = kDuration) {
  Recording<Base> rec;
  ex::Sensors<Base, kArms> sensors(spec, seed);
  rec.dt = 1.0 / spec.rate_hz;
  const long steps = std::lround(duration * spec.rate_hz);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * rec.dt;
    std::array<double, Recording<Base>::kSize> q, qd, qdd;
    truth.at(t, q.data(), qd.data(), qdd.data());
    rec.readings.push_back(sensors.measure(t, q.data(), qd.data(), qdd.data()));
    rec.q.push_back(q);
    rec.qd.push_back(qd);
  }
  for (int k = 0; k < 3; ++k) {
    rec.gyro_bias_end[k] = sensors.gyro_bias()[k];
    rec.accel_bias_end[k] = sensors.accel_bias()[k];
  }
  return rec;
}

template <typename T>
rt::SensorReadings<kArms, T> in_scalar(const ex::Measurements<kArms>& m) {
  rt::SensorReadings<kArms, T> r;
  for (int k = 0; k < 3; ++k) {
    r.gyro_B[k] = static_cast<T>(m.gyro_B[k]);
    r.specific_force_B[k] = static_cast<T>(m.specific_force_B[k]);
    r.fix_p_N[k] = static_cast<T>(m.fix_p_N[k]);
  }
  r.fix = m.fix;
  r.fix_age = static_cast<T>(m.fix_age);
  for (int k = 0; k < 4; ++k) r.fix_q_NB[k] = static_cast<T>(m.fix_q_NB[k]);
  for (int i = 0; i < kArms; ++i) {
    for (int j = 0; j < 2; ++j) r.joint_angle[i][j] = static_cast<T>(m.joint_angle[i][j]);
    r.propeller_speed[i] = static_cast<T>(m.propeller_speed[i]);
  }
  return r;
}

struct Stat {
  double sum2 = 0, max = 0;
  long n = 0;
  void add(double e) {
    sum2 += e * e;
    max = std::max(max, std::abs(e));
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0; }
};

double norm3(const double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// What the estimator gave at each reading of a recording (zeros before the first fix starts it).
template <int Base>
struct Estimates {
  static constexpr int kSize = Base + 3 * kArms;
  std::vector<std::array<double, kSize>> q, qd;
  std::vector<std::array<double, 3>> gyro_bias;
  std::array<double, 3> accel_bias_end{};
};

// The estimator in scalar T over a recording, `tamper` applied to each reading first (the
// negative controls).
template <int Base, typename T = double, class Tamper>
Estimates<Base> replay(const Recording<Base>& rec, Tamper tamper) {
  constexpr int N = Recording<Base>::kSize;
  rt::StateEstimator<Base, kArms, T> est;
  est.configure(ex::estimator_config<T>({}));
  Estimates<Base> out;
  for (const ex::Measurements<kArms>& reading : rec.readings) {
    ex::Measurements<kArms> m = reading;
    tamper(m);
    const rt::SensorReadings<kArms, T> r = in_scalar<T>(m);
    if (est.initialized()) est.step(r);
    else est.initialize(r);
    T q[N] = {}, qd[N] = {};
    if (est.initialized()) est.estimate(q, qd);
    std::array<double, N> qe, qde;
    for (int i = 0; i < N; ++i) {
      qe[i] = static_cast<double>(q[i]);
      qde[i] = static_cast<double>(qd[i]);
    }
    out.q.push_back(qe);
    out.qd.push_back(qde);
    out.gyro_bias.push_back({static_cast<double>(est.gyro_bias()[0]), static_cast<double>(est.gyro_bias()[1]),
                             static_cast<double>(est.gyro_bias()[2])});
  }
  for (int k = 0; k < 3; ++k) out.accel_bias_end[k] = static_cast<double>(est.accel_bias()[k]);
  return out;
}

const auto kUntouched = [](ex::Measurements<kArms>&) {};

// The errors after kSettle: norms of the base's position, velocity, Euler-coordinate and
// Euler-rate errors, per joint and propeller for the arms.
struct Errors {
  Stat position, velocity, attitude, angle_rate, arm_angle, arm_rate, propeller_speed;
  double gyro_bias = 0;  // |b_g estimate - b_g| at the end (rad/s)

  void print(const char* what, bool free_base) const {
    std::printf("%s (RMS / max after %.0f s):\n", what, kSettle);
    if (free_base)
      std::printf("  position %.3g / %.3g mm, velocity %.3g / %.3g mm/s\n", 1e3 * position.rms(), 1e3 * position.max,
                  1e3 * velocity.rms(), 1e3 * velocity.max);
    std::printf("  attitude %.3g / %.3g deg, angle rates %.3g / %.3g rad/s\n", attitude.rms() / kDeg,
                attitude.max / kDeg, angle_rate.rms(), angle_rate.max);
    std::printf("  arm angles %.3g / %.3g mrad, arm rates %.3g / %.3g rad/s, propeller speeds %.3g / %.3g rad/s\n",
                1e3 * arm_angle.rms(), 1e3 * arm_angle.max, arm_rate.rms(), arm_rate.max, propeller_speed.rms(),
                propeller_speed.max);
    std::printf("  gyro bias error at the end %.3g rad/s\n", gyro_bias);
  }
  bool base_within_bounds(bool free_base) const {
    const bool angles = attitude.rms() < kAttitudeRms && attitude.max < kAttitudeMax &&
                        angle_rate.rms() < kAngleRateRms && angle_rate.max < kAngleRateMax;
    return angles && (!free_base || (position.rms() < kPositionRms && position.max < kPositionMax &&
                                     velocity.rms() < kVelocityRms && velocity.max < kVelocityMax));
  }
  bool arms_within_bounds() const {
    return arm_angle.rms() < kArmAngleRms && arm_angle.max < kArmAngleMax && arm_rate.rms() < kArmRateRms &&
           arm_rate.max < kArmRateMax && propeller_speed.rms() < kPropellerRms && propeller_speed.max < kPropellerMax;
  }
};

template <int Base>
Errors errors_of(const Recording<Base>& rec, const Estimates<Base>& est) {
  constexpr int r = Base - 3;
  Errors e;
  for (size_t k = 0; k < rec.q.size(); ++k) {
    if (static_cast<double>(k) * rec.dt < kSettle) continue;
    const auto &q = rec.q[k], &qd = rec.qd[k], &qe = est.q[k], &qde = est.qd[k];
    double dp[3], dv[3], da[3], dr[3];
    for (int i = 0; i < 3; ++i) {
      dp[i] = Base == 6 ? qe[i] - q[i] : 0.0;
      dv[i] = Base == 6 ? qde[i] - qd[i] : 0.0;
      da[i] = qe[r + i] - q[r + i];
      dr[i] = qde[r + i] - qd[r + i];
    }
    e.position.add(norm3(dp));
    e.velocity.add(norm3(dv));
    e.attitude.add(norm3(da));
    e.angle_rate.add(norm3(dr));
    for (int i = 0; i < kArms; ++i) {
      const int a = Base + 3 * i;
      for (int j = 0; j < 2; ++j) {
        e.arm_angle.add(qe[a + j] - q[a + j]);
        e.arm_rate.add(qde[a + j] - qd[a + j]);
      }
      e.propeller_speed.add(qde[a + 2] - qd[a + 2]);
    }
  }
  double db[3];
  for (int i = 0; i < 3; ++i) db[i] = est.gyro_bias.back()[i] - rec.gyro_bias_end[i];
  e.gyro_bias = norm3(db);
  return e;
}

// One recording of each copter, shared by the tests (the default sensors, seed 1).
const Recording<6>& free_recording() {
  static const Recording<6> rec = record(motion<6>());
  return rec;
}
const Recording<3>& spherical_recording() {
  static const Recording<3> rec = record(motion<3>());
  return rec;
}

// ---- Sensors ------------------------------------------------------------------------------------

// R_NB = Rz(psi) Ry(theta) Rx(phi) as the product of the three matrices.
void euler_matrix(double psi, double theta, double phi, double (&R)[3][3]) {
  const double z[3][3] = {{std::cos(psi), -std::sin(psi), 0}, {std::sin(psi), std::cos(psi), 0}, {0, 0, 1}};
  const double y[3][3] = {{std::cos(theta), 0, std::sin(theta)}, {0, 1, 0}, {-std::sin(theta), 0, std::cos(theta)}};
  const double x[3][3] = {{1, 0, 0}, {0, std::cos(phi), -std::sin(phi)}, {0, std::sin(phi), std::cos(phi)}};
  double zy[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) zy[i][j] += z[i][k] * y[k][j];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[i][j] = 0;
      for (int k = 0; k < 3; ++k) R[i][j] += zy[i][k] * x[k][j];
    }
}

// Without noise and biases: the gyro is omega_BN_B (checked against [omega]x = R^T dR/dt by central
// differences), the accelerometer R_NB^T (a_N - g_N), the fix the pose 10 ms before it arrives,
// the encoders the angle within half a count, the ESC the speed.
TEST(Sensors, NoiseFreeReadingsAreTheTruth) {
  ex::SensorSpec spec;
  spec.gyro_noise_density = spec.gyro_bias_walk = spec.gyro_initial_bias = 0;
  spec.accel_noise_density = spec.accel_bias_walk = spec.accel_initial_bias = 0;
  spec.fix_position_sigma = spec.fix_angle_sigma = 0;
  spec.propeller_speed_sigma = spec.propeller_speed_step = 0;
  const Motion<6> truth = motion<6>();
  ex::Sensors<6, kArms> sensors(spec);
  constexpr int N = Motion<6>::kSize;
  const double dt = 1e-3, h = 1e-5, count = 2 * ex::kPi / spec.encoder_counts;
  int fixes = 0;
  double worst_gyro = 0, worst_force = 0, worst_fix = 0, worst_encoder = 0;
  for (long k = 0; k <= 2000; ++k) {
    const double t = static_cast<double>(k) * dt;
    double q[N], qd[N], qdd[N];
    truth.at(t, q, qd, qdd);
    const ex::Measurements<kArms> m = sensors.measure(t, q, qd, qdd);
    double R[3][3], Rm[3][3], Rp[3][3], qm[N], qp[N], unused[N];
    euler_matrix(q[3], q[4], q[5], R);
    truth.at(t - h, qm, unused, unused);
    truth.at(t + h, qp, unused, unused);
    euler_matrix(qm[3], qm[4], qm[5], Rm);
    euler_matrix(qp[3], qp[4], qp[5], Rp);
    double W[3][3] = {};  // R^T dR/dt = [omega_BN_B]x
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) W[i][j] += R[l][i] * (Rp[l][j] - Rm[l][j]) / (2 * h);
    const double omega[3] = {W[2][1], W[0][2], W[1][0]};
    const double a_minus_g[3] = {qdd[0], qdd[1], qdd[2] + spec.g0};
    for (int i = 0; i < 3; ++i) {
      worst_gyro = std::max(worst_gyro, std::abs(m.gyro_B[i] - omega[i]));
      const double f = R[0][i] * a_minus_g[0] + R[1][i] * a_minus_g[1] + R[2][i] * a_minus_g[2];
      worst_force = std::max(worst_force, std::abs(m.specific_force_B[i] - f));
    }
    EXPECT_EQ(m.fix, k >= 10 && k % 10 == 0) << "tick " << k;
    if (m.fix) {
      ++fixes;
      EXPECT_NEAR(m.fix_age, 0.010, 1e-12);
      double then[N], Rf[3][3];
      truth.at(t - 0.010, then, unused, unused);
      euler_matrix(then[3], then[4], then[5], R);
      rt::rotation::to_matrix(m.fix_q_NB, Rf);
      for (int i = 0; i < 3; ++i) {
        worst_fix = std::max(worst_fix, std::abs(m.fix_p_N[i] - then[i]));
        for (int j = 0; j < 3; ++j) worst_fix = std::max(worst_fix, std::abs(Rf[i][j] - R[i][j]));
      }
    }
    for (int i = 0; i < kArms; ++i) {
      const int a = 6 + 3 * i;
      for (int j = 0; j < 2; ++j) {
        const double c = m.joint_angle[i][j] / count;
        EXPECT_NEAR(c, std::round(c), 1e-6) << "on the encoder's grid";
        worst_encoder = std::max(worst_encoder, std::abs(m.joint_angle[i][j] - q[a + j]));
      }
      EXPECT_EQ(m.propeller_speed[i], qd[a + 2]);
    }
  }
  std::printf("noise-free sensors over 2 s: gyro %.2e rad/s, specific force %.2e m/s^2, fix %.2e, encoder %.3g counts\n",
              worst_gyro, worst_force, worst_fix, worst_encoder / count);
  EXPECT_EQ(fixes, 200);
  EXPECT_LT(worst_gyro, 1e-8);
  EXPECT_LT(worst_force, 1e-12);
  EXPECT_LT(worst_fix, 1e-12);
  EXPECT_LE(worst_encoder, 0.5 * count * (1 + 1e-9));
}

TEST(Sensors, DeterministicForASeed) {
  const Motion<6> truth = motion<6>();
  const auto a = record(truth, {}, 7, 0.5), b = record(truth, {}, 7, 0.5), c = record(truth, {}, 8, 0.5);
  bool same = true, other = false;
  for (size_t k = 0; k < a.readings.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      same = same && a.readings[k].gyro_B[i] == b.readings[k].gyro_B[i] &&
             a.readings[k].specific_force_B[i] == b.readings[k].specific_force_B[i] &&
             a.readings[k].fix_p_N[i] == b.readings[k].fix_p_N[i];
      other = other || a.readings[k].gyro_B[i] != c.readings[k].gyro_B[i];
    }
    for (int i = 0; i < kArms; ++i) same = same && a.readings[k].propeller_speed[i] == b.readings[k].propeller_speed[i];
  }
  EXPECT_TRUE(same) << "the same seed gives the same readings";
  EXPECT_TRUE(other) << "another seed gives other readings";
}

// ---- Estimator ----------------------------------------------------------------------------------

TEST(Estimator, FreeCopterTracksTheTruth) {
  const Recording<6>& rec = free_recording();
  const Errors e = errors_of(rec, replay<6>(rec, kUntouched));
  e.print("free copter, default sensors", true);
  EXPECT_TRUE(e.base_within_bounds(true));
  EXPECT_TRUE(e.arms_within_bounds());
  EXPECT_LT(e.position.rms(), kPositionRms);
  EXPECT_LT(e.position.max, kPositionMax);
  EXPECT_LT(e.velocity.rms(), kVelocityRms);
  EXPECT_LT(e.velocity.max, kVelocityMax);
  EXPECT_LT(e.attitude.rms(), kAttitudeRms);
  EXPECT_LT(e.attitude.max, kAttitudeMax);
  EXPECT_LT(e.angle_rate.rms(), kAngleRateRms);
  EXPECT_LT(e.angle_rate.max, kAngleRateMax);
  EXPECT_LT(e.arm_angle.rms(), kArmAngleRms);
  EXPECT_LT(e.arm_angle.max, kArmAngleMax);
  EXPECT_LT(e.arm_rate.rms(), kArmRateRms);
  EXPECT_LT(e.arm_rate.max, kArmRateMax);
  EXPECT_LT(e.propeller_speed.rms(), kPropellerRms);
  EXPECT_LT(e.propeller_speed.max, kPropellerMax);
}

// The bias estimates from 0 towards the IMU's (gyro 0.5 deg/s, accelerometer 20 mg per axis, both
// drifting): at the end far below the biases themselves and within kGyroBiasError, kAccelBiasError.
TEST(Estimator, BiasesConverge) {
  const Recording<6>& rec = free_recording();
  const Estimates<6> est = replay<6>(rec, kUntouched);
  const Errors e = errors_of(rec, est);
  const double gyro = norm3(rec.gyro_bias_end.data()), accel = norm3(rec.accel_bias_end.data());
  double gyro_at_1s[3], accel_error[3];
  for (int i = 0; i < 3; ++i) {
    gyro_at_1s[i] = est.gyro_bias[1000][i] - rec.gyro_bias_end[i];
    accel_error[i] = est.accel_bias_end[i] - rec.accel_bias_end[i];
  }
  std::printf("gyro bias |b| %.3g rad/s; the estimate's error after 1 s %.3g, at %.0f s %.3g rad/s\n", gyro,
              norm3(gyro_at_1s), kDuration, e.gyro_bias);
  std::printf("accelerometer bias |b| %.3g m/s^2; the estimate's error at %.0f s %.3g m/s^2\n", accel, kDuration,
              norm3(accel_error));
  EXPECT_LT(e.gyro_bias, kGyroBiasError);
  EXPECT_LT(e.gyro_bias, 0.1 * gyro);
  EXPECT_LT(e.gyro_bias, norm3(gyro_at_1s));
  EXPECT_LT(norm3(accel_error), kAccelBiasError);
  EXPECT_LT(norm3(accel_error), 0.1 * accel);
}

// The negative control: the fix taken as current (its age 0) though it is 10 ms old, on the same
// motion (~0.6 m/s, ~0.6 rad/s): the position and attitude lag break the bounds.
TEST(Estimator, UncompensatedLatencyBreaksTheBounds) {
  const Recording<6>& rec = free_recording();
  const Errors e = errors_of(rec, replay<6>(rec, [](ex::Measurements<kArms>& m) { m.fix_age = 0; }));
  e.print("free copter, the fix's 10 ms latency not compensated", true);
  EXPECT_FALSE(e.base_within_bounds(true));
  EXPECT_GT(e.attitude.rms(), kAttitudeRms);
  EXPECT_GT(e.position.rms(), kPositionRms);
}

// The negative control: the encoders differentiated over one period (what the trackers replace).
TEST(Estimator, RawEncoderRatesAreFarNoisier) {
  const Recording<6>& rec = free_recording();
  const Errors tracked = errors_of(rec, replay<6>(rec, kUntouched));
  Stat raw;
  for (size_t k = 1; k < rec.readings.size(); ++k) {
    if (static_cast<double>(k) * rec.dt < kSettle) continue;
    for (int i = 0; i < kArms; ++i)
      for (int j = 0; j < 2; ++j) {
        const double rate = (rec.readings[k].joint_angle[i][j] - rec.readings[k - 1].joint_angle[i][j]) / rec.dt;
        raw.add(rate - rec.qd[k][6 + 3 * i + j]);
      }
  }
  std::printf("arm rates: tracked %.3g / %.3g rad/s, raw differences %.3g / %.3g rad/s (RMS / max)\n",
              tracked.arm_rate.rms(), tracked.arm_rate.max, raw.rms(), raw.max);
  EXPECT_GT(raw.rms(), kArmRateRms);
  EXPECT_GT(raw.max, kArmRateMax);
  EXPECT_GT(raw.rms(), 10 * tracked.arm_rate.rms());
}

// The spherical copter (3-coordinate base, the IMU at the pivot) on the same attitude motion.
TEST(Estimator, SphericalCopterTracksTheTruth) {
  const Recording<3>& rec = spherical_recording();
  const Errors e = errors_of(rec, replay<3>(rec, kUntouched));
  e.print("spherical copter, default sensors", false);
  EXPECT_LT(e.attitude.rms(), kAttitudeRms);
  EXPECT_LT(e.attitude.max, kAttitudeMax);
  EXPECT_LT(e.angle_rate.rms(), kAngleRateRms);
  EXPECT_LT(e.angle_rate.max, kAngleRateMax);
  EXPECT_TRUE(e.arms_within_bounds());
  EXPECT_LT(e.gyro_bias, kGyroBiasError);
}

// The float instantiation against the double one on the same readings: the largest differences of
// each kind of output over the run (after kSettle).
template <int Base>
void expect_float_agrees(const Recording<Base>& rec, const char* what) {
  constexpr int r = Base - 3;
  const Estimates<Base> d = replay<Base, double>(rec, kUntouched), f = replay<Base, float>(rec, kUntouched);
  double position = 0, velocity = 0, angle = 0, rate = 0, arm = 0, arm_rate = 0, speed = 0;
  for (size_t k = 0; k < rec.q.size(); ++k) {
    if (static_cast<double>(k) * rec.dt < kSettle) continue;
    for (int i = 0; i < r; ++i) {
      position = std::max(position, std::abs(f.q[k][i] - d.q[k][i]));
      velocity = std::max(velocity, std::abs(f.qd[k][i] - d.qd[k][i]));
    }
    for (int i = r; i < Base; ++i) {
      angle = std::max(angle, std::abs(f.q[k][i] - d.q[k][i]));
      rate = std::max(rate, std::abs(f.qd[k][i] - d.qd[k][i]));
    }
    for (int i = 0; i < kArms; ++i) {
      const int a = Base + 3 * i;
      for (int j = 0; j < 2; ++j) {
        arm = std::max(arm, std::abs(f.q[k][a + j] - d.q[k][a + j]));
        arm_rate = std::max(arm_rate, std::abs(f.qd[k][a + j] - d.qd[k][a + j]));
      }
      speed = std::max(speed, std::abs(f.qd[k][a + 2] - d.qd[k][a + 2]));
    }
  }
  std::printf("%s, float vs double (max): position %.3g m, velocity %.3g m/s, angles %.3g rad, angle rates %.3g "
              "rad/s, arm angles %.3g rad, arm rates %.3g rad/s, propeller speeds %.3g rad/s\n",
              what, position, velocity, angle, rate, arm, arm_rate, speed);
  EXPECT_LT(position, kFloatPosition);
  EXPECT_LT(velocity, kFloatVelocity);
  EXPECT_LT(angle, kFloatAngle);
  EXPECT_LT(rate, kFloatRate);
  EXPECT_LT(arm, kFloatArmAngle);
  EXPECT_LT(arm_rate, kFloatArmRate);
  EXPECT_LT(speed, kFloatSpeed);
}

TEST(Estimator, FloatAgreesWithDouble) {
  expect_float_agrees(free_recording(), "free copter");
  expect_float_agrees(spherical_recording(), "spherical copter");
}

TEST(Estimator, DeterministicForASeed) {
  const Recording<6> a = record(motion<6>(), {}, 3, 1.0), b = record(motion<6>(), {}, 3, 1.0);
  const Estimates<6> ea = replay<6>(a, kUntouched), eb = replay<6>(b, kUntouched);
  EXPECT_TRUE(ea.q == eb.q && ea.qd == eb.qd) << "the same seed gives the same estimates, bit for bit";
}

// Starting needs a fix; a fix older than the pose history is dropped and changes nothing.
TEST(Estimator, StartsFromAFixAndDropsStaleOnes) {
  const Recording<6>& rec = free_recording();
  rt::StateEstimator<6, kArms> est, twin;
  est.configure(ex::estimator_config({}));
  EXPECT_FALSE(est.initialize(rec.readings[0])) << "no fix at the first reading";
  EXPECT_FALSE(est.initialized());
  ASSERT_TRUE(rec.readings[10].fix);
  ASSERT_TRUE(est.initialize(rec.readings[10]));
  for (size_t k = 11; k < 40; ++k) est.step(rec.readings[k]);
  twin = est;
  ex::Measurements<kArms> stale = rec.readings[40];
  ASSERT_TRUE(stale.fix);
  stale.fix_age = rt::StateEstimator<6, kArms>::kHistory * 1e-3;
  ex::Measurements<kArms> no_fix = stale;
  no_fix.fix = false;
  est.step(stale);
  twin.step(no_fix);
  constexpr int N = Motion<6>::kSize;
  double q[N], qd[N], tq[N], tqd[N];
  est.estimate(q, qd);
  twin.estimate(tq, tqd);
  EXPECT_EQ(est.dropped_fixes(), 1);
  EXPECT_EQ(std::memcmp(q, tq, sizeof q), 0);
  EXPECT_EQ(std::memcmp(qd, tqd, sizeof qd), 0);
}

TEST(Estimator, DoesNotAllocate) {
  const Recording<6>& rec = free_recording();
  const Recording<3>& sph = spherical_recording();
  std::vector<rt::SensorReadings<kArms, float>> as_float;
  for (size_t k = 0; k < 2000; ++k) as_float.push_back(in_scalar<float>(rec.readings[k]));
  rt::StateEstimator<6, kArms> free_d;
  rt::StateEstimator<3, kArms> spherical_d;
  rt::StateEstimator<6, kArms, float> free_f;
  free_d.configure(ex::estimator_config({}));
  spherical_d.configure(ex::estimator_config({}));
  free_f.configure(ex::estimator_config<float>({}));
  double q[18], qd[18];
  float qf[18], qdf[18];
  const long before = g_allocations.load();
  for (size_t k = 10; k < 2000; ++k) {
    if (k == 10) {
      free_d.initialize(rec.readings[k]);
      spherical_d.initialize(sph.readings[k]);
      free_f.initialize(as_float[k]);
      continue;
    }
    free_d.step(rec.readings[k]);
    spherical_d.step(sph.readings[k]);
    free_f.step(as_float[k]);
    free_d.estimate(q, qd);
    spherical_d.estimate(q, qd);
    free_f.estimate(qf, qdf);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(q[0]) && std::isfinite(qf[0]));
}

}  // namespace
