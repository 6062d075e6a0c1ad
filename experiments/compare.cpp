// ttgen compare: validation of our models against MuJoCo's inverse dynamics along a prescribed
// trajectory (the thesis's virtual experiments, sec. 3.2.6 and 4.8). See experiments/compare.hpp
// for the pieces and docs/VALIDATION.md for the experiment and its results.
#include "compare.hpp"
#include "output_dir.hpp"
#include "emit.hpp"

#include "commands.hpp"
#include "derivation.hpp"
#include "evaluator.hpp"
#include "mjcf.hpp"
#include "mujoco_model.hpp"
#include "program.hpp"

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>

namespace ttgen::experiments {

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kRpm = 2 * kPi / 60;

// ---------------------------------------------------------------------------------------------
// The thesis trajectories.

// A rest-to-rest move by `delta` over [t0, t0 + T] with the cycloid velocity profile of eq. 3.13
// (as intended: r = r_i + (r_f - r_i) (s - sin(2 pi s) / (2 pi)), s = (t - t0) / T; the printed
// form lacks the T / (2 pi) in front of the sine, which makes r' nonzero at the ends unless
// T = 2 pi).
struct Move {
  double t0, T, delta;
};

struct Motion {
  std::vector<Move> moves;
  void add(double t0, double T, double delta) { moves.push_back(Move{t0, T, delta}); }
  // A propeller: speed spin (w0 + dw sin(2 pi t / P)), angle its integral from 0.
  bool propeller = false;
  double spin = 1, w0 = 0, dw = 0, P = 1;

  void at(double t, double& q, double& qd, double& qdd) const {
    q = qd = qdd = 0;
    if (propeller) {
      const double w = 2 * kPi / P;
      q = spin * (w0 * t + dw / w * (1 - std::cos(w * t)));
      qd = spin * (w0 + dw * std::sin(w * t));
      qdd = spin * dw * w * std::cos(w * t);
      return;
    }
    for (const Move& m : moves) {
      const double s = (t - m.t0) / m.T;
      if (s <= 0) continue;
      if (s >= 1) {
        q += m.delta;
        continue;
      }
      const double a = 2 * kPi * s;
      q += m.delta * (s - std::sin(a) / (2 * kPi));
      qd += m.delta / m.T * (1 - std::cos(a));
      qdd += m.delta / (m.T * m.T) * 2 * kPi * std::sin(a);
    }
  }
};

// "alpha12" -> ("alpha", "12").
std::pair<std::string, std::string> split_index(const std::string& name) {
  size_t k = name.size();
  while (k > 0 && std::isdigit(static_cast<unsigned char>(name[k - 1]))) --k;
  return {name.substr(0, k), name.substr(k)};
}

std::string coordinate_list(const Model& model) {
  std::string s;
  for (const auto& c : model.coordinates) s += (s.empty() ? "" : ", ") + c.name;
  return s;
}

bool has_coordinate(const Model& model, const std::string& name) {
  for (const auto& c : model.coordinates)
    if (c.name == name) return true;
  return false;
}

// ---------------------------------------------------------------------------------------------
// Numbers in and out.

std::string exact_number(double v) {  // shortest text that reads back to the same double
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string short_number(double v, int digits = 9) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string pad(const std::string& s, size_t width) { return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' '); }

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string item;
  std::stringstream ss(line);
  while (std::getline(ss, item, ',')) fields.push_back(trim(item));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

bool parse_double(const std::string& text, double& v) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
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

Trajectory thesis_trajectory(const Model& model, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("--dt: expected a positive time step, got " + exact_number(dt));
  const bool base = has_coordinate(model, "psi") || has_coordinate(model, "theta") || has_coordinate(model, "phi");
  const double k = base ? 2 : 1;  // Fig. 3.8 over 10 s; stretched to 20 s for Fig. 4.1 (sec. 4.8)
  const double duration = 10 * k;
  const double hold = 0.4 * k, leg = 2 * k, side = 30 * kDeg;

  std::vector<Motion> motions;
  for (const auto& c : model.coordinates) {
    const auto [kind, index] = split_index(c.name);
    Motion m;
    if (c.fast) {
      m.propeller = true;
      m.spin = c.spin;
      m.w0 = 2600 * kRpm;  // hover (thesis sec. 3.1.2, footnote 1)
      m.dw = 300 * kRpm;
      m.P = 5 * k;
    } else if (kind == "alpha" && !index.empty()) {
      m.add(hold, leg, side);
      m.add(hold + 2 * (leg + hold), leg, -side);
    } else if (kind == "beta" && !index.empty()) {
      m.add(hold + (leg + hold), leg, side);
      m.add(hold + 3 * (leg + hold), leg, -side);
    } else if (c.name == "psi") {
      m.add(0, 5, 90 * kDeg);
      m.add(5, 5, -90 * kDeg);
    } else if (c.name == "theta") {
      m.add(5, 5, 90 * kDeg);
      m.add(10, 5, -90 * kDeg);
    } else if (c.name == "phi") {
      m.add(10, 5, 90 * kDeg);
      m.add(15, 5, -90 * kDeg);
    } else if (c.name == "x") {
      m.add(0, 10, 1.0);
      m.add(10, 10, -1.0);
    } else if (c.name == "y") {
      m.add(5, 5, 0.5);
      m.add(10, 5, -0.5);
    } else if (c.name == "z") {
      m.add(0, 10, 0.5);
      m.add(10, 10, -0.5);
    } else {
      throw InputError("--trajectory: thesis: no thesis motion for coordinate '" + c.name + "' of variant " +
                       model.variant + " (it knows x, y, z, psi, theta, phi, alpha<i>, beta<i> and propellers); "
                       "give the trajectory as a CSV file");
    }
    motions.push_back(m);
  }

  Trajectory tr;
  for (const auto& c : model.coordinates) tr.coordinates.push_back(c.name);
  const long samples = static_cast<long>(std::floor(duration / dt + 1e-9)) + 1;
  if (samples < 2 || samples > 10000000)
    throw InputError("--dt: " + exact_number(dt) + " s gives " + std::to_string(samples) + " samples over " +
                     exact_number(duration) + " s (expected 2 to 10^7)");
  const int n = model.size();
  for (long s = 0; s < samples; ++s) {
    const double t = static_cast<double>(s) * dt;
    std::vector<double> q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) motions[i].at(t, q[i], qd[i], qdd[i]);
    tr.t.push_back(t);
    tr.q.push_back(std::move(q));
    tr.qd.push_back(std::move(qd));
    tr.qdd.push_back(std::move(qdd));
  }
  return tr;
}

std::string trajectory_csv(const Trajectory& tr) {
  std::string out = "t";
  for (const char* prefix : {"q_", "qd_", "qdd_"})
    for (const auto& c : tr.coordinates) out += "," + std::string(prefix) + c;
  out += "\n";
  for (int s = 0; s < tr.samples(); ++s) {
    out += exact_number(tr.t[s]);
    for (const auto* v : {&tr.q[s], &tr.qd[s], &tr.qdd[s]})
      for (double x : *v) out += "," + exact_number(x);
    out += "\n";
  }
  return out;
}

Trajectory parse_trajectory_csv(const std::string& text, const std::string& source, const Model& model) {
  const int n = model.size();
  const std::string expected = "the header must name t and q_<c>, qd_<c>, qdd_<c> for each coordinate c of variant " +
                               model.variant + " (" + coordinate_list(model) + ")";
  // column name -> (kind: 0 t, 1 q, 2 qd, 3 qdd; coordinate)
  std::map<std::string, std::pair<int, int>> wanted = {{"t", {0, -1}}};
  for (int i = 0; i < n; ++i) {
    const std::string& c = model.coordinates[i].name;
    wanted["q_" + c] = {1, i};
    wanted["qd_" + c] = {2, i};
    wanted["qdd_" + c] = {3, i};
  }

  std::vector<std::pair<int, int>> columns;  // per CSV column
  std::vector<std::string> names;
  Trajectory tr;
  for (const auto& c : model.coordinates) tr.coordinates.push_back(c.name);
  std::stringstream lines(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(lines, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string stripped = trim(line);
    if (stripped.empty() || stripped[0] == '#') continue;
    const std::vector<std::string> fields = split_fields(line);
    if (!header) {
      header = true;
      std::set<std::string> seen;
      for (size_t k = 0; k < fields.size(); ++k) {
        const std::string& f = fields[k];
        const auto it = wanted.find(f);
        if (it == wanted.end())
          throw InputError(source + ": column '" + f + "' (header, line " + std::to_string(line_no) + ", column " +
                           std::to_string(k + 1) + ") is not expected: " + expected);
        if (!seen.insert(f).second)
          throw InputError(source + ": column '" + f + "' appears twice in the header (line " + std::to_string(line_no) +
                           ")");
        columns.push_back(it->second);
        names.push_back(f);
      }
      for (const auto& [name, what] : wanted)
        if (!seen.count(name)) throw InputError(source + ": column '" + name + "' is missing: " + expected);
      continue;
    }
    if (fields.size() != columns.size())
      throw InputError(source + ": line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                       " fields, but the header names " + std::to_string(columns.size()) + " columns");
    double t = 0;
    std::vector<double> q(n), qd(n), qdd(n);
    for (size_t k = 0; k < fields.size(); ++k) {
      double v = 0;
      if (!parse_double(fields[k], v))
        throw InputError(source + ": column '" + names[k] + "', line " + std::to_string(line_no) + ": '" + fields[k] +
                         "' is not a number");
      if (!std::isfinite(v))
        throw InputError(source + ": column '" + names[k] + "', line " + std::to_string(line_no) + ": '" + fields[k] +
                         "' is not finite");
      const auto [kind, i] = columns[k];
      (kind == 0 ? t : kind == 1 ? q[i] : kind == 2 ? qd[i] : qdd[i]) = v;
    }
    if (!tr.t.empty() && !(t > tr.t.back()))
      throw InputError(source + ": column 't', line " + std::to_string(line_no) + ": t = " + exact_number(t) +
                       " does not follow the previous row's " + exact_number(tr.t.back()) +
                       " (t must increase strictly)");
    tr.t.push_back(t);
    tr.q.push_back(std::move(q));
    tr.qd.push_back(std::move(qd));
    tr.qdd.push_back(std::move(qdd));
  }
  if (!header) throw InputError(source + ": no header row (" + expected + ")");
  if (tr.samples() < 2)
    throw InputError(source + ": " + std::to_string(tr.samples()) + " data row(s); at least 2 are needed");
  return tr;
}

Trajectory read_trajectory_csv(const std::string& path, const Model& model) {
  std::ifstream in(path, std::ios::binary);
  struct stat st{};
  if (!in || stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    throw InputError("--trajectory: '" + path + "' cannot be read (expected 'thesis' or a CSV file)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_trajectory_csv(ss.str(), path, model);
}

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
  const Equations& eq = d.equations;
  const int n = model.size();
  const GiNaC::exmap values = model.parameter_values();
  std::vector<std::pair<int, GiNaC::ex>> outputs;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) outputs.emplace_back(i * n + j, eq.M[i][j]);
  for (int i = 0; i < n; ++i) outputs.emplace_back(n * n + i, eq.Cqd[i] + eq.f[i] + eq.d[i] + eq.g[i]);
  const Program program(outputs, values);  // values folded into the coefficients, no subs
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

// ---------------------------------------------------------------------------------------------
// The command: files, plots, table, JSON.

namespace {

std::string join_dir(const std::string& dir, const std::string& file) {
  return dir.empty() || dir.back() == '/' ? dir + file : dir + "/" + file;
}

void write_file(const std::string& path, const std::string& text) { write_atomically(path, text); }

// torques.csv: t, measured_<c>..., then <model>_<c>... for each model (N m; N for x, y, z); every
// `stride`-th sample.
std::string torques_csv(const Comparison& r, const std::vector<std::vector<double>>& measured,
                        const std::vector<std::vector<std::vector<double>>>& predicted, size_t stride = 1) {
  std::string out = "t";
  for (const auto& c : r.coordinates) out += ",measured_" + c;
  for (const auto& m : r.models)
    for (const auto& c : r.coordinates) out += "," + m.name + "_" + c;
  out += "\n";
  for (size_t s = 0; s < r.t.size(); s += stride) {
    out += short_number(r.t[s], 10);
    for (double v : measured[s]) out += "," + short_number(v);
    for (const auto& p : predicted)
      for (double v : p[s]) out += "," + short_number(v);
    out += "\n";
  }
  return out;
}

// The instantaneous torques' envelope for the plots: the samples grouped into bins of 1.5
// propeller revolutions (at the median speed of the first propeller; between 1/1000 and 1/200 of
// the duration), per bin its mid time and the min and max of every series. A dense line plot of a
// torque that oscillates twice per revolution draws exactly this band; the envelope draws it
// without aliasing from a file gnuplot reads quickly.
// Columns: t, measured_min_<c>, measured_max_<c> (per c), then <model>_min_<c>, <model>_max_<c>.
std::string envelope_csv(const Comparison& r, const Trajectory& tr) {
  const size_t N = r.t.size(), n = r.coordinates.size();
  const double t0 = r.t.front(), total = r.t.back() - t0;
  double width = total / 1000;
  int prop = -1;
  for (size_t i = 0; i < n && prop < 0; ++i) prop = r.window_source[i];
  if (prop >= 0) {
    std::vector<double> w;
    for (size_t s = 0; s < N; ++s) w.push_back(std::abs(tr.qd[s][prop]));
    std::nth_element(w.begin(), w.begin() + static_cast<long>(N / 2), w.end());
    if (w[N / 2] > 0) width = std::min(std::max(width, 1.5 * 2 * kPi / w[N / 2]), total / 200);
  }
  const size_t bins = std::max<size_t>(1, static_cast<size_t>(std::floor(total / width)));
  const size_t series = 1 + r.models.size();
  // [bin][series][coordinate] -> (min, max)
  std::vector<std::vector<std::vector<std::pair<double, double>>>> env(
      bins, std::vector<std::vector<std::pair<double, double>>>(
                series, std::vector<std::pair<double, double>>(n, {INFINITY, -INFINITY})));
  std::vector<int> count(bins, 0);
  for (size_t s = 0; s < N; ++s) {
    const size_t b = std::min(bins - 1, static_cast<size_t>((r.t[s] - t0) / total * static_cast<double>(bins)));
    ++count[b];
    for (size_t k = 0; k < series; ++k)
      for (size_t i = 0; i < n; ++i) {
        const double v = k == 0 ? r.measured[s][i] : r.predicted[k - 1][s][i];
        auto& e = env[b][k][i];
        e.first = std::min(e.first, v);
        e.second = std::max(e.second, v);
      }
  }
  std::string out = "t";
  for (size_t k = 0; k < series; ++k)
    for (const char* which : {"_min_", "_max_"})
      for (const auto& c : r.coordinates) out += "," + (k == 0 ? std::string("measured") : r.models[k - 1].name) + which + c;
  out += "\n";
  for (size_t b = 0; b < bins; ++b) {
    if (count[b] == 0) continue;
    out += short_number(t0 + (static_cast<double>(b) + 0.5) * total / static_cast<double>(bins), 10);
    for (size_t k = 0; k < series; ++k) {
      for (size_t i = 0; i < n; ++i) out += "," + short_number(env[b][k][i].first, 7);
      for (size_t i = 0; i < n; ++i) out += "," + short_number(env[b][k][i].second, 7);
    }
    out += "\n";
  }
  return out;
}

std::string errors_csv(const Comparison& r) {
  std::string out = "model,rules,params,coordinate,rms_error,max_error,rms_error_revolution_averaged,"
                    "max_error_revolution_averaged,measured_rms,measured_max\n";
  for (size_t m = 0; m < r.models.size(); ++m)
    for (size_t i = 0; i < r.coordinates.size(); ++i)
      out += r.models[m].name + "," + r.models[m].rules + "," + r.models[m].params + "," + r.coordinates[i] + "," +
             short_number(r.rms[m][i], 6) + "," + short_number(r.max[m][i], 6) + "," +
             short_number(r.rms_averaged[m][i], 6) + "," + short_number(r.max_averaged[m][i], 6) + "," +
             short_number(r.measured_rms[i], 6) + "," + short_number(r.measured_max[i], 6) + "\n";
  return out;
}

// Revolution-averaged torques (same layout as torques.csv), for the averaged plots.
void averaged_torques(const Comparison& r, const Trajectory& tr, std::vector<std::vector<double>>& measured,
                      std::vector<std::vector<std::vector<double>>>& predicted) {
  const size_t N = r.t.size(), n = r.coordinates.size();
  const auto average = [&](const std::function<double(size_t, size_t)>& x, size_t i) {
    std::vector<double> v(N), w;
    for (size_t s = 0; s < N; ++s) v[s] = x(s, i);
    if (r.window_source[i] < 0) return v;
    for (size_t s = 0; s < N; ++s) w.push_back(tr.qd[s][r.window_source[i]]);
    return revolution_average(r.t, v, w);
  };
  measured.assign(N, std::vector<double>(n));
  predicted.assign(r.models.size(), std::vector<std::vector<double>>(N, std::vector<double>(n)));
  for (size_t i = 0; i < n; ++i) {
    const auto a = average([&](size_t s, size_t k) { return r.measured[s][k]; }, i);
    for (size_t s = 0; s < N; ++s) measured[s][i] = a[s];
    for (size_t m = 0; m < r.models.size(); ++m) {
      const auto b = average([&](size_t s, size_t k) { return r.predicted[m][s][k]; }, i);
      for (size_t s = 0; s < N; ++s) predicted[m][s][i] = b[s];
    }
  }
}

// Plot layout, as the thesis's figures: a figure per group of coordinates, one panel per
// coordinate; arms as a grid (rows alpha, beta, gamma; a column per arm).
struct Figure {
  std::string file, title;
  int rows = 1, cols = 1;
  std::vector<int> panels;  // coordinate per panel, row-major; -1 = empty
};

std::vector<Figure> figures(const Model& model) {
  std::vector<int> translation, rotation;
  std::map<std::string, std::map<std::string, int>> arms;  // index -> kind -> coordinate
  std::vector<std::string> kinds;
  for (int i = 0; i < model.size(); ++i) {
    const auto& c = model.coordinates[i];
    const auto [kind, index] = split_index(c.name);
    if (index.empty()) (c.type == JointType::Prismatic ? translation : rotation).push_back(i);
    else {
      arms[index][kind] = i;
      if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
    }
  }
  std::vector<Figure> out;
  if (!translation.empty()) out.push_back({"translation", "base translation (Fig. 4.2 layout)", static_cast<int>(translation.size()), 1, translation});
  if (!rotation.empty()) out.push_back({"base", "base rotation (Fig. 4.2)", static_cast<int>(rotation.size()), 1, rotation});
  if (!arms.empty()) {
    std::vector<std::string> indices;
    for (const auto& a : arms) indices.push_back(a.first);
    std::sort(indices.begin(), indices.end(), [](const std::string& a, const std::string& b) { return std::stoi(a) < std::stoi(b); });
    Figure f{arms.size() == 1 ? "torques" : "arms", arms.size() == 1 ? "arm motors (Fig. 3.9)" : "arm motors (Fig. 4.3)",
             static_cast<int>(kinds.size()), static_cast<int>(indices.size()), {}};
    for (const auto& kind : kinds)
      for (const auto& idx : indices) {
        const auto it = arms[idx].find(kind);
        f.panels.push_back(it == arms[idx].end() ? -1 : it->second);
      }
    out.push_back(f);
  }
  return out;
}

std::string gnuplot_label(const Model& model, int i) {
  static const std::map<std::string, std::string> greek = {{"alpha", "{/Symbol a}"}, {"beta", "{/Symbol b}"},
                                                           {"gamma", "{/Symbol g}"}, {"psi", "{/Symbol y}"},
                                                           {"theta", "{/Symbol q}"}, {"phi", "{/Symbol f}"}};
  const auto& c = model.coordinates[i];
  const auto [kind, index] = split_index(c.name);
  const auto it = greek.find(kind);
  const std::string sym = (it != greek.end() ? it->second : kind) + (index.empty() ? "" : "_" + index);
  return (c.type == JointType::Prismatic ? "F_" : "{/Symbol t}_") + sym + (c.type == JointType::Prismatic ? " [N]" : " [N m]");
}

// The gnuplot script for all figures: per model and figure, measured solid, predicted dashed;
// instantaneous (the envelope: a band where the torque oscillates within a revolution) and
// revolution-averaged; and the revolution-averaged error of every model.
std::string gnuplot_script(const Model& model, const Comparison& r, const std::string& terminal) {
  std::ostringstream g;
  const int n = static_cast<int>(r.coordinates.size());
  g << "# Generated by ttgen compare; run from this directory: gnuplot plots.gp\n"
    << "set datafile separator ','\n"
    << "set grid\n"
    << "set key top right font ',8' samplen 3\n";
  const char* measured_style = "lw 1.2 lc rgb '#1f4e9a'";
  const char* predicted_style = "dt (6,4) lw 1.6 lc rgb '#d62728'";
  for (const bool averaged : {false, true}) {
    const std::string suffix = averaged ? "_revolution_averaged" : "";
    for (size_t m = 0; m < r.models.size(); ++m) {
      for (const Figure& f : figures(model)) {
        const int width = std::max(900, 420 * f.cols), height = 230 * f.rows + 60;
        g << "\nset terminal " << terminal << " size " << width << "," << height << " font ',9'\n"
          << "set output '" << f.file << "_" << r.models[m].name << suffix << ".png'\n"
          << "set multiplot layout " << f.rows << "," << f.cols << " title \"" << r.models[m].name << " ("
          << r.models[m].rules << " rules, " << r.models[m].params << " parameters): " << f.title
          << (averaged ? ", averaged over a propeller revolution" : "")
          << "\\nmeasured (MuJoCo, " << r.measured_params << ") solid, predicted dashed"
          << (averaged ? "" : "; a band is the range within each propeller revolution") << "\" font ',10'\n";
        for (size_t p = 0; p < f.panels.size(); ++p) {
          const int i = f.panels[p];
          if (i < 0) {
            g << "set multiplot next\n";
            continue;
          }
          g << "set ylabel \"" << gnuplot_label(model, i) << "\"\n"
            << "set xlabel " << (p + f.cols >= f.panels.size() ? "'t [s]'" : "''") << "\n";
          if (averaged) {
            const int meas = 2 + i, pred = 2 + n + static_cast<int>(m) * n + i;
            g << "plot 'torques_revolution_averaged.csv' skip 1 using 1:" << meas << " with lines " << measured_style
              << " title 'measured', '' skip 1 using 1:" << pred << " with lines " << predicted_style
              << " title 'predicted'\n";
          } else {
            const auto col = [&](int k, bool max) { return 2 + k * 2 * n + (max ? n : 0) + i; };
            const int k = 1 + static_cast<int>(m);
            g << "plot 'plot_envelope.csv' skip 1 using 1:" << col(0, false) << ":" << col(0, true)
              << " with filledcurves fc rgb '#9db4dc' fs solid 1.0 noborder notitle, "
              << "'' skip 1 using 1:" << col(0, false) << " with lines " << measured_style << " title 'measured', "
              << "'' skip 1 using 1:" << col(0, true) << " with lines " << measured_style << " notitle, "
              << "'' skip 1 using 1:" << col(k, false) << " with lines " << predicted_style << " title 'predicted', "
              << "'' skip 1 using 1:" << col(k, true) << " with lines " << predicted_style << " notitle\n";
          }
        }
        g << "unset multiplot\n";
      }
    }
  }
  // Revolution-averaged error of every model, per coordinate (what each approximation costs).
  const int cols = std::min(n, 3), rows = (n + cols - 1) / cols;
  g << "\nset terminal " << terminal << " size 1500," << (200 * rows + 80) << " font ',9'\n"
    << "set output 'errors_revolution_averaged.png'\n"
    << "set multiplot layout " << rows << "," << cols
    << " title 'error (predicted - measured) of each model, averaged over a propeller revolution' font ',11'\n"
    << "set key outside right font ',7'\n";
  static const char* colors[] = {"#000000", "#1f77b4", "#d62728", "#ff7f0e", "#2ca02c",
                                 "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  for (int i = 0; i < n; ++i) {
    g << "set ylabel \"" << gnuplot_label(model, i) << "\"\nset xlabel 't [s]'\n";
    g << (i == cols - 1 ? "set key\n" : "unset key\n") << "plot ";
    for (size_t m = 0; m < r.models.size(); ++m) {
      const int pred = 2 + n + static_cast<int>(m) * n + i, meas = 2 + i;
      g << (m ? ", " : "") << "'torques_revolution_averaged.csv' skip 1 using 1:($" << pred << "-$" << meas
        << ") with lines lw 1.2 lc rgb '" << colors[m % 9] << "' title '" << r.models[m].name << "'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs gnuplot on DIR/plots.gp; returns false (with a warning on stderr) if it is missing or fails.
bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string gnuplot_terminal() {
  if (std::system("gnuplot -e 'set terminal pngcairo' </dev/null >/dev/null 2>&1") == 0) return "pngcairo";
  return "png";  // libgd
}

// Runs gnuplot on DIR/plots.gp; false (with a warning on stderr) if it fails.
bool run_gnuplot(const std::string& dir) {
  const std::string cmd = "cd " + shell_quote(dir) + " && gnuplot plots.gp > gnuplot.log 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "ttgen: warning: gnuplot failed (see %s); plots may be missing\n",
                 join_dir(dir, "gnuplot.log").c_str());
    return false;
  }
  std::remove(join_dir(dir, "gnuplot.log").c_str());
  return true;
}

// A column label of at most 11 characters for the table.
std::string short_label(const std::string& name) {
  static const std::map<std::string, std::string> labels = {
      {"spin-dominant-propeller", "spin-dom."}, {"gyro-dominant-coupling", "gyro-dom."},
      {"symmetric-shaft", "sym-shaft"},         {"drop-propeller-translation", "drop-prop."},
      {"averaged-rotor", "avg-rotor"}};
  const auto it = labels.find(name);
  if (it != labels.end()) return it->second;
  return name.size() > 11 ? name.substr(0, 11) : name;
}

// Median sample step and median propeller revolution, to warn about a trajectory sampled too
// coarsely for the twice-per-revolution oscillation.
void warn_about_sampling(const Comparison& r, const Trajectory& tr) {
  int prop = -1;
  for (size_t i = 0; i < r.coordinates.size() && prop < 0; ++i) prop = r.window_source[i];
  if (prop < 0 || tr.samples() < 2) return;
  std::vector<double> steps, speeds;
  for (int s = 0; s + 1 < tr.samples(); ++s) steps.push_back(tr.t[s + 1] - tr.t[s]);
  for (int s = 0; s < tr.samples(); ++s) speeds.push_back(std::abs(tr.qd[s][prop]));
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  std::nth_element(speeds.begin(), speeds.begin() + static_cast<long>(speeds.size() / 2), speeds.end());
  const double step = steps[steps.size() / 2], speed = speeds[speeds.size() / 2];
  if (speed <= 0) return;
  const double half_revolution = kPi / speed;  // period of the twice-per-revolution oscillation
  if (step > half_revolution / 8)
    std::fprintf(stderr,
                 "ttgen: warning: samples every %.3g ms resolve the propeller's twice-per-revolution oscillation "
                 "(period %.3g ms) with fewer than 8 samples; the instantaneous max errors are underestimated and "
                 "the revolution averages aliased (sample at <= %.2g ms)\n",
                 step * 1e3, half_revolution * 1e3, half_revolution / 8 * 1e3);
}

void print_table(const Comparison& r, const char* title, const std::vector<std::vector<double>>& err) {
  std::printf("\n%s\n", title);
  std::printf("  %-10s %11s", "coordinate", "measured");
  for (const auto& m : r.models) std::printf(" %11s", short_label(m.name).c_str());
  std::printf("\n");
  for (size_t i = 0; i < r.coordinates.size(); ++i) {
    std::printf("  %-10s %11.3e", r.coordinates[i].c_str(), r.measured_rms[i]);
    for (size_t m = 0; m < r.models.size(); ++m) std::printf(" %11.3e", err[m][i]);
    std::printf("\n");
  }
}

// model name -> per-coordinate errors (non-finite as null).
nlohmann::ordered_json json_map(const Comparison& r, const std::vector<std::vector<double>>& err) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (size_t m = 0; m < r.models.size(); ++m) j[r.models[m].name] = err[m];
  return j;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  struct Flags {
    std::string model = "models/twist_tilt.yaml", variant, trajectory = "thesis", out, models;
    std::string measured = "cad", predicted = "ideal";
    double dt = 1e-3;
    bool no_plots = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "joint torques along a trajectory: MuJoCo inverse dynamics (cad) vs our models; CSV, PNG plots, error table, JSON");
  cmd->add_option("--model", flags->model, "model file")->capture_default_str();
  cmd->add_option("--variant", flags->variant, "variant defined in the model file (default: the file's default)");
  cmd->add_option("--measured-params", flags->measured,
                  "parameter set of the MuJoCo reference (the 'measured' torques) and of exact-<set>")
      ->capture_default_str();
  cmd->add_option("--predicted-params", flags->predicted,
                  "parameter set of the models that stand for the thesis's assumptions (exact-<set>, thesis)")
      ->capture_default_str();
  cmd->add_option("--trajectory", flags->trajectory,
                  "'thesis' (Fig. 3.8 / 4.1) or a CSV file: header t,q_<c>...,qd_<c>...,qdd_<c>..., one row per sample")
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "output directory (created if missing)")->required();
  cmd->add_option("--dt", flags->dt, "sample step of the thesis trajectory [s] (a CSV trajectory keeps its own times)")->capture_default_str();
  cmd->add_option("--models", flags->models, "comma-separated subset of the compared models (default: all)");
  cmd->add_flag("--no-plots", flags->no_plots, "do not run gnuplot");
  return {cmd, [flags] {
            const auto t_start = clock_type::now();
            // Validate everything before writing anything.
            const Model plant = load_model(flags->model, flags->variant, flags->measured);
            load_model(flags->model, flags->variant, flags->predicted);
            const Trajectory tr = flags->trajectory == "thesis" ? thesis_trajectory(plant, flags->dt)
                                                                : read_trajectory_csv(flags->trajectory, plant);
            std::vector<ComparedModel> models = compared_models(flags->measured, flags->predicted, &plant);
            if (!flags->models.empty()) {
              std::vector<ComparedModel> chosen;
              std::stringstream ss(flags->models);
              std::string item;
              while (std::getline(ss, item, ',')) {
                item = trim(item);
                const auto it = std::find_if(models.begin(), models.end(), [&](const ComparedModel& m) { return m.name == item; });
                if (it == models.end()) {
                  std::string list;
                  for (const auto& m : models) list += (list.empty() ? "" : ", ") + m.name;
                  throw InputError("--models: unknown model '" + item + "' (expected some of: " + list + ")");
                }
                if (std::any_of(chosen.begin(), chosen.end(), [&](const ComparedModel& m) { return m.name == item; }))
                  throw InputError("--models: model '" + item + "' given twice");
                chosen.push_back(*it);
              }
              models = chosen;
            }
            for (const auto& m : models) load_model(flags->model, flags->variant, m.params);  // bad sets fail early
            OutputDir out(flags->out);  // checked before the computation; filled only if it succeeds

            std::printf("compare      %s, variant %s, trajectory %s: %d samples over %.3g s\n", flags->model.c_str(),
                        plant.variant.c_str(), flags->trajectory.c_str(), tr.samples(), tr.t.back() - tr.t.front());
            std::printf("reference    MuJoCo %s inverse dynamics of the %s MJCF, thrust and drag at the hubs\n",
                        mj_versionString(), flags->measured.c_str());
            std::printf("models\n");
            std::fflush(stdout);
            const Comparison r = compare_torques(flags->model, plant.variant, tr, models, &std::cout, flags->measured);

            std::vector<std::vector<double>> meas_avg;
            std::vector<std::vector<std::vector<double>>> pred_avg;
            averaged_torques(r, tr, meas_avg, pred_avg);
            write_file(out.staged("trajectory.csv"), trajectory_csv(tr));
            write_file(out.staged("torques.csv"), torques_csv(r, r.measured, r.predicted));
            const size_t stride = std::max<size_t>(1, (r.t.size() + 1999) / 2000);  // at most ~2000 rows
            write_file(out.staged("torques_revolution_averaged.csv"),
                       torques_csv(r, meas_avg, pred_avg, stride));
            write_file(out.staged("errors.csv"), errors_csv(r));
            bool plotted = false;
            if (!flags->no_plots) {
              const bool gnuplot = have_gnuplot();
              write_file(out.staged("plot_envelope.csv"), envelope_csv(r, tr));
              write_file(out.staged("plots.gp"),
                         gnuplot_script(plant, r, gnuplot ? gnuplot_terminal() : "pngcairo"));
              if (gnuplot) plotted = run_gnuplot(out.staging());
              else
                std::fprintf(stderr, "ttgen: warning: gnuplot not found; skipping the plots (run 'gnuplot plots.gp' "
                                     "in %s to make them)\n", flags->out.c_str());
            }
            // What compare writes: an earlier run's plots do not stay beside new CSVs.
            static const std::set<std::string> kFiles = {"trajectory.csv", "torques.csv", "torques_revolution_averaged.csv",
                                                         "errors.csv", "plot_envelope.csv", "plots.gp", "gnuplot.log"};
            out.commit([](const std::string& name) {
              const bool png = name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0;
              for (const char* figure : {"translation_", "base_", "torques_", "arms_"})  // figures()' files
                if (png && name.rfind(figure, 0) == 0) return true;
              return kFiles.count(name) > 0;
            });
            warn_about_sampling(r, tr);

            std::printf("\nerrors against MuJoCo (%s), predicted - measured, N m (N for x, y, z); "
                        "'measured' is the RMS of the measured torque\n", flags->measured.c_str());
            std::printf("revolution-averaged: the error's moving mean over one revolution of the coordinate's "
                        "propeller, taken twice (arm i: gamma_i; base: gamma1)\n");
            for (size_t m = 0; m < models.size(); ++m)
              std::printf("  %-11s %s(rules %s, %s parameters): %s\n", short_label(models[m].name).c_str(),
                          short_label(models[m].name) == models[m].name ? "" : (models[m].name + " ").c_str(),
                          models[m].rules.c_str(), models[m].params.c_str(), models[m].meaning.c_str());
            print_table(r, "RMS error", r.rms);
            print_table(r, "max |error|", r.max);
            print_table(r, "RMS error, revolution-averaged", r.rms_averaged);
            print_table(r, "max |error|, revolution-averaged", r.max_averaged);
            std::printf("\nwrote        %s: trajectory.csv, torques.csv, torques_revolution_averaged.csv, errors.csv%s%s\n",
                        flags->out.c_str(), flags->no_plots ? "" : ", plot_envelope.csv, plots.gp",
                        plotted ? " and the PNG plots" : "");
            std::printf("time         %.3g s\n", seconds_since(t_start));

            const nlohmann::ordered_json j = {
                {"variant", plant.variant}, {"trajectory", flags->trajectory}, {"samples", tr.samples()},
                {"reference", "mujoco-" + flags->measured}, {"coordinates", r.coordinates},
                {"measured_rms", r.measured_rms}, {"measured_max", r.measured_max},
                {"rms_error", json_map(r, r.rms)}, {"max_error", json_map(r, r.max)},
                {"rms_error_revolution_averaged", json_map(r, r.rms_averaged)},
                {"max_error_revolution_averaged", json_map(r, r.max_averaged)}};
            std::printf("%s\n", j.dump().c_str());
            return 0;
          }};
}

}  // namespace ttgen::experiments
