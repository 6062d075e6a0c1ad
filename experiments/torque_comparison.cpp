#include "torque_comparison.hpp"

#include "derivation.hpp"
#include "evaluator.hpp"
#include "mujoco_model.hpp"
#include "profiles.hpp"
#include "program.hpp"
#include "report.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <set>

namespace ttgen::experiments {

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// For each coordinate, the fast (propeller) coordinate whose revolution sets its averaging window:
// the first propeller, in model order, on the body that coordinate moves or below it (arm i's
// coordinates -> gamma_i; the base's -> gamma1). -1 if there is none.
std::vector<int> window_sources(const Model& model) {
  const auto below = [&](int body, int ancestor) {
    for (int b = body; b >= 0; b = model.bodies[b].parent)
      if (b == ancestor) return true;
    return false;
  };
  std::vector<int> source(model.size(), -1);
  for (size_t a = 0; a < model.bodies.size(); ++a) {
    const int k = model.bodies[a].coordinate;
    if (k < 0) continue;
    for (size_t b = 0; b < model.bodies.size() && source[k] < 0; ++b) {
      const int kb = model.bodies[b].coordinate;
      if (kb >= 0 && model.coordinates[kb].fast && below(static_cast<int>(b), static_cast<int>(a))) source[k] = kb;
    }
  }
  return source;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct ModelTorques::Impl {
  int n = 0;
  std::unique_ptr<CompiledProgram> program;  // M (upper triangle, i*n+j) and b = Cqd + f + d + g (n*n+i)
  mutable std::vector<double> in, out;
  double seconds = 0;
};

ModelTorques::ModelTorques(const std::string& model_file, const std::string& variant, const std::string& rules,
                           const std::string& params)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = clock_type::now();
  const Model model = load_model(model_file, variant, params);
  const Derivation d = derive(model, parse_rule_set(rules), /*run_checks=*/false);
  const int n = model.size();
  // M (upper) and b = C qd + f + d + g from the derivation's programs, one CSE over them.
  std::vector<Program::Sum> outputs;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) outputs.push_back({i * n + j, {{&d.compiled[0], i * n + j}}});
  for (int i = 0; i < n; ++i)
    outputs.push_back({n * n + i, {{&d.compiled[2], i}, {&d.compiled[3], i}, {&d.compiled[4], i}, {&d.compiled[5], i}}});
  const Program program = Program::combine(outputs);
  impl_->n = n;
  impl_->program = std::make_unique<CompiledProgram>(program, state_slots(model));
  impl_->in.assign(4 * n, 0.0);
  impl_->out.assign(n * n + n, 0.0);
  impl_->seconds = seconds_since(t0);
}

ModelTorques::~ModelTorques() = default;
ModelTorques::ModelTorques(ModelTorques&&) noexcept = default;
ModelTorques& ModelTorques::operator=(ModelTorques&&) noexcept = default;
int ModelTorques::size() const { return impl_->n; }
double ModelTorques::seconds() const { return impl_->seconds; }

void ModelTorques::operator()(const double* q, const double* qd, const double* qdd, double* tau) const {
  const int n = impl_->n;
  double* in = impl_->in.data();
  for (int i = 0; i < n; ++i) {
    in[4 * i] = q[i];
    in[4 * i + 1] = qd[i];
    in[4 * i + 2] = std::sin(q[i]);
    in[4 * i + 3] = std::cos(q[i]);
  }
  std::vector<double>& out = impl_->out;
  std::fill(out.begin(), out.end(), 0.0);
  impl_->program->run(in, out.data());
  for (int i = 0; i < n; ++i) {
    double s = out[n * n + i];
    for (int j = 0; j < n; ++j) s += (i <= j ? out[i * n + j] : out[j * n + i]) * qdd[j];
    tau[i] = s;
  }
}

// ---------------------------------------------------------------------------------------------

struct MujocoTorques::Impl {
  explicit Impl(const Model& model) : mujoco(model), qfrc(mujoco.m->nv, 0.0) {}
  MujocoModel mujoco;
  mutable std::vector<mjtNum> qfrc;
};

namespace {
// MuJoCo's warnings go to stderr (stdout ends with the JSON line), each distinct one once. The
// one expected here: at theta = +-90 deg the Z-Y-X angles are singular and so is M; mj_inverse
// factors M (for constraints, of which there are none) but its torques do not use the factor.
void mujoco_warning(const char* message) {
  static std::set<std::string> seen;
  if (!seen.insert(message).second) return;
  std::string note = std::string("ttgen: note: MuJoCo: ") + message;
  if (std::string(message).find("singular") != std::string::npos)
    note += " (expected where theta = +-90 deg, the singularity of the Z-Y-X angles; the inverse dynamics "
            "M qacc + qfrc_bias does not use the factorization)";
  std::fprintf(stderr, "%s\n", note.c_str());
}

}  // namespace

MujocoTorques::MujocoTorques(const Model& model) {
  mju_user_warning = mujoco_warning;
  impl_ = std::make_unique<Impl>(model);
}

MujocoTorques::~MujocoTorques() = default;
int MujocoTorques::size() const { return impl_->mujoco.m->nv; }

void MujocoTorques::operator()(const double* q, const double* qd, const double* qdd, double* tau) const {
  mjModel* m = impl_->mujoco.m;
  mjData* d = impl_->mujoco.d;
  const int n = m->nv;
  for (int i = 0; i < n; ++i) {
    d->qpos[i] = q[i];
    d->qvel[i] = qd[i];
    d->qacc[i] = qdd[i];
  }
  mj_inverse(m, d);  // qfrc_inverse = M qacc + qfrc_bias (no passive or constraint forces here)
  impl_->mujoco.propeller_forces(impl_->qfrc.data());  // at the kinematics mj_inverse computed
  // M qdd + bias = tau + Q_prop, and our f + d = -Q_prop: tau = qfrc_inverse + f + d.
  for (int i = 0; i < n; ++i) tau[i] = d->qfrc_inverse[i] - impl_->qfrc[i];
}

// ---------------------------------------------------------------------------------------------

std::vector<ComparedModel> compared_models(const std::string& measured, const std::string& predicted,
                                          const Model* applies_to) {
  std::vector<ComparedModel> models = {
      {"exact-" + measured, "exact", measured,
       "the zero reference: our exact model with the plant's parameters (round-off only)"}};
  if (predicted != measured)
    models.push_back({"exact-" + predicted, "exact", predicted,
                      "the cost of the parameter set '" + predicted + "' alone"});
  if (applies_to && !rule_applies(Rule::SpinDominantPropeller, *applies_to)) return models;  // no rule applies
  models.push_back({"thesis", "thesis", predicted,
                    "the thesis's model: its four approximations and the parameter set '" + predicted + "'"});
  models.push_back({"thesis-" + measured, "thesis", measured, "the cost of the thesis's four approximations together"});
  for (const auto& r : all_rules())
    models.push_back({r.name, r.name, measured, std::string("the cost of ") + r.name + " alone"});
  return models;
}

namespace {

// One pass: the mean of x over one revolution centred at each sample.
std::vector<double> boxcar_revolution(const std::vector<double>& t, const std::vector<double>& x,
                                      const std::vector<double>& speed, double max_window) {
  const size_t N = t.size();
  if (N < 2 || speed.size() != N || x.size() != N) return x;
  std::vector<double> F(N, 0.0);  // integral of x from t_0 to t_k (trapezoid: exact for piecewise linear x)
  for (size_t k = 0; k + 1 < N; ++k) F[k + 1] = F[k] + 0.5 * (x[k] + x[k + 1]) * (t[k + 1] - t[k]);
  const auto integral = [&](double a) {
    if (a <= t[0]) return 0.0;
    if (a >= t[N - 1]) return F[N - 1];
    const size_t k = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), a) - t.begin()) - 1;
    const double h = t[k + 1] - t[k], u = a - t[k];
    return F[k] + x[k] * u + (x[k + 1] - x[k]) * u * u / (2 * h);
  };
  const double first = t[0], last = t[N - 1], total = last - first;
  std::vector<double> avg(N);
  for (size_t k = 0; k < N; ++k) {
    const double w = std::abs(speed[k]);
    double T = w > 0 ? 2 * kPi / w : max_window;
    T = std::min(T, max_window);
    if (T >= total) {
      avg[k] = F[N - 1] / total;
      continue;
    }
    double a = t[k] - T / 2, b = a + T;
    if (a < first) a = first, b = first + T;
    if (b > last) b = last, a = last - T;
    avg[k] = (integral(b) - integral(a)) / (b - a);
  }
  return avg;
}

}  // namespace

std::vector<double> revolution_average(const std::vector<double>& t, const std::vector<double>& x,
                                       const std::vector<double>& speed, double max_window) {
  return boxcar_revolution(t, boxcar_revolution(t, x, speed, max_window), speed, max_window);
}

Comparison compare_torques(const std::string& model_file, const std::string& variant, const Trajectory& tr,
                           const std::vector<ComparedModel>& models, std::ostream* progress,
                           const std::string& measured) {
  const Model plant = load_model(model_file, variant, measured);
  const int n = plant.size();
  std::vector<std::string> names;
  for (const auto& c : plant.coordinates) names.push_back(c.name);
  if (tr.coordinates != names)
    throw InputError("--trajectory: its coordinates are not those of variant " + variant + " (" +
                     coordinate_list(plant) + ")");
  const int N = tr.samples();
  Comparison r;
  r.measured_params = measured;
  r.coordinates = names;
  r.models = models;
  r.t = tr.t;
  r.window_source = window_sources(plant);

  {
    const auto t0 = clock_type::now();
    const MujocoTorques mujoco(plant);
    r.measured.assign(N, std::vector<double>(n));
    for (int s = 0; s < N; ++s) mujoco(tr.q[s].data(), tr.qd[s].data(), tr.qdd[s].data(), r.measured[s].data());
    if (progress)
      *progress << "  " << pad("measured", 28) << "MuJoCo " << mj_versionString()
                << " inverse dynamics, " << measured << " parameters: " << short_number(seconds_since(t0), 3) << " s"
                << std::endl;
  }
  for (const auto& mdl : models) {
    const auto t0 = clock_type::now();
    const ModelTorques ours(model_file, variant, mdl.rules, mdl.params);
    const double derive_s = ours.seconds();
    std::vector<std::vector<double>> tau(N, std::vector<double>(n));
    for (int s = 0; s < N; ++s) ours(tr.q[s].data(), tr.qd[s].data(), tr.qdd[s].data(), tau[s].data());
    r.predicted.push_back(std::move(tau));
    r.model_seconds.push_back(derive_s);
    if (progress)
      *progress << "  " << pad(mdl.name, 28) << "rules " << mdl.rules << ", " << mdl.params
                << " parameters: derived in " << short_number(derive_s, 3) << " s, evaluated in "
                << short_number(seconds_since(t0) - derive_s, 3) << " s" << std::endl;
  }

  // Errors.
  std::vector<std::vector<double>> speed(n);  // the averaging window's propeller speed per coordinate
  for (int i = 0; i < n; ++i)
    if (r.window_source[i] >= 0)
      for (int s = 0; s < N; ++s) speed[i].push_back(tr.qd[s][r.window_source[i]]);
  // The averaged errors count where the two centred one-revolution windows fit in the trajectory
  // (at the ends the window is shifted inside, which leaves the one-pass residual); everywhere if
  // there is no such sample.
  std::vector<std::vector<bool>> inside(n, std::vector<bool>(N, true));
  for (int i = 0; i < n; ++i) {
    if (speed[i].empty()) continue;
    int count = 0;
    for (int s = 0; s < N; ++s) {
      const double w = std::abs(speed[i][s]);
      const double T = w > 0 ? std::min(2 * kPi / w, 1.0) : 1.0;
      inside[i][s] = tr.t[s] - T >= tr.t.front() && tr.t[s] + T <= tr.t.back();
      count += inside[i][s];
    }
    if (count == 0) inside[i].assign(N, true);
  }
  r.measured_rms.assign(n, 0.0);
  r.measured_max.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double ss = 0, mx = 0;
    for (int s = 0; s < N; ++s) {
      ss += r.measured[s][i] * r.measured[s][i];
      mx = std::max(mx, std::abs(r.measured[s][i]));
    }
    r.measured_rms[i] = std::sqrt(ss / N);
    r.measured_max[i] = mx;
  }
  for (size_t m = 0; m < models.size(); ++m) {
    std::vector<double> rms(n), mx(n), rms_a(n), mx_a(n);
    for (int i = 0; i < n; ++i) {
      std::vector<double> e(N);
      for (int s = 0; s < N; ++s) e[s] = r.predicted[m][s][i] - r.measured[s][i];
      const std::vector<double> ea = speed[i].empty() ? e : revolution_average(r.t, e, speed[i]);
      double s2 = 0, s2a = 0, m1 = 0, m1a = 0;
      int na = 0;
      for (int s = 0; s < N; ++s) {
        s2 += e[s] * e[s];
        m1 = std::max(m1, std::abs(e[s]));
        if (!inside[i][s]) continue;
        s2a += ea[s] * ea[s];
        m1a = std::max(m1a, std::abs(ea[s]));
        ++na;
      }
      rms[i] = std::sqrt(s2 / N);
      rms_a[i] = std::sqrt(s2a / std::max(na, 1));
      mx[i] = m1;
      mx_a[i] = m1a;
    }
    r.rms.push_back(rms);
    r.max.push_back(mx);
    r.rms_averaged.push_back(rms_a);
    r.max_averaged.push_back(mx_a);
  }
  return r;
}

}  // namespace ttgen::experiments
