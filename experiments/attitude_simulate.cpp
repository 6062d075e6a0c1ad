// ttgen simulate --variant spherical --experiment yaw-pitch|yaw-roll --controller hierarchical:
// the spherical copter's attitude control (thesis 4.9, Figs. 4.5-4.8). Writes
// DIR/<experiment>_hierarchical_<reference>_<plant>.csv, the gnuplot script and PNGs laid out like
// Figs. 4.5-4.8, prints a table and, last, one JSON line.
#include "report_io.hpp"
#include "attitude.hpp"
#include "commands.hpp"
#include "derivation.hpp"
#include "evaluator.hpp"
#include "model.hpp"
#include "output_dir.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace ttgen::experiments::attitude {
namespace {

using sim::kDeg;
using sim::kRpm;

void require(const std::string& flag, const std::string& v, const std::vector<std::string>& allowed) {
  std::string all;
  for (const auto& a : allowed) {
    if (v == a) return;
    all += (all.empty() ? "" : ", ") + a;
  }
  throw InputError(flag + ": '" + v + "': expected one of " + all);
}

// CSV columns (1-based): 1 t; 2-4 psi_d, theta_d, phi_d; 5-7 psi, theta, phi (deg); per arm i
// (0-based) from 8 + 9 i: alpha_d, alpha, beta_d, beta (deg), gamma_dot_d, gamma_dot (RPM),
// commanded tau_alpha, tau_beta, tau_gamma (N m); then 44-46 tau_B (psi, theta, phi rows, N m);
// 47-52 the wrench [F_B; tau_body] (N, N m).
void write_csv(const std::string& path, const Result& r) {
  std::ofstream o(path);
  o << "t_s,psi_d_deg,theta_d_deg,phi_d_deg,psi_deg,theta_deg,phi_deg";
  for (int i = 1; i <= kArms; ++i)
    o << ",alpha" << i << "_d_deg,alpha" << i << "_deg,beta" << i << "_d_deg,beta" << i << "_deg,gamma_dot" << i
      << "_d_rpm,gamma_dot" << i << "_rpm,tau_alpha" << i << "_Nm,tau_beta" << i << "_Nm,tau_gamma" << i << "_Nm";
  o << ",tauB_psi_Nm,tauB_theta_Nm,tauB_phi_Nm,F_x_N,F_y_N,F_z_N,T_x_Nm,T_y_Nm,T_z_Nm\n";
  char b[64];
  auto put = [&](double v) {
    std::snprintf(b, sizeof b, ",%.7g", v);
    o << b;
  };
  for (const Sample& s : r.log) {
    std::snprintf(b, sizeof b, "%.3f", s.t);
    o << b;
    for (int k = 0; k < 3; ++k) put(s.ref[k] / kDeg);
    for (int k = 0; k < 3; ++k) put(s.q[k] / kDeg);
    for (int i = 0; i < kArms; ++i) {
      const int a = 3 + 3 * i;
      put(s.q_d[a] / kDeg), put(s.q[a] / kDeg), put(s.q_d[a + 1] / kDeg), put(s.q[a + 1] / kDeg);
      put(s.qd_d[a + 2] / kRpm), put(s.qd[a + 2] / kRpm);
      for (int j = 0; j < 3; ++j) put(s.tau_cmd[a + j]);
    }
    for (int k = 0; k < 3; ++k) put(s.tau_cmd[k]);
    for (int k = 0; k < 6; ++k) put(s.wrench[k]);
    o << "\n";
  }
  if (!o) throw std::runtime_error("cannot write " + path);
}

std::string header(const std::string& png, int w, int h, bool cairo) {
  std::ostringstream g;
  if (cairo) g << "set terminal pngcairo size " << w << "," << h << " font 'sans,10'\n";
  else g << "set terminal png size " << w << "," << h << "\n";
  g << "set output '" << png << "'\nset datafile separator ','\nset grid\nset key outside right top\n"
    << "set lmargin at screen 0.08\nset rmargin at screen 0.80\nunset xlabel\n";
  const char* colors[4] = {"#0060ad", "#dd181f", "#009e73", "#e69f00"};
  for (int i = 0; i < 4; ++i)
    g << "set style line " << i + 1 << " lc rgb '" << colors[i] << "' lw 2\nset style line " << i + 11 << " lc rgb '"
      << colors[i] << "' lw 1.5 dt 2\n";
  return g.str();
}

std::vector<std::string> plot(const std::string& dir, const std::string& stem, const Experiment& e,
                              const std::string& what, const Copter& c) {
  const bool cairo = gnuplot_png_terminal() == "pngcairo";
  const std::string csv = stem + ".csv";
  const std::vector<std::string> pngs = {stem + ".png", stem + "_arms.png", stem + "_torque.png"};
  const char* base[3] = {"ψ (yaw)", "θ (pitch)", "φ (roll)"};
  std::ostringstream g;
  // Figs. 4.5/4.7: (a) the three angles over their references, (b) pitch and roll in detail.
  g << header(pngs[0], 1000, 800, cairo) << "set multiplot layout 2,1 title 'Base attitude, " << e.name << ", " << what
    << "'\nset ylabel '(a) attitude (deg)'\nplot ";
  for (int k = 0; k < 3; ++k)
    g << (k ? ", " : "") << "'" << csv << "' using 1:" << 5 + k << " with lines ls " << k + 1 << " title '" << base[k]
      << "', '' using 1:" << 2 + k << " with lines ls " << k + 11 << " title '" << base[k] << " desired'";
  g << "\nset xlabel 'time (s)'\nset ylabel '(b) pitch and roll (deg)'\nplot ";
  for (int k = 1; k < 3; ++k)
    g << (k > 1 ? ", " : "") << "'" << csv << "' using 1:" << 5 + k << " with lines ls " << k + 1 << " title '" << base[k]
      << "', '' using 1:" << 2 + k << " with lines ls " << k + 11 << " title '" << base[k] << " desired'";
  g << "\nunset multiplot\n";
  // Figs. 4.6/4.8: every arm's twist, tilt and propeller speed (set-points dashed).
  g << header(pngs[1], 1000, 1000, cairo) << "set multiplot layout 3,1 title 'Arms, " << e.name << ", " << what
    << " (set-points from the mapper and IK dashed)'\n";
  const char* arm_label[3] = {"twist α_i (deg)", "tilt β_i (deg)", "propeller γ̇_i (RPM)"};
  const char* sym[3] = {"α", "β", "γ̇"};
  for (int j = 0; j < 3; ++j) {
    if (j == 2) g << "set xlabel 'time (s)'\n";
    g << "set ylabel '" << arm_label[j] << "'\nplot ";
    for (int i = 0; i < kArms; ++i) {
      const int col = 8 + 9 * i + 2 * j;
      g << (i ? ", " : "") << "'" << csv << "' using 1:" << col + 1 << " with lines ls " << i + 1 << " title '" << sym[j]
        << i + 1 << "', '' using 1:" << col << " with lines ls " << i + 11 << " title '" << sym[j] << i + 1 << ",d'";
    }
    g << "\n";
  }
  g << "unset xlabel\nunset multiplot\n";
  // Motor torques with their limits.
  g << header(pngs[2], 1000, 1000, cairo) << "set multiplot layout 3,1 title 'Commanded motor torques, " << e.name
    << ", " << what << "'\n";
  const char* tl[3] = {"τ_α (N m)", "τ_β (N m)", "τ_γ (N m)"};
  for (int j = 0; j < 3; ++j) {
    if (j == 2) g << "set xlabel 'time (s)'\n";
    const double lim = c.torque_limit[static_cast<size_t>(3 + j)];
    g << "set ylabel '" << tl[j] << "'\nplot ";
    for (int i = 0; i < kArms; ++i)
      g << (i ? ", " : "") << "'" << csv << "' using 1:" << 14 + 9 * i + j << " with lines ls " << i + 1 << " title 'arm "
        << i + 1 << "'";
    if (std::isfinite(lim)) g << ", " << lim << " with lines lc rgb 'black' dt 2 title 'limit', " << -lim << " with lines lc rgb 'black' dt 2 notitle";
    g << "\n";
  }
  g << "unset xlabel\nunset multiplot\n";
  const std::string gp = stem + ".gp";
  std::ofstream(dir + "/" + gp) << g.str();
  return run_gnuplot(dir, gp) ? pngs : std::vector<std::string>{};
}

// The 15-DOF runs compile the committed headers in; the mapper, IK and limits come from the file.
// So the file's equations (rules, parameter set) must be the header's: a copy with an edited value
// or another arm geometry would otherwise run one model's allocation on another's dynamics.
// Compared at a few random states (the interpreted program against the compiled header).
template <class Gen>
void require_committed(const std::string& file, const std::string& variant, const std::string& rules,
                       const std::string& params, const std::string& header) {
  const Model m = load_model(file, variant, params);
  const Derivation d = derive(m, parse_rule_set(rules), false);
  const NumericEquations eq(d);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0, scale = 0;
  for (int trial = 0; trial < 3; ++trial) {
    double q[kN], qd[kN], M[kN * kN], c[kN], fr[kN], dr[kN], g[kN], M2[kN * kN], c2[kN], f2[kN], d2[kN], g2[kN];
    for (int k = 0; k < kN; ++k) q[k] = u(rng), qd[k] = (k % 3 == 2 && k > 2 ? 300.0 : 1.0) * u(rng);
    eq.evaluate(q, qd, M, c, fr, dr, g);
    Gen::mass_matrix(q, qd, M2);
    Gen::coriolis_times_qd(q, qd, c2);
    Gen::thrust(q, qd, f2);
    Gen::drag(q, qd, d2);
    Gen::gravity(q, qd, g2);
    for (int k = 0; k < kN * kN; ++k) worst = std::max(worst, std::abs(M[k] - M2[k])), scale = std::max(scale, std::abs(M[k]));
    for (int k = 0; k < kN; ++k) {
      const double n = c[k] + fr[k] + dr[k] + g[k], n2 = c2[k] + f2[k] + d2[k] + g2[k];
      worst = std::max(worst, std::abs(n - n2));
      scale = std::max(scale, std::abs(n));
    }
  }
  if (!(worst <= 1e-9 * scale))
    throw InputError(file + ": variants." + variant + ", rules " + rules + ", parameter_sets." + params +
                     ": not the equations of the committed header " + header +
                     " that the spherical experiments run (largest difference " + std::to_string(worst) +
                     "); change models/twist_tilt.yaml itself, then scripts/regenerate and scripts/build");
}

}  // namespace

int run_cli(const CliFlags& f) {
  require("--experiment", f.experiment, experiment_names());
  require("--controller", f.controller, {"hierarchical"});
  require("--plant", f.plant, {"exact-cad", "exact", "mujoco"});
  require("--reference", f.reference, {"thesis", "full", "printed"});
  if (f.params != "cad")
    throw InputError("--params: the spherical plant is the committed header twist_tilt_spherical_exact_cad.hpp: "
                     "only 'cad' (for another set add it to generated/targets.txt, regenerate and rebuild)");
  if (f.controller_params != "ideal" && f.controller_params != "cad")
    throw InputError("--controller-params: the controller's model is a committed header, "
                     "twist_tilt_spherical_thesis_ideal.hpp or twist_tilt_spherical_thesis_cad.hpp: 'ideal' or 'cad'");
  require("--controller-rules", f.controller_rules, {"thesis", "thesis-ch3", "exact"});
  require("--allocation", f.allocation, {"thesis", "robust"});
  const rt::ArmIk ik = f.allocation == "robust" ? rt::ArmIk::DampedLeastSquares : rt::ArmIk::Atan;
  if (f.controller_rules != "thesis" && f.controller_params != "cad")
    throw InputError("--controller-rules: '" + f.controller_rules + "' is the committed header twist_tilt_spherical_" +
                     (f.controller_rules == "exact" ? "exact" : "thesis_ch3") + "_cad.hpp: it needs --controller-params cad");
  const double ratio = f.plant_hz / f.controller_hz;
  if (!(f.plant_hz > 0) || !(f.controller_hz > 0) || std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
    throw InputError("--plant-hz: expected a positive integer multiple of a positive --controller-hz");
  OutputDir out(f.out);  // checked before the run; filled only if it succeeds

  const Model model = load_model(f.model, f.variant, f.params);
  if (model.size() != kN)
    throw InputError(f.model + ": variants." + model.variant + ": the attitude experiments need the 15-DOF spherical copter");
  static const char* names[kN] = {"psi", "theta", "phi", "alpha1", "beta1", "gamma1", "alpha2", "beta2",
                                  "gamma2", "alpha3", "beta3", "gamma3", "alpha4", "beta4", "gamma4"};
  for (int i = 0; i < kN; ++i)
    if (model.coordinates[static_cast<size_t>(i)].name != names[i])
      throw InputError(f.model + ": variants." + model.variant + ": coordinate " + std::to_string(i) + " is '" +
                       model.coordinates[static_cast<size_t>(i)].name + "', the committed headers' is '" + names[i] + "'");
  require_committed<ExactCadModel>(f.model, model.variant, "exact", "cad", "twist_tilt_spherical_exact_cad.hpp");
  const Copter c = copter_from_model(model);
  if (c.arms.size() != static_cast<size_t>(kArms)) throw InputError(f.model + ": the attitude experiments need four arms");

  const Experiment e = make_experiment(f.experiment);
  Options o;
  o.plant_hz = f.plant_hz;
  o.controller_hz = f.controller_hz;
  o.reference = f.reference == "full"      ? rt::AttitudeReference::Full
                : f.reference == "printed" ? rt::AttitudeReference::Printed
                                           : rt::AttitudeReference::Thesis;
  const std::string plant = f.plant == "mujoco" ? "mujoco" : "exact-cad";
  const auto t0 = std::chrono::steady_clock::now();
  const auto run_with = [&](auto gen) {
    const std::string header = "twist_tilt_spherical_" + (f.controller_rules == "thesis-ch3" ? std::string("thesis_ch3")
                                                                                             : f.controller_rules) +
                               "_" + f.controller_params + ".hpp";
    require_committed<decltype(gen)>(f.model, model.variant, f.controller_rules, f.controller_params, header);
    Controller<decltype(gen)> controller;
    if (!controller.configure(controller_config<decltype(gen)>(c, o.reference, o.controller_hz, ik)))
      throw InputError(f.model + ": the arms' allocation matrix does not have rank 6");
    if (plant == "mujoco") return simulate(MujocoPlant(model, 1.0 / o.plant_hz), controller, e, c, o);
    return simulate(ExactPlant{}, controller, e, c, o);
  };
  const Result r = f.controller_rules == "exact"        ? run_with(ExactCadModel{})
                   : f.controller_rules == "thesis-ch3" ? run_with(ThesisCh3CadModel{})
                   : f.controller_params == "cad" ? run_with(ControlModelCad{})
                                                  : run_with(ControlModel{});
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string stem = f.experiment + "_hierarchical_" + f.reference + "_" + plant +
                           (f.controller_params == "ideal" ? "" : "_controller-" + f.controller_params) +
                           (f.controller_rules == "thesis" ? "" : "_rules-" + f.controller_rules) +
                           (f.allocation == "thesis" ? "" : "_allocation-" + f.allocation);
  write_csv(out.staged(stem + ".csv"), r);
  std::vector<std::string> pngs = plot(out.staging(), stem, e, "reference " + f.reference + ", plant " + plant, c);
  // This run's files of an earlier run (other experiments', references' and plants' stay).
  out.commit([&](const std::string& name) { return name.rfind(stem + ".", 0) == 0 || name.rfind(stem + "_", 0) == 0; });
  const std::string csv = out.final_path(stem + ".csv");
  for (auto& p : pngs) p = out.final_path(p);

  const Metrics& m = r.metrics;
  std::printf("experiment %s, controller hierarchical (computed torque 4.294 on the thesis-rules spherical model, "
              "wrench mapper 2.27, arm IK)\n",
              e.name.c_str());
  std::printf("controller model: %s rules, %s parameters (committed header)\n", f.controller_rules.c_str(),
              f.controller_params.c_str());
  std::printf("plant      %s, %g Hz (RK4), controller %g Hz, zero-order hold, torques clipped at the file's limits\n",
              plant == "mujoco" ? "MuJoCo on the MJCF of the model, cad" : "exact/cad 15-DOF (committed header)",
              o.plant_hz, o.controller_hz);
  std::printf("reference  %s; %g of %g s simulated in %.1f s\n",
              o.reference == rt::AttitudeReference::Full ? "full (rates and accelerations fed forward through the hierarchy)"
              : o.reference == rt::AttitudeReference::Printed
                  ? "4.298 to the letter (base rates 0, no accelerations, no arm rates)"
                  : "thesis (4.294 without the base's acceleration; base rates from the trajectory; the arm set-points' rates and accelerations)",
              r.simulated_s, e.duration, wall);
  std::printf("wrote      %s", csv.c_str());
  for (const auto& p : pngs) std::printf(", %s", p.c_str());
  std::printf("\n\n");
  std::printf("max attitude error        %8.3f deg\n", m.max_attitude_error / kDeg);
  std::printf("RMS attitude error        %8.3f deg\n", m.rms_attitude_error / kDeg);
  std::printf("max arm error (vs IK)     %8.3f deg\n", m.max_arm_error / kDeg);
  std::printf("set-point roughness       %8.3f deg/s^2\n", m.setpoint_roughness / kDeg);
  std::printf("%-10s %12s %12s %12s %12s\n", "joint", "peak (N m)", "applied", "limit", "saturated s");
  for (int i = 3; i < kN; ++i)
    std::printf("%-10s %12.4f %12.4f %12.4f %12.3f\n", c.coordinates[static_cast<size_t>(i)].c_str(), m.peak_torque[i],
                m.peak_torque_applied[i], c.torque_limit[static_cast<size_t>(i)], m.saturated_s[i]);
  std::printf("bounded                   %s\n", m.bounded() ? "yes" : "NO");

  using nlohmann::ordered_json;
  const auto finite = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  const auto per_joint = [&](const double* v) {
    ordered_json o = ordered_json::object();
    for (int i = 3; i < kN; ++i) o[c.coordinates[static_cast<size_t>(i)]] = finite(v[i]);
    return o;
  };
  ordered_json j = {{"experiment", e.name}, {"controller", "hierarchical"}, {"variant", model.variant},
                    {"plant", plant}, {"reference", f.reference}, {"model", f.model}, {"params", f.params},
                    {"controller_params", f.controller_params},
                    {"controller_rules", f.controller_rules}, {"allocation", f.allocation}, {"integrator", "rk4"},
                    {"plant_rate_hz", o.plant_hz}, {"controller_rate_hz", o.controller_hz},
                    {"duration_s", e.duration}, {"simulated_s", r.simulated_s},
                    {"max_attitude_error_deg", finite(m.max_attitude_error / kDeg)},
                    {"rms_attitude_error_deg", finite(m.rms_attitude_error / kDeg)},
                    {"max_arm_error_deg", finite(m.max_arm_error / kDeg)},
                    {"setpoint_roughness", finite(m.setpoint_roughness / kDeg)},
                    {"setpoint_roughness_unit", "deg/s^2"},
                    {"peak_torque", per_joint(m.peak_torque)},
                    {"peak_torque_applied", per_joint(m.peak_torque_applied)},
                    {"torque_limit", per_joint(c.torque_limit.data())},
                    {"saturated_s", per_joint(m.saturated_s)}, {"bounded", m.bounded()},
                    {"wall_s", wall}, {"csv", csv}, {"png", pngs}};
  std::printf("%s\n", j.dump().c_str());
  return m.bounded() ? 0 : 1;
}

}  // namespace ttgen::experiments::attitude
