// Host side of the spherical copter's attitude experiments: the model file's arm geometry, the
// exact and MuJoCo plants, the experiments and the metrics (attitude.hpp).
#include "attitude.hpp"

#include "mujoco_model.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace ttgen::experiments::attitude {

namespace {

double value_of(const Model& m, const std::string& name, const char* what) {
  const auto it = m.parameter_set.values.find(name);
  if (it == m.parameter_set.values.end())
    throw InputError(m.file + ": parameter_sets." + m.parameter_set.name + ": " + what + " needs parameter '" + name + "'");
  return it->second;
}

double number(const GiNaC::ex& e, const Model& m) {
  const GiNaC::ex v = e.subs(m.parameter_values()).evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(v)) throw std::runtime_error("attitude: a propeller coefficient is not a number");
  return GiNaC::ex_to<GiNaC::numeric>(v).to_double();
}

}  // namespace

Copter copter_from_model(const Model& model) {
  MujocoModel h(model);
  const mjModel* m = h.m;
  mjData* d = h.d;
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = 0.0;
  mj_kinematics(m, d);
  Copter c;
  bool first = true;
  for (const auto& body : model.bodies) {
    if (!body.propeller || body.coordinate < 0) continue;
    const int shaft = body.parent;
    const int arc = shaft >= 0 ? model.bodies[static_cast<size_t>(shaft)].parent : -1;
    if (shaft < 0 || arc < 0 || model.bodies[static_cast<size_t>(shaft)].coordinate < 0 ||
        model.bodies[static_cast<size_t>(arc)].coordinate < 0)
      throw InputError(model.file + ": bodies." + body.name +
                       ": the attitude controller needs each propeller on a tilt joint on a twist joint");
    const auto joint = [&](int b) {
      return mj_name2id(m, mjOBJ_JOINT,
                        model.coordinates[static_cast<size_t>(model.bodies[static_cast<size_t>(b)].coordinate)].name.c_str());
    };
    const int jt = joint(arc), jb = joint(shaft);
    rt::ArmGeometry<double> g{};
    for (int r = 0; r < 3; ++r) {
      g.twist_axis[r] = d->xaxis[3 * jt + r];
      g.tilt_axis[r] = d->xaxis[3 * jb + r];
      g.pivot[r] = d->xanchor[3 * jb + r];
    }
    if (std::abs(rt::linalg::dot3(g.twist_axis, g.tilt_axis)) > 1e-9)
      throw InputError(model.file + ": bodies." + body.name + ": the twist and tilt axes must be perpendicular");
    g.spin = model.coordinates[static_cast<size_t>(body.coordinate)].spin;
    c.arms.push_back(g);
    const double cp = number(body.propeller->thrust, model), ct = number(body.propeller->drag, model);
    if (!first && (cp != c.c_p || ct != c.c_t))
      throw InputError(model.file + ": bodies." + body.name + ": the mapper assumes the same c_p and c_t on every propeller");
    c.c_p = cp;
    c.c_t = ct;
    first = false;
  }
  c.mass = mj_getTotalmass(m);
  c.g0 = -m->opt.gravity[2];
  for (const Coordinate& co : model.coordinates) {
    c.coordinates.push_back(co.name);
    c.torque_limit.push_back(co.torque_limit.empty() ? INFINITY : value_of(model, co.torque_limit, "the torque limit"));
  }
  // The layout the controller indexes: the base's 3 or 6 coordinates first, then per arm (in the
  // propellers' order) its twist, tilt and propeller.
  const std::string where = model.file + ": variants." + model.variant + ": ";
  if (c.arms.empty())
    throw InputError(where + "no propeller on a tilt joint on a twist joint: the hierarchical controller flies twist-tilt arms");
  const int base = base_size(c);
  if (base != 3 && base != 6)
    throw InputError(where + std::to_string(model.size()) + " coordinates for " + std::to_string(c.arms.size()) +
                     " arms: the hierarchical controller needs the base's 3 angles (spherical) or 6 coordinates (free) "
                     "and 3 per arm");
  int arm = 0;
  for (const auto& body : model.bodies) {
    if (!body.propeller || body.coordinate < 0) continue;
    const int shaft = body.parent, arc = model.bodies[static_cast<size_t>(shaft)].parent;
    const int expected[3] = {model.bodies[static_cast<size_t>(arc)].coordinate,
                             model.bodies[static_cast<size_t>(shaft)].coordinate, body.coordinate};
    for (int j = 0; j < 3; ++j)
      if (expected[j] != base + 3 * arm + j)
        throw InputError(where + "coordinate " + std::to_string(base + 3 * arm + j) + " is '" +
                         model.coordinates[static_cast<size_t>(base + 3 * arm + j)].name +
                         "': the hierarchical controller needs each arm's twist, tilt and propeller in a row after the "
                         "base (arm " + std::to_string(arm + 1) + "'s " + (j == 0 ? "twist" : j == 1 ? "tilt" : "propeller") +
                         " is '" + model.coordinates[static_cast<size_t>(expected[j])].name + "')");
    ++arm;
  }
  return c;
}

// ---- Plants ---------------------------------------------------------------------------------

struct MujocoPlant::Impl {
  explicit Impl(const Model& model) : mj(model) {}
  MujocoModel mj;
  std::vector<mjtNum> qfrc;
};

namespace {
// mjcb_control is global: the plant being stepped (one at a time; host-side, single-threaded).
// It is called at every RK4 stage, so the thrust and drag follow the stage's state as in the
// exact plant.
const MujocoModel* g_model = nullptr;
std::vector<mjtNum>* g_qfrc = nullptr;
const double* g_tau = nullptr;
void control_callback(const mjModel* m, mjData* d) {
  if (!g_model || d != g_model->d) return;
  g_model->propeller_forces(g_qfrc->data());
  for (int i = 0; i < m->nv; ++i) d->qfrc_applied[i] = g_tau[i] + (*g_qfrc)[static_cast<size_t>(i)];
}
}  // namespace

MujocoPlant::MujocoPlant(const Model& model, double h) : impl_(std::make_unique<Impl>(model)) {
  impl_->mj.m->opt.integrator = mjINT_RK4;
  impl_->mj.m->opt.timestep = h;
  impl_->qfrc.assign(static_cast<size_t>(impl_->mj.m->nv), 0.0);
}
MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::step(double* q, double* qd, const double* tau, int n, double h) const {
  mjModel* m = impl_->mj.m;
  mjData* d = impl_->mj.d;
  if (h != m->opt.timestep) throw std::logic_error("MujocoPlant: step differs from the construction's");
  if (n != m->nv || n != m->nq) throw std::logic_error("MujocoPlant: the state's size is not the model's");
  for (int i = 0; i < n; ++i) {
    d->qpos[i] = q[i];
    d->qvel[i] = qd[i];
  }
  d->time = 0;
  g_model = &impl_->mj;
  g_qfrc = &impl_->qfrc;
  g_tau = tau;
  mjcb_control = control_callback;
  mj_step(m, d);
  mjcb_control = nullptr;
  g_model = nullptr;
  g_qfrc = nullptr;
  g_tau = nullptr;
  for (int i = 0; i < n; ++i) {
    q[i] = d->qpos[i];
    qd[i] = d->qvel[i];
  }
}

// ---- Experiments ----------------------------------------------------------------------------

const std::vector<std::string>& experiment_names(bool free_base) {
  static const std::vector<std::string> spherical = {"yaw-pitch", "yaw-roll", "roll-90"};
  static const std::vector<std::string> free = {"yaw-pitch", "yaw-roll", "level-square", "roll-90", "payload",
                                                "rotor-failure"};
  return free_base ? free : spherical;
}

Experiment make_experiment(const std::string& name, bool shortened, bool free_base) {
  const auto& names = experiment_names(free_base);
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw std::invalid_argument("unknown experiment '" + name + "'");
  Experiment e;
  e.name = name;
  const int rot = free_base ? 3 : 0;  // the first angle's path
  e.path.resize(static_cast<size_t>(rot + 3));
  const auto path = [&](int k) -> std::vector<Move>& { return e.path[static_cast<size_t>(k)].moves; };
  if (name == "payload" || name == "rotor-failure") {
    // Hover on the spot; the event at 20 s (5 s shortened), 20 s (7 s) to recover from it.
    e.event.t_s = shortened ? 5.0 : 20.0;
    e.duration = e.event.t_s + (shortened ? 7.0 : 20.0);
    if (name == "payload") {
      e.event.payload_fraction = 0.2;
      e.event.payload_r_B[0] = 0.05;  // 5 cm off the centre, in the base's plane
    } else {
      e.event.failed_arm = 0;
    }
    return e;
  }
  if (name == "roll-90") {
    // Through the IK's singularity: at 90 deg roll the weight is along the base's y axis, so arms
    // 2 and 4 (twist axes along y) must tilt to 90 deg, where the twist no longer moves p3.
    const double move = 8.0, hold = 4.0, t1 = 2.0;
    path(rot + 2) = {{t1, move, 90.0 * kDeg}, {t1 + move + hold, move, 0.0}};
    e.duration = t1 + 2 * (move + hold);
    return e;
  }
  const double move = 10.0, hold = 2.5, t1 = 2.5, stage = move + hold;
  e.duration = shortened ? t1 + 2 * stage : 60.0;
  if (name == "level-square") {
    // (0, 0) -> (5, 0) -> (5, 5) -> (0, 5) -> (0, 0) m, one edge per stage.
    const double side = 5.0;
    path(0) = {{t1, move, side}};
    path(1) = {{t1 + stage, move, side}};
    if (!shortened) {
      path(0).push_back({t1 + 2 * stage, move, 0.0});
      path(1).push_back({t1 + 3 * stage, move, 0.0});
    }
    return e;
  }
  const int axis = rot + (name == "yaw-pitch" ? 1 : 2);
  const double tilt = 30.0 * kDeg, half = kPi;
  path(rot) = {{t1, move, half}};
  path(axis) = {{t1 + stage, move, tilt}};
  if (!shortened) {
    path(rot).push_back({t1 + 2 * stage, move, 2.0 * half});
    path(axis).push_back({t1 + 3 * stage, move, 0.0});
  }
  return e;
}

// The RMS of x's content above fc: x less its zero-phase low-pass (a second-order Butterworth run
// forward and backward, each pass started at rest at its first sample), sampled at fs.
double rms_above(const std::vector<double>& x, double fs, double fc) {
  if (x.size() < 2) return 0.0;
  const double K = std::tan(kPi * fc / fs), norm = 1.0 / (1.0 + std::sqrt(2.0) * K + K * K);
  const double b0 = K * K * norm, b1 = 2.0 * b0, a1 = 2.0 * (K * K - 1.0) * norm,
               a2 = (1.0 - std::sqrt(2.0) * K + K * K) * norm;
  std::vector<double> y = x;
  const auto pass = [&](auto begin, auto end) {
    double x1 = *begin, x2 = *begin, y1 = *begin, y2 = *begin;
    for (auto it = begin; it != end; ++it) {
      const double in = *it, out = b0 * in + b1 * x1 + b0 * x2 - a1 * y1 - a2 * y2;
      x2 = x1, x1 = in, y2 = y1, y1 = out;
      *it = out;
    }
  };
  pass(y.begin(), y.end());
  pass(y.rbegin(), y.rend());
  double sq = 0;
  for (size_t k = 0; k < x.size(); ++k) sq += (x[k] - y[k]) * (x[k] - y[k]);
  return std::sqrt(sq / static_cast<double>(x.size()));
}

template <int N>
MetricsN<N> compute_metrics(const std::vector<SampleN<N>>& log, const Copter& c, double controller_hz) {
  const int base = base_size(c), rot = base - 3;
  const auto arm_angle = [base](int i) { return i >= base && (i - base) % 3 != 2; };
  MetricsN<N> m{};
  double sq = 0, rough = 0, position_sq = 0;
  long rough_n = 0;
  const double dt = 1.0 / controller_hz;
  for (size_t k = 0; k < log.size(); ++k) {
    const SampleN<N>& s = log[k];
    double position = 0;
    for (int i = 0; i < rot; ++i) position += (s.q[i] - s.ref[i]) * (s.q[i] - s.ref[i]);
    m.max_position_error = std::max(m.max_position_error, std::sqrt(position));
    position_sq += position;
    if (rot > 0) m.max_z_error = std::max(m.max_z_error, std::abs(s.q[2] - s.ref[2]));
    for (int i = rot; i < base; ++i) {
      const double e = std::abs(s.q[i] - s.ref[i]);
      m.max_attitude_error = std::max(m.max_attitude_error, e);
      sq += e * e;
    }
    for (int i = base; i < N; ++i) {
      if (arm_angle(i)) m.max_arm_error = std::max(m.max_arm_error, std::abs(s.q[i] - s.q_d[i]));
      m.peak_torque[i] = std::max(m.peak_torque[i], std::abs(s.tau_cmd[i]));
      m.peak_torque_applied[i] = std::max(m.peak_torque_applied[i], std::abs(s.tau[i]));
      if (k + 1 < log.size() && std::abs(s.tau_cmd[i]) > c.torque_limit[static_cast<size_t>(i)]) m.saturated_s[i] += dt;
      if (arm_angle(i) && k >= 1 && k + 1 < log.size()) {
        const double dd = (log[k + 1].q_d[i] - 2.0 * s.q_d[i] + log[k - 1].q_d[i]) / (dt * dt);
        rough += dd * dd;
        ++rough_n;
      }
    }
  }
  m.rms_attitude_error = std::sqrt(sq / (3.0 * static_cast<double>(std::max<size_t>(1, log.size()))));
  m.rms_position_error = std::sqrt(position_sq / static_cast<double>(std::max<size_t>(1, log.size())));
  std::vector<double> tau(log.size());
  for (int i = base; i < N; ++i) {
    for (size_t k = 0; k < log.size(); ++k) tau[k] = log[k].tau_cmd[i];
    const double limit = c.torque_limit[static_cast<size_t>(i)];
    m.torque_chatter[i] = std::isfinite(limit) ? rms_above(tau, controller_hz, kChatterHz) / limit : NAN;
  }
  m.setpoint_roughness = std::sqrt(rough / static_cast<double>(std::max<long>(1, rough_n)));
  return m;
}
// Every size of a copter of 2 to 8 arms (attitude_simulate.cpp's).
#define TTGEN_METRICS(N) template MetricsN<N> compute_metrics<N>(const std::vector<SampleN<N>>&, const Copter&, double);
TTGEN_METRICS(9) TTGEN_METRICS(12) TTGEN_METRICS(15) TTGEN_METRICS(18) TTGEN_METRICS(21) TTGEN_METRICS(24)
TTGEN_METRICS(27) TTGEN_METRICS(30)
#undef TTGEN_METRICS

}  // namespace ttgen::experiments::attitude
