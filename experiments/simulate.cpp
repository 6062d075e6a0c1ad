// ttgen simulate: the quarter copter's closed loop (thesis 3.1.2, 3.3), SISO against MIMO.
//
// Runs one experiment with one controller, writes DIR/<experiment>_<controller>.csv, the gnuplot
// script and PNG plot(s) laid out like the thesis's figures, prints a table and, as the last line,
// one JSON object. Plant and controller come from the model file given, derived when the command
// runs (no generated header, no rebuild): the plant is its exact equations with --params, the
// MIMO controller's model its thesis-ch3 equations with --controller-params, the SISO laws' simplified
// models and the torque limits its parameter values.
#include "commands.hpp"
#include "derivation.hpp"
#include "evaluator.hpp"
#include "model.hpp"
#include "output_dir.hpp"
#include "report.hpp"

// lqr.hpp's Eigen decompositions trip GCC's -Wmaybe-uninitialized inside Eigen itself.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "quarter.hpp"
#pragma GCC diagnostic pop
#include "simulate_flags.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ttgen::experiments {
namespace {

namespace rt = ttgen::runtime;
namespace sim = ttgen::experiments::quarter;

using Flags = SimulateFlags;

const char* kAxis[3] = {"alpha", "beta", "gamma"};

// ---- The model file's equations at run time ---------------------------------------------------

// The experiments are for one arm: twist, tilt and a fast propeller joint, in that order.
void require_one_arm(const Model& m) {
  const bool ok = m.size() == 3 && m.coordinates[0].type == JointType::Revolute &&
                  m.coordinates[1].type == JointType::Revolute && m.coordinates[2].fast;
  if (!ok)
    throw InputError(m.file + ": variants." + m.variant +
                     ": the quarter-copter experiments need one arm: three coordinates, twist, tilt and a fast "
                     "propeller joint (--variant names such a variant)");
}

// A derivation of the file, with its model kept alive (Derivation points to it).
struct Derived {
  std::unique_ptr<Model> model;
  Derivation d;
  double seconds = 0;
};
Derived derive_file(const Flags& f, const std::string& params, const std::string& rules) {
  const auto t0 = std::chrono::steady_clock::now();
  Derived r;
  r.model = std::make_unique<Model>(load_model(f.model, f.variant, params));
  require_one_arm(*r.model);
  r.d = derive(*r.model, parse_rule_set(rules), /*run_checks=*/false);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// The equations with the interface of a generated header's Equations (what the controllers take),
// evaluated from the derived program. One evaluation serves the five calls of a control step.
class FileEquations {
 public:
  static constexpr int kSize = 3;
  static constexpr bool kRuntimeParams = false;
  explicit FileEquations(const Derivation& d) : eq_(std::make_shared<NumericEquations>(d)) {}
  void mass_matrix(const double* q, const double* qd, double* M) const { update(q, qd), copy(v_.M, M, 9); }
  void coriolis_times_qd(const double* q, const double* qd, double* o) const { update(q, qd), copy(v_.Cqd, o, 3); }
  void thrust(const double* q, const double* qd, double* o) const { update(q, qd), copy(v_.f, o, 3); }
  void drag(const double* q, const double* qd, double* o) const { update(q, qd), copy(v_.d, o, 3); }
  void gravity(const double* q, const double* qd, double* o) const { update(q, qd), copy(v_.g, o, 3); }

 private:
  struct Values {
    double q[3], qd[3], M[9], Cqd[3], f[3], d[3], g[3];
  };
  static void copy(const double* from, double* to, int n) { std::copy(from, from + n, to); }
  void update(const double* q, const double* qd) const {
    if (valid_ && std::equal(q, q + 3, v_.q) && std::equal(qd, qd + 3, v_.qd)) return;
    std::copy(q, q + 3, v_.q);
    std::copy(qd, qd + 3, v_.qd);
    eq_->evaluate(q, qd, v_.M, v_.Cqd, v_.f, v_.d, v_.g);
    valid_ = true;
  }
  std::shared_ptr<const NumericEquations> eq_;
  mutable Values v_{};
  mutable bool valid_ = false;
};

// The exact equations of the file as the plant: M(q) qdd = tau - (C qd + f + d + g).
class FilePlant {
 public:
  explicit FilePlant(const Derivation& d) : eq_(d) {}
  sim::Vec3 acceleration(const sim::Vec3& q, const sim::Vec3& qd, const sim::Vec3& tau) const {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> M;
    sim::Vec3 cqd, f, d, g;
    eq_.evaluate(q.data(), qd.data(), M.data(), cqd.data(), f.data(), d.data(), g.data());
    return M.ldlt().solve(tau - cqd - f - d - g);
  }

 private:
  NumericEquations eq_;
};

double parameter(const Model& m, const std::string& name, const char* needed_by) {
  const auto it = m.parameter_set.values.find(name);
  if (it == m.parameter_set.values.end())
    throw InputError(m.file + ": parameter_sets." + m.parameter_set.name + ": " + needed_by + " needs parameter '" +
                     name + "'");
  return it->second;
}

// The simplified models 3.1-3.3 the SISO laws are designed on, from the file's values: twist
// I_A^x + I_S^x, tilt I_S^y + m_P l_P^2, propeller I_P^z, drag c_t (the thesis's arm parameters).
rt::SimplifiedModel<double> simplified_model(const Model& m) {
  const char* why = "the SISO laws' simplified models (eq. 3.1-3.3)";
  const auto p = [&](const char* name) { return parameter(m, name, why); };
  return {{p("I_A_xx") + p("I_S_xx"), p("I_S_yy") + p("m_P") * p("l_P") * p("l_P"), p("I_P_zz")}, p("c_t")};
}

// Each actuated joint's torque_limit parameter (no limit where the file gives none).
rt::TorqueLimits<double> torque_limits(const Model& m) {
  rt::TorqueLimits<double> lim;
  for (int i = 0; i < 3; ++i) {
    const Coordinate& c = m.coordinates[i];
    lim.max[i] = c.torque_limit.empty() ? INFINITY : parameter(m, c.torque_limit, "the torque limit");
  }
  return lim;
}

std::string num(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// ---- CSV ------------------------------------------------------------------------------------

void write_csv(const std::string& path, const sim::Result& r) {
  CsvWriter csv(path, {"t_s", "alpha_d_deg", "beta_d_deg", "gamma_dot_d_rpm", "alpha_deg", "beta_deg", "gamma_rad",
                       "alpha_dot_deg_s", "beta_dot_deg_s", "gamma_dot_rpm", "tau_cmd_alpha_Nm", "tau_cmd_beta_Nm",
                       "tau_cmd_gamma_Nm", "tau_alpha_Nm", "tau_beta_Nm", "tau_gamma_Nm", "v_alpha_Nm", "v_beta_Nm",
                       "v_gamma_Nm"});
  for (const sim::Sample& s : r.log) {
    csv << s.t << s.ref.q[0] / kDeg << s.ref.q[1] / kDeg << s.ref.qd[2] / kRpm << s.q[0] / kDeg << s.q[1] / kDeg << s.q[2]
        << s.qd[0] / kDeg << s.qd[1] / kDeg << s.qd[2] / kRpm;
    for (const double* v : {s.tau_cmd, s.tau, s.feedback})
      for (int i = 0; i < 3; ++i) csv << v[i];
    csv.end_row();
  }
  csv.close();
}

// ---- Plots (gnuplot) --------------------------------------------------------------------------
// CSV columns (1-based): 1 t, 2-4 references, 5 alpha, 6 beta, 7 gamma, 8-9 rates, 10 gamma_dot,
// 11-13 commanded torques, 14-16 applied torques, 17-19 state-feedback torques.

// Figs. 3.4-3.6: the stepped quantity over its reference, then the motor's torque with its limit.
std::string step_script(const std::string& csv, const std::string& png, int c, const std::string& title, double limit) {
  const int y = c == 2 ? 10 : 5 + c, yd = 2 + c;
  const int tc = 11 + c, ta = 14 + c, tv = 17 + c;
  const char* sym[3] = {"α", "β", "γ̇"};
  std::ostringstream g;
  g << gnuplot_page(png, 1000, 700) << "set multiplot layout 2,1" << title << "\n"
    << "set ylabel '" << (c == 2 ? "propeller speed (RPM)" : c == 0 ? "twist angle (deg)" : "tilt angle (deg)")
    << "'\nplot '" << csv << "' using 1:" << y << " with lines ls 1 title '" << sym[c] << "', '' using 1:" << yd
    << " with lines ls 9 title '" << sym[c] << "_d'";
  if (c == 0) g << ", '' using 1:6 with lines ls 10 title 'β (β_d = 0)'";
  if (c == 1) g << ", '' using 1:5 with lines ls 10 title 'α (α_d = 0)'";
  const char* sub[3] = {"α", "β", "γ"};
  g << "\nset xlabel 'time (s)'\nset ylabel 'torque (N m)'\n"
    << "plot '" << csv << "' using 1:" << tv << " with lines ls 13 title 'v_" << sub[c] << " (state feedback)', '' using 1:"
    << tc << " with lines ls 2 title 'τ_" << sub[c] << " commanded', '' using 1:" << ta
    << " with lines ls 1 title 'τ_" << sub[c] << " applied', " << limit << " with lines ls 9 title 'max torque', " << -limit
    << " with lines ls 9 notitle\nunset multiplot\n";
  return g.str();
}

// Fig. 3.7 / 3.10: the three tracked quantities over their references.
std::string square_script(const std::string& csv, const std::string& png, const std::string& title) {
  std::ostringstream g;
  g << gnuplot_page(png, 1000, 900) << "set multiplot layout 3,1" << title << "\n"
    << "set ylabel 'α (deg)'\nplot '" << csv << "' using 1:5 with lines ls 1 title 'α', '' using 1:2 with lines ls 9 title 'α_d'\n"
    << "set ylabel 'β (deg)'\nplot '" << csv << "' using 1:6 with lines ls 1 title 'β', '' using 1:3 with lines ls 9 title 'β_d'\n"
    << "set xlabel 'time (s)'\nset ylabel 'γ̇ (RPM)'\nplot '" << csv
    << "' using 1:10 with lines ls 1 title 'γ̇', '' using 1:4 with lines ls 9 title 'γ̇_d'\nunset multiplot\n";
  return g.str();
}

// Fig. 3.11: the commanded torques with the motors' limits.
std::string torque_script(const std::string& csv, const std::string& png, const std::string& title,
                          const rt::TorqueLimits<double>& lim) {
  std::ostringstream g;
  g << gnuplot_page(png, 1000, 900) << "set multiplot layout 3,1" << title << "\n";
  const char* label[3] = {"τ_α (N m)", "τ_β (N m)", "τ_γ (N m)"};
  for (int i = 0; i < 3; ++i) {
    if (i == 2) g << "set xlabel 'time (s)'\n";
    g << "set yrange [" << -1.4 * lim.max[i] << ":" << 1.4 * lim.max[i] << "]\n";
    g << "set ylabel '" << label[i] << "'\nplot '" << csv << "' using 1:" << 11 + i
      << " with lines ls 2 title 'commanded', '' using 1:" << 14 + i << " with lines ls 1 title 'applied', "
      << lim.max[i] << " with lines ls 9 title 'max torque', " << -lim.max[i] << " with lines ls 9 notitle\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

// Writes the script next to the CSV and runs gnuplot in DIR; returns the PNG names made.
std::vector<std::string> plot(const std::string& dir, const std::string& stem, const sim::Experiment& e,
                              const std::string& controller, const rt::TorqueLimits<double>& lim, const std::string& run) {
  const std::string csv = stem + ".csv", ctrl = controller == "siso" ? "SISO" : "MIMO";
  std::string script;
  std::vector<std::string> pngs;
  if (e.step_coordinate >= 0) {
    const char* what[3] = {"twist angle", "tilt angle", "propeller speed"};
    pngs = {stem + ".png"};
    script = step_script(csv, pngs[0], e.step_coordinate,
                         figure_title(std::string("Step response of the ") + what[e.step_coordinate] + ", " + ctrl + " controller", run),
                         lim.max[e.step_coordinate]);
  } else {
    pngs = {stem + ".png", stem + "_torque.png"};
    script = square_script(csv, pngs[0], figure_title("Square trajectory, " + ctrl + " controller", run)) +
             torque_script(csv, pngs[1], figure_title("Motor torques, square trajectory, " + ctrl + " controller", run),
                           lim);
  }
  const std::string gp = stem + ".gp";
  std::ofstream(dir + "/" + gp) << script;
  return run_gnuplot(dir, gp) ? pngs : std::vector<std::string>{};
}

// ---- Report ---------------------------------------------------------------------------------

void print_table(const sim::Metrics& m, const rt::TorqueLimits<double>& lim) {
  auto opt_deg = [](const std::optional<double>& v) { return v ? num(*v / kDeg, "%.3f") + " deg" : std::string("n/a"); };
  std::printf("max |beta - beta_d| while alpha moves   %s\n", opt_deg(m.max_beta_dev_during_alpha).c_str());
  std::printf("max |alpha - alpha_d| while beta moves  %s\n", opt_deg(m.max_alpha_dev_during_beta).c_str());
  std::printf("%-26s %12s %12s %12s\n", "", "alpha", "beta", "gamma");
  std::printf("%-26s %8.3f deg %8.3f deg %8.2f rpm\n", "RMS error (gamma: speed)", m.rms_error[0] / kDeg,
              m.rms_error[1] / kDeg, m.rms_error[2] / kRpm);
  std::printf("%-26s %8.4f N m %8.4f N m %8.4f N m\n", "peak |torque| commanded", m.peak_torque_cmd[0],
              m.peak_torque_cmd[1], m.peak_torque_cmd[2]);
  std::printf("%-26s %8.4f N m %8.4f N m %8.4f N m\n", "peak |torque| applied", m.peak_torque[0], m.peak_torque[1],
              m.peak_torque[2]);
  std::printf("%-26s %8.4f N m %8.4f N m %8.4f N m\n", "torque limit", lim.max[0], lim.max[1], lim.max[2]);
  std::printf("%-26s %10.3f s %10.3f s %10.3f s\n", "time in saturation", m.saturated_s[0], m.saturated_s[1],
              m.saturated_s[2]);
  if (m.step) {
    const sim::StepMetrics& s = *m.step;
    std::printf("step: rise time (10-90%%) %.3f s, overshoot %.1f %%, settling time (2%%) %.3f s\n", s.rise_time_s,
                100.0 * s.overshoot, s.settling_time_s);
  }
  std::printf("bounded                                 %s\n", m.bounded() ? "yes" : "NO");
}

// The last line: every figure of the run, SI units as named in the keys; non-finite numbers are null.
std::string json(const Flags& f, const sim::Experiment& e, const sim::Result& r, const std::string& csv,
                 const std::vector<std::string>& pngs, const rt::TorqueLimits<double>& lim) {
  using nlohmann::ordered_json;
  const sim::Metrics& m = r.metrics;
  const auto finite = json_number;
  const auto opt_deg = [&](const std::optional<double>& v) { return v ? finite(*v / kDeg) : ordered_json(nullptr); };
  const auto per_motor = [&](const double* v) {
    return ordered_json{{"alpha", finite(v[0])}, {"beta", finite(v[1])}, {"gamma", finite(v[2])}};
  };
  ordered_json j = {{"experiment", e.name}, {"controller", f.controller}, {"plant", f.plant},
                    {"model", f.model}, {"params", f.params}, {"controller_params", f.controller_params},
                    {"reference", f.reference}, {"integrator", "rk4"}, {"plant_rate_hz", f.plant_hz},
                    {"controller_rate_hz", f.controller_hz}, {"duration_s", e.duration},
                    {"simulated_s", r.simulated_s},
                    {"max_beta_dev_during_alpha_deg", opt_deg(m.max_beta_dev_during_alpha)},
                    {"max_alpha_dev_during_beta_deg", opt_deg(m.max_alpha_dev_during_beta)},
                    {"rms_error", {{"alpha_deg", finite(m.rms_error[0] / kDeg)},
                                   {"beta_deg", finite(m.rms_error[1] / kDeg)},
                                   {"gamma_dot_rpm", finite(m.rms_error[2] / kRpm)}}},
                    {"peak_torque", per_motor(m.peak_torque_cmd)}, {"peak_torque_applied", per_motor(m.peak_torque)},
                    {"torque_limit", per_motor(lim.max)}, {"saturated_s", per_motor(m.saturated_s)},
                    {"bounded", m.bounded()}};
  if (m.step) {
    const sim::StepMetrics& s = *m.step;
    const double unit = e.step_coordinate == 2 ? kRpm : kDeg;
    j["step"] = {{"coordinate", e.step_coordinate == 2 ? "gamma_dot" : kAxis[e.step_coordinate]},
                 {"unit", e.step_coordinate == 2 ? "rpm" : "deg"}, {"initial", finite(s.initial / unit)},
                 {"target", finite(s.target / unit)}, {"final_error", finite(s.final_error / unit)},
                 {"rise_time_s", finite(s.rise_time_s)}, {"overshoot_pct", finite(100.0 * s.overshoot)},
                 {"settling_time_s", finite(s.settling_time_s)}};
  }
  j["csv"] = csv;
  j["png"] = pngs;
  return j.dump();
}

int run(const Flags& f) {
  // The hierarchical controller (thesis 4.9 spherical, 5.3 free): experiments/attitude_simulate.cpp.
  if (f.variant == "spherical" || f.controller == "hierarchical") {
    if (f.controller != "hierarchical")
      throw InputError("--controller: '" + f.controller + "': the spherical copter's controller is 'hierarchical' (and --variant full's)");
    Flags a = f;
    if (a.variant.empty()) a.variant = "spherical";
    return attitude::run_cli(a);
  }
  require_member("--experiment", f.experiment, sim::experiment_names());
  require_member("--controller", f.controller, {"siso", "mimo"});
  require_member("--plant", f.plant, {"exact", "exact-cad", "simplified"});
  require_member("--reference", f.reference, {"thesis", "full"});
  if (f.profile != "ideal")
    throw InputError("--profile: '" + f.profile + "': the one-arm experiments fly the ideal profile only (the realistic "
                     "one's estimator is the spherical and free copters')");
  require_plant_params(f);
  loop_rates(f);
  OutputDir out(f.out);  // checked before the run; filled only if it succeeds

  // Plant and controller from the file: the plant's exact equations, the controller's thesis-ch3
  // equations (MIMO) or simplified models (SISO), each with its own parameter set.
  const Derived plant = derive_file(f, f.params, "exact");
  const Derived control = derive_file(f, f.controller_params, "thesis-ch3");
  const rt::TorqueLimits<double> limits = torque_limits(*plant.model);
  const rt::SimplifiedModel<double> simplified = simplified_model(*control.model);

  const sim::Experiment e = sim::make_experiment(f.experiment);
  sim::Options o;
  o.plant_hz = f.plant_hz;
  o.controller_hz = f.controller_hz;
  o.full_reference = f.reference == "full";
  o.limits = limits;
  const auto run_on = [&](const auto& p) {
    if (f.controller == "siso") return sim::simulate(p, rt::SisoController<double>(rt::design_siso_gains(), simplified), e, o);
    const FileEquations model(control.d);
    return sim::simulate(p, rt::ComputedTorqueController<FileEquations>(rt::design_mimo_gains(), model), e, o);
  };
  const sim::Result r = f.plant == "simplified" ? run_on(sim::SimplifiedPlant{simplified_model(*plant.model)})
                                                : run_on(FilePlant(plant.d));

  const std::string stem = f.experiment + "_" + f.controller;
  write_csv(out.staged(stem + ".csv"), r);
  const std::string run = f.model + " (" + plant.model->variant + "), plant " + f.plant + "/" + f.params +
                          ", controller's model " + control.model->parameter_set.name + ", reference " + f.reference;
  std::vector<std::string> pngs = plot(out.staging(), stem, e, f.controller, limits, run);
  // This experiment's files of an earlier run (another experiment's stay).
  out.commit([&](const std::string& name) { return name.rfind(stem + ".", 0) == 0 || name.rfind(stem + "_", 0) == 0; });
  const std::string csv = out.final_path(stem + ".csv");
  for (auto& p : pngs) p = out.final_path(p);

  std::printf("experiment %s, controller %s (%s)\n", e.name.c_str(), f.controller.c_str(),
              f.controller == "siso" ? "decoupled SISO laws 3.10-3.12" : "computed torque 3.65 on the thesis-ch3 model");
  std::printf("model      %s, variant %s, derived now: plant parameters %s (%.2f s), controller parameters %s (%.2f s)\n",
              f.model.c_str(), plant.model->variant.c_str(), f.params.c_str(), plant.seconds,
              f.controller_params.c_str(), control.seconds);
  std::printf("plant      %s, RK4 at %g Hz (step %g ms); controller at %g Hz, zero-order hold; torques clipped at "
              "the file's torque limits\n",
              f.plant == "simplified" ? "simplified models 3.1-3.3" : "exact model", f.plant_hz, 1e3 / f.plant_hz,
              f.controller_hz);
  std::printf("reference  %s; %g s simulated\n",
              o.full_reference ? "full (positions, speeds and accelerations)"
                               : "as the thesis (alpha_d, beta_d, gamma_dot_d; the rest zero)",
              r.simulated_s);
  std::printf("wrote      %s", csv.c_str());
  for (const auto& p : pngs) std::printf(", %s", p.c_str());
  std::printf("\n\n");
  print_table(r.metrics, limits);
  std::printf("%s\n", json(f, e, r, csv, pngs, limits).c_str());
  return r.metrics.bounded() ? 0 : 1;
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "closed-loop control experiments of the thesis on any model file: one arm (ch. 3, SISO or MIMO), the "
      "spherical copter's attitude (ch. 4) and the free copter's flight (ch. 5) with the hierarchical controller, "
      "any number of twist-tilt arms. The plant and the controller's model come from --model when the command runs "
      "(the copters' compiled on first use and cached: ttgen cache). Writes CSV, gnuplot scripts and PNGs into "
      "--out; prints a table and, last, one JSON line.");
  cmd->add_option("--model", f->model, "model file")->capture_default_str();
  cmd->add_option("--variant", f->variant, "variant with one arm: twist, tilt, propeller (default: the file's default); spherical (ch. 4: the base on a spherical joint) | full (ch. 5: the base free) for --controller hierarchical, any number of twist-tilt arms");
  cmd->add_option("--params", f->params, "parameter set of the plant")->capture_default_str();
  cmd->add_option("--controller-params", f->controller_params, "parameter set of the controller's model")
      ->capture_default_str();
  cmd->add_option("--controller-rules", f->controller_rules,
                  "--variant spherical|full: thesis (the thesis's approximations, as in 4.9) | thesis-ch3 (every Coriolis "
                  "term, no propeller angle: the `full` reference's 1 deg configuration) | exact (the plant's own "
                  "model); every rule set and parameter set is compiled for the file at run time (cached)")
      ->capture_default_str();
  cmd->add_option("--allocation", f->allocation,
                  "--variant spherical|full: thesis (A+, then each arm's atan2 inverse kinematics) | robust (the wrench "
                  "and the arms' set-points together, by damped least squares from the previous set-points: smooth "
                  "through a 90 deg tilt and a vanishing thrust)")
      ->capture_default_str();
  cmd->add_option("--experiment", f->experiment, "square | step-propeller | step-tilt | step-twist (one arm); yaw-pitch | yaw-roll | roll-90 (--variant spherical|full); level-square | payload | rotor-failure (--variant full)")
      ->required();
  cmd->add_option("--controller", f->controller, "siso | mimo (one arm); hierarchical (--variant spherical|full)")->required();
  cmd->add_option("--out", f->out, "output directory (created if missing)")->required();
  cmd->add_option("--plant", f->plant,
                  "exact | simplified (eq. 3.1-3.3, the plant of Figs. 3.4-3.6) | exact-cad (= exact, --params cad) | "
                  "mujoco (--variant spherical|full: MuJoCo on the model's MJCF)")
      ->capture_default_str();
  cmd->add_option("--reference", f->reference,
                  "thesis (alpha_d, beta_d, gamma_dot_d only) | full (with speeds and accelerations) | printed "
                  "(--controller hierarchical: eq. 4.298 to the letter, no set-point rates or accelerations)")
      ->capture_default_str();
  cmd->add_option("--plant-hz", f->plant_hz, "RK4 rate of the plant")->capture_default_str();
  cmd->add_option("--monte-carlo", f->monte_carlo,
                  "--controller hierarchical: also N runs on the exact plant with every parameter but gravity and "
                  "the torque limits scaled by a random factor in [1 - perturb, 1 + perturb] (the controller stays "
                  "nominal), on every core")
      ->capture_default_str();
  cmd->add_option("--perturb", f->perturb, "the Monte Carlo runs' relative parameter spread")->capture_default_str();
  cmd->add_option("--seed", f->seed, "the Monte Carlo runs' first random seed (run i uses seed + i)")
      ->capture_default_str();
  cmd->add_flag("--noise", f->noise,
                "--variant spherical|full: white sensor noise on what the controller measures (attitude.hpp's "
                "SensorNoise)");
  cmd->add_option("--profile", f->profile,
                  "--variant spherical|full: ideal (the controller reads the true state, its torques act at once) | "
                  "realistic (a state estimator on an IMU, motion capture, encoders and ESC telemetry; the motors' "
                  "drives and one period of delay; docs/CONTROL.md)")
      ->capture_default_str();
  cmd->add_option("--hardware", f->hardware,
                  "--profile realistic: a YAML file of the sensors' and drives' figures that differ from the defaults "
                  "(sensors: {fix_latency: 0.02, ...}, actuators: {delay_periods: 2, ...}; docs/ESTIMATION.md)");
  cmd->add_option("--controller-hz", f->controller_hz, "controller rate (zero-order hold)")->capture_default_str();
  return {cmd, [f] {
            try {
              return run(*f);
            } catch (const InputError&) {
              throw;
            } catch (const std::exception& e) {
              std::fprintf(stderr, "ttgen: simulate: %s\n", e.what());
              return 1;
            }
          }};
}

namespace {
std::string one_of(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? (i + 1 == v.size() ? " or " : ", ") : "") + v[i];
  return s;
}
}  // namespace

void require_member(const std::string& flag, const std::string& value, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (value == a) return;
  throw InputError(flag + ": '" + value + "': expected " + one_of(allowed));
}

void require_plant_params(const SimulateFlags& f) {
  if (f.plant == "exact-cad" && f.params != "cad")
    throw InputError("--plant: 'exact-cad' is the exact plant with --params cad; for another set use --plant exact");
}

LoopRates loop_rates(const SimulateFlags& f) {
  for (const auto& [flag, hz] : {std::pair{"--plant-hz", f.plant_hz}, std::pair{"--controller-hz", f.controller_hz}})
    if (!(hz > 0.0) || !std::isfinite(hz)) throw InputError(std::string(flag) + ": expected a positive rate in Hz");
  const double ratio = f.plant_hz / f.controller_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
    throw InputError("--plant-hz: expected an integer multiple of --controller-hz");
  return {f.plant_hz, f.controller_hz};
}

}  // namespace ttgen::experiments
