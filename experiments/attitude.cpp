// Host side of the spherical copter's attitude experiments: the model file's arm geometry, the
// exact and MuJoCo plants, the experiments and the metrics (attitude.hpp).
#include "attitude.hpp"

#include "mjcf.hpp"

#include <mujoco/mujoco.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace ttgen::experiments::attitude {

namespace {

struct MjHandle {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  ~MjHandle() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

void quiet_warning(const char* message) { std::fprintf(stderr, "ttgen: note: MuJoCo: %s\n", message); }

void load(const Model& model, MjHandle& h) {
  const std::string xml = to_mjcf(model);
  const char* tmp = std::getenv("TMPDIR");
  std::string path = std::string(tmp && *tmp ? tmp : "/tmp") + "/ttgen_attitude_XXXXXX";
  std::vector<char> buf(path.begin(), path.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) throw std::runtime_error("attitude: cannot create a temporary file for the MJCF");
  ::close(fd);
  path = buf.data();
  const std::string xml_path = path + ".xml";
  std::ofstream(xml_path) << xml;
  mju_user_warning = quiet_warning;
  char error[1000] = "";
  h.m = mj_loadXML(xml_path.c_str(), nullptr, error, sizeof error);
  std::remove(xml_path.c_str());
  std::remove(path.c_str());
  if (!h.m) throw std::runtime_error(std::string("attitude: MuJoCo cannot load the MJCF: ") + error);
  h.d = mj_makeData(h.m);
  if (h.m->nq != model.size() || h.m->nv != model.size())
    throw std::runtime_error("attitude: the MJCF's coordinates are not the model's");
  for (int i = 0; i < model.size(); ++i) {
    const int j = mj_name2id(h.m, mjOBJ_JOINT, model.coordinates[static_cast<size_t>(i)].name.c_str());
    if (j < 0 || h.m->jnt_qposadr[j] != i || h.m->jnt_dofadr[j] != i)
      throw std::runtime_error("attitude: MJCF joint order differs from the model's");
  }
}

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

struct Prop {
  int body, site, dof;
  double c_p, c_t;
};

std::vector<Prop> propellers(const Model& model, const mjModel* m) {
  std::vector<Prop> props;
  for (const auto& body : model.bodies) {
    if (!body.propeller || body.coordinate < 0) continue;
    Prop p;
    p.body = mj_name2id(m, mjOBJ_BODY, body.name.c_str());
    p.site = mj_name2id(m, mjOBJ_SITE, ("hub_" + body.name).c_str());
    const int j = mj_name2id(m, mjOBJ_JOINT, model.coordinates[static_cast<size_t>(body.coordinate)].name.c_str());
    if (p.body < 0 || p.site < 0 || j < 0) throw std::runtime_error("attitude: propeller " + body.name + " missing in the MJCF");
    p.dof = m->jnt_dofadr[j];
    p.c_p = number(body.propeller->thrust, model);
    p.c_t = number(body.propeller->drag, model);
    props.push_back(p);
  }
  return props;
}

// qfrc += generalized force of every propeller's thrust and drag at d's current kinematics.
void add_propeller_forces(const mjModel* m, mjData* d, const std::vector<Prop>& props, mjtNum* qfrc) {
  for (const Prop& p : props) {
    const double gd = d->qvel[p.dof];
    const int joint = m->dof_jntid[p.dof];
    const mjtNum* axis = d->xaxis + 3 * joint;
    mjtNum force[3], torque[3], point[3];
    for (int r = 0; r < 3; ++r) {
      force[r] = p.c_p * gd * gd * axis[r];
      torque[r] = -p.c_t * gd * std::abs(gd) * axis[r];
      point[r] = d->site_xpos[3 * p.site + r];
    }
    mj_applyFT(m, d, force, torque, point, p.body, qfrc);
  }
}

}  // namespace

Copter copter_from_model(const Model& model) {
  MjHandle h;
  load(model, h);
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
  return c;
}

// ---- Plants ---------------------------------------------------------------------------------

Vec ExactPlant::acceleration(const Vec& q, const Vec& qd, const Vec& tau) {
  Eigen::Matrix<double, kN, kN, Eigen::RowMajor> M;
  Vec cqd, f, d, g;
  PlantModel::mass_matrix(q.data(), qd.data(), M.data());
  PlantModel::coriolis_times_qd(q.data(), qd.data(), cqd.data());
  PlantModel::thrust(q.data(), qd.data(), f.data());
  PlantModel::drag(q.data(), qd.data(), d.data());
  PlantModel::gravity(q.data(), qd.data(), g.data());
  return M.llt().solve(tau - cqd - f - d - g);
}

void ExactPlant::step(Vec& q, Vec& qd, const Vec& tau, double h) const {
  const Vec k1q = qd, k1v = acceleration(q, qd, tau);
  const Vec k2q = qd + 0.5 * h * k1v, k2v = acceleration(q + 0.5 * h * k1q, k2q, tau);
  const Vec k3q = qd + 0.5 * h * k2v, k3v = acceleration(q + 0.5 * h * k2q, k3q, tau);
  const Vec k4q = qd + h * k3v, k4v = acceleration(q + h * k3q, k4q, tau);
  q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

struct MujocoPlant::Impl {
  MjHandle h;
  std::vector<Prop> props;
  mutable Vec tau = Vec::Zero();
};

namespace {
// mjcb_control is global: the plant being stepped (one at a time; host-side, single-threaded).
std::vector<Prop> const* g_props = nullptr;
const Vec* g_tau = nullptr;
void control_callback(const mjModel* m, mjData* d) {
  if (!g_props) return;
  for (int i = 0; i < m->nv; ++i) d->qfrc_applied[i] = (*g_tau)(i);
  add_propeller_forces(m, d, *g_props, d->qfrc_applied);
}
}  // namespace

MujocoPlant::MujocoPlant(const Model& model, double h) : impl_(std::make_unique<Impl>()) {
  load(model, impl_->h);
  impl_->h.m->opt.integrator = mjINT_RK4;
  impl_->h.m->opt.timestep = h;
  impl_->props = propellers(model, impl_->h.m);
}
MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::step(Vec& q, Vec& qd, const Vec& tau, double h) const {
  mjModel* m = impl_->h.m;
  mjData* d = impl_->h.d;
  if (h != m->opt.timestep) throw std::logic_error("MujocoPlant: step differs from the construction's");
  for (int i = 0; i < kN; ++i) {
    d->qpos[i] = q(i);
    d->qvel[i] = qd(i);
  }
  d->time = 0;
  g_props = &impl_->props;
  g_tau = &tau;
  mjcb_control = control_callback;
  mj_step(m, d);
  mjcb_control = nullptr;
  g_props = nullptr;
  g_tau = nullptr;
  for (int i = 0; i < kN; ++i) {
    q(i) = d->qpos[i];
    qd(i) = d->qvel[i];
  }
}

// ---- Experiments ----------------------------------------------------------------------------

Controller<>::BaseReference Experiment::at(double t) const {
  Controller<>::BaseReference r;
  for (int k = 0; k < 3; ++k) {
    path[k].eval(t, r.q[k], r.qd[k], r.qdd[k]);
  }
  return r;
}

const std::vector<std::string>& experiment_names() {
  static const std::vector<std::string> n = {"yaw-pitch", "yaw-roll"};
  return n;
}

Experiment make_experiment(const std::string& name, bool shortened) {
  Experiment e;
  e.name = name;
  const int axis = name == "yaw-pitch" ? 1 : name == "yaw-roll" ? 2 : -1;
  if (axis < 0) throw std::invalid_argument("unknown experiment '" + name + "'");
  const double move = 8.0, hold = 4.0, t1 = 2.0, stage = move + hold;
  const double tilt = 30.0 * sim::kDeg, half = sim::kPi;
  e.path[0].moves = {{t1, move, half}};
  e.path[axis].moves = {{t1 + stage, move, tilt}};
  if (shortened) {
    e.duration = t1 + 2 * stage;
  } else {
    e.path[0].moves.push_back({t1 + 2 * stage, move, 2.0 * half});
    e.path[axis].moves.push_back({t1 + 3 * stage, move, 0.0});
    e.duration = 60.0;
  }
  return e;
}

void initial_state(const Copter& c, Vec& q, Vec& qd) {
  q.setZero();
  qd.setZero();
  const double n = static_cast<double>(c.arms.size());
  const double hover = std::sqrt(c.mass * c.g0 / (n * c.c_p));
  for (size_t i = 0; i < c.arms.size(); ++i) qd(static_cast<int>(5 + 3 * i)) = c.arms[i].spin * hover;
}

Metrics compute_metrics(const std::vector<Sample>& log, const Copter& c, double controller_hz) {
  Metrics m{};
  double sq = 0, rough = 0;
  long rough_n = 0;
  const double dt = 1.0 / controller_hz;
  for (size_t k = 0; k < log.size(); ++k) {
    const Sample& s = log[k];
    for (int i = 0; i < 3; ++i) {
      const double e = std::abs(s.q[i] - s.ref[i]);
      m.max_attitude_error = std::max(m.max_attitude_error, e);
      sq += e * e;
    }
    for (int i = 3; i < kN; ++i) {
      if (i % 3 != 2) m.max_arm_error = std::max(m.max_arm_error, std::abs(s.q[i] - s.q_d[i]));
      m.peak_torque[i] = std::max(m.peak_torque[i], std::abs(s.tau_cmd[i]));
      m.peak_torque_applied[i] = std::max(m.peak_torque_applied[i], std::abs(s.tau[i]));
      if (k + 1 < log.size() && std::abs(s.tau_cmd[i]) > c.torque_limit[static_cast<size_t>(i)]) m.saturated_s[i] += dt;
      if (i % 3 != 2 && k >= 1 && k + 1 < log.size()) {
        const double dd = (log[k + 1].q_d[i] - 2.0 * s.q_d[i] + log[k - 1].q_d[i]) / (dt * dt);
        rough += dd * dd;
        ++rough_n;
      }
    }
  }
  m.rms_attitude_error = std::sqrt(sq / (3.0 * static_cast<double>(std::max<size_t>(1, log.size()))));
  m.setpoint_roughness = std::sqrt(rough / static_cast<double>(std::max<long>(1, rough_n)));
  return m;
}

}  // namespace ttgen::experiments::attitude
