// ttgen simulate --variant spherical|full --experiment ... --controller hierarchical: the spherical
// copter's attitude control (thesis 4.9, Figs. 4.5-4.8) and the free copter's 6-DOF flight (5.3,
// Figs. 5.3-5.11). Writes DIR/<experiment>_hierarchical_<reference>_<plant>[...].csv, the gnuplot
// script and PNGs laid out like the figures, prints a table and, last, one JSON line.
#include "profile_file.hpp"
#include "report.hpp"
#include "attitude.hpp"
#include "commands.hpp"
#include "simulate_flags.hpp"
#include "derivation.hpp"
#include "evaluator.hpp"
#include "model.hpp"
#include "output_dir.hpp"
#include "progress.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

namespace ttgen::experiments::attitude {
namespace {



// CSV columns (1-based), for A arms: 1 t; 2-4 psi_d, theta_d, phi_d; 5-7 psi, theta, phi (deg); per
// arm i (0-based) from 8 + 9 i: alpha_d, alpha, beta_d, beta (deg), gamma_dot_d, gamma_dot (RPM),
// commanded tau_alpha, tau_beta, tau_gamma (N m); then from 8 + 9 A tau_B (psi, theta, phi rows,
// N m) and the wrench [F_B; tau_body] (N, N m); the free copter also from 17 + 9 A x_d, y_d, z_d,
// x, y, z (m) and Xi (N).
int position_column(int arms) { return 17 + 9 * arms; }
template <int N, int Arms>
void write_csv(const std::string& path, const ResultN<N>& r) {
  using L = Layout<N, Arms>;
  std::vector<std::string> columns = {"t_s", "psi_d_deg", "theta_d_deg", "phi_d_deg", "psi_deg", "theta_deg", "phi_deg"};
  for (int i = 1; i <= Arms; ++i)
    for (const char* c : {"alpha%_d_deg", "alpha%_deg", "beta%_d_deg", "beta%_deg", "gamma_dot%_d_rpm", "gamma_dot%_rpm",
                          "tau_alpha%_Nm", "tau_beta%_Nm", "tau_gamma%_Nm"}) {
      std::string name = c;
      columns.push_back(name.replace(name.find('%'), 1, std::to_string(i)));
    }
  for (const char* c : {"tauB_psi_Nm", "tauB_theta_Nm", "tauB_phi_Nm", "F_x_N", "F_y_N", "F_z_N", "T_x_Nm", "T_y_Nm", "T_z_Nm"})
    columns.push_back(c);
  if (L::kRot > 0)
    for (const char* c : {"x_d_m", "y_d_m", "z_d_m", "x_m", "y_m", "z_m", "Xi_x_N", "Xi_y_N", "Xi_z_N"}) columns.push_back(c);
  CsvWriter csv(path, columns, 7);
  for (const SampleN<N>& s : r.log) {
    csv << s.t;
    for (int k = 0; k < 3; ++k) csv << s.ref[L::kRot + k] / kDeg;
    for (int k = 0; k < 3; ++k) csv << s.q[L::kRot + k] / kDeg;
    for (int i = 0; i < Arms; ++i) {
      const int a = L::kBase + 3 * i;
      csv << s.q_d[a] / kDeg << s.q[a] / kDeg << s.q_d[a + 1] / kDeg << s.q[a + 1] / kDeg << s.qd_d[a + 2] / kRpm
          << s.qd[a + 2] / kRpm;
      for (int j = 0; j < 3; ++j) csv << s.tau_cmd[a + j];
    }
    for (int k = 0; k < 3; ++k) csv << s.tau_cmd[L::kRot + k];
    for (int k = 0; k < 6; ++k) csv << s.wrench[k];
    for (int k = 0; k < L::kRot; ++k) csv << s.ref[k];
    for (int k = 0; k < L::kRot; ++k) csv << s.q[k];
    for (int k = 0; k < L::kRot; ++k) csv << s.tau_cmd[k];
    csv.end_row();
  }
  csv.close();
}

// The figures of one run, each titled with `what` (the model file, variant and the run's options):
// the base's attitude and its error, the arms (set-points dashed), the motor torques and, for the
// free copter, the position and its error. peak_over_limit: per motor (twist, tilt, propeller) the
// largest commanded torque of any arm over its limit.
std::vector<std::string> plot(const std::string& dir, const std::string& stem, const Experiment& e,
                              const std::string& what, const Copter& c, bool free_base,
                              const std::array<double, 3>& peak_over_limit) {
  const std::string csv = stem + ".csv";
  std::vector<std::string> pngs = {stem + ".png", stem + "_arms.png", stem + "_torque.png"};
  if (free_base) pngs.push_back(stem + "_position.png");
  const char* base[3] = {"ψ (yaw)", "θ (pitch)", "φ (roll)"};
  const int arms = static_cast<int>(c.arms.size());
  const auto title = [&](const std::string& figure) { return figure_title(figure + ", " + e.name, what); };
  std::ostringstream g;
  // Figs. 4.5/4.7: (a) the three angles over their references, (b) their errors.
  g << gnuplot_page(pngs[0], 1000, 800) << "set multiplot layout 2,1" << title("Base attitude")
    << "\nset ylabel '(a) attitude (deg)'\nplot ";
  for (int k = 0; k < 3; ++k)
    g << (k ? ", " : "") << "'" << csv << "' using 1:" << 5 + k << " with lines ls " << k + 1 << " title '" << base[k]
      << "', '' using 1:" << 2 + k << " with lines ls " << k + 11 << " title '" << base[k] << " desired'";
  g << "\nset xlabel 'time (s)'\nset ylabel '(b) error, measured − desired (deg)'\nplot ";
  for (int k = 0; k < 3; ++k)
    g << (k ? ", " : "") << "'" << csv << "' using 1:($" << 5 + k << " - $" << 2 + k << ") with lines ls " << k + 1
      << " title '" << base[k] << "'";
  g << "\nunset multiplot\n";
  // Figs. 4.6/4.8: every arm's twist, tilt and propeller speed (set-points dashed, unlabelled), the
  // propeller as its speed's departure from hover, where the arms differ.
  const double hover_rpm = std::sqrt(c.mass * c.g0 / (arms * c.c_p)) / kRpm;
  g << gnuplot_page(pngs[1], 1000, 1000) << "set multiplot layout 3,1"
    << title("Arms (set-points from the mapper and IK dashed)") << "\n";
  char hover_label[96];
  std::snprintf(hover_label, sizeof hover_label, "propeller |γ̇_i| − %.0f RPM (hover)", hover_rpm);
  const std::string arm_label[3] = {"twist α_i (deg)", "tilt β_i (deg)", hover_label};
  const char* sym[3] = {"α", "β", "|γ̇|"};
  for (int j = 0; j < 3; ++j) {
    if (j == 2) g << "set xlabel 'time (s)'\n";
    g << "set ylabel '" << arm_label[j] << "'\nplot ";
    for (int i = 0; i < arms; ++i) {
      const int col = 8 + 9 * i + 2 * j;
      const auto y = [&](int column) {
        return j == 2 ? "(abs($" + std::to_string(column) + ") - " + std::to_string(hover_rpm) + ")" : std::to_string(column);
      };
      g << (i ? ", " : "") << "'" << csv << "' using 1:" << y(col + 1) << " with lines ls " << i + 1 << " title '" << sym[j]
        << i + 1 << "', '' using 1:" << y(col) << " with lines ls " << i + 11 << " notitle";
    }
    g << "\n";
  }
  g << "unset xlabel\nunset multiplot\n";
  // Motor torques. A limit is drawn where the torques come within half of it; otherwise the panel
  // keeps the torques' own scale and its label gives the limit.
  g << gnuplot_page(pngs[2], 1000, 1000) << "set multiplot layout 3,1" << title("Commanded motor torques")
    << "\nset offsets 0, 0, graph 0.08, graph 0.08\n";
  const char* tl[3] = {"τ_α", "τ_β", "τ_γ"};
  for (int j = 0; j < 3; ++j) {
    if (j == 2) g << "set xlabel 'time (s)'\n";
    const double lim = c.torque_limit[static_cast<size_t>(base_size(c) + j)];
    const bool draw_limit = std::isfinite(lim) && peak_over_limit[static_cast<size_t>(j)] >= 0.5;
    char label[96];
    if (std::isfinite(lim) && !draw_limit) std::snprintf(label, sizeof label, "%s (N m; limit ±%g off scale)", tl[j], lim);
    else std::snprintf(label, sizeof label, "%s (N m)", tl[j]);
    g << "set ylabel '" << label << "'\nplot ";
    for (int i = 0; i < arms; ++i)
      g << (i ? ", " : "") << "'" << csv << "' using 1:" << 14 + 9 * i + j << " with lines ls " << i + 1 << " title 'arm "
        << i + 1 << "'";
    if (draw_limit) g << ", " << lim << " with lines ls 9 title 'limit', " << -lim << " with lines ls 9 notitle";
    g << "\n";
  }
  g << "unset xlabel\nset offsets 0, 0, graph 0.05, graph 0.05\nunset multiplot\n";
  if (free_base) {
    // Figs. 5.4/5.7/5.9: x, y, z over their references, and the error in cm (invisible on a 5 m axis).
    g << gnuplot_page(pngs[3], 1000, 1100) << "set multiplot layout 4,1" << title("Base position") << "\n";
    const char* axis[3] = {"x", "y", "z"};
    const int p = position_column(arms);
    for (int k = 0; k < 3; ++k)
      g << "set ylabel '" << axis[k] << " (m)'\nplot '" << csv << "' using 1:" << p + 3 + k << " with lines ls " << k + 1
        << " title 'measured', '' using 1:" << p + k << " with lines ls " << k + 11 << " title 'desired'\n";
    g << "set xlabel 'time (s)'\nset ylabel 'error, measured − desired (cm)'\nplot ";
    for (int k = 0; k < 3; ++k)
      g << (k ? ", " : "") << "'" << csv << "' using 1:(100 * ($" << p + 3 + k << " - $" << p + k << ")) with lines ls "
        << k + 1 << " title '" << axis[k] << "'";
    g << "\nunset xlabel\nunset multiplot\n";
  }
  const std::string gp = stem + ".gp";
  std::ofstream(dir + "/" + gp) << g.str();
  return run_gnuplot(dir, gp) ? pngs : std::vector<std::string>{};
}

// One Monte Carlo run's outcome (--monte-carlo).
struct MonteCarloRun {
  unsigned seed = 0;
  bool bounded = false;
  double simulated_s = 0, max_position_error = 0, max_z_error = 0, max_attitude_error = 0;
  std::vector<double> factors;  // per scaled parameter
};

// The plant's parameters a Monte Carlo run scales: all but gravity and the motors' torque limits
// (the physics and the hardware's ratings, not the copter's build).
std::vector<bool> scaled_parameters(const Model& model, const std::vector<std::string>& names) {
  std::vector<bool> scaled;
  for (const std::string& name : names) {
    bool limit = false;
    for (const Coordinate& c : model.coordinates) limit = limit || c.torque_limit == name;
    scaled.push_back(!limit && !model.gravity.has(model.parameters.at(name)));
  }
  return scaled;
}

// `runs` closed loops, run i on the exact plant with its scaled parameters multiplied by factors
// drawn from U[1 - perturb, 1 + perturb] (std::mt19937(seed + i)), the controller nominal; the runs
// share out every core.
template <int N, int Arms>
std::vector<MonteCarloRun> monte_carlo(const Experiment& e, const Copter& c, const Options& o, const LoadedModel<N>& control,
                                       const typename Controller<LoadedModel<N>, Arms>::Config& cfg,
                                       const LoadedModel<N>& nominal, const std::vector<bool>& scaled, int runs,
                                       double perturb, unsigned seed) {
  std::vector<MonteCarloRun> out(static_cast<size_t>(runs));
  std::atomic<int> next{0};
  std::mutex reporting;
  int done = 0;
  const auto worker = [&] {
    for (int i = next++; i < runs; i = next++) {
      const unsigned s = seed + static_cast<unsigned>(i);
      RigidPlant<Disturbed<LoadedModel<N>>> plant;
      static_cast<LoadedModel<N>&>(plant.model) = nominal;
      const std::vector<double> factors = perturb_values(plant.model.params, scaled, s, perturb);
      Controller<LoadedModel<N>, Arms> controller(control);
      controller.configure(cfg);
      Options oi = o;
      oi.noise_seed = s;
      oi.settle_s = std::max(o.settle_s, kMonteCarloSettleS);
      const ResultN<N> r = simulate(plant, controller, e, c, oi);
      out[static_cast<size_t>(i)] = {s, r.metrics.bounded(), r.simulated_s, r.metrics.max_position_error,
                                     r.metrics.max_z_error, r.metrics.max_attitude_error, factors};
      const std::lock_guard<std::mutex> lock(reporting);
      progress::step(++done, runs, "run");
    }
  };
  std::vector<std::thread> pool(std::max(1u, std::min(std::thread::hardware_concurrency(), static_cast<unsigned>(runs))));
  for (auto& t : pool) t = std::thread(worker);
  for (auto& t : pool) t.join();
  return out;
}

// The runs' table (DIR/<stem>_monte_carlo.csv) and their distribution: each run's largest position
// error against its largest attitude error, bounded runs and unbounded ones apart.
std::vector<std::string> write_monte_carlo(OutputDir& out, const std::string& stem, const std::vector<MonteCarloRun>& runs,
                                           const std::vector<std::string>& scaled_names, const std::string& title) {
  const std::string csv = stem + "_monte_carlo.csv", png = stem + "_monte_carlo.png";
  std::vector<std::string> columns = {"seed", "bounded", "simulated_s", "max_position_error_m", "max_z_error_m",
                                      "max_attitude_error_deg"};
  for (const std::string& name : scaled_names) columns.push_back("factor_" + name);
  CsvWriter table(out.staged(csv), columns);
  for (const MonteCarloRun& r : runs) {
    table << r.seed << (r.bounded ? 1 : 0) << r.simulated_s << r.max_position_error << r.max_z_error
          << r.max_attitude_error / kDeg;
    for (double v : r.factors) table << v;
    table.end_row();
  }
  table.close();
  std::ostringstream g;
  g << gnuplot_page(png, 900, 600) << "set title '" << title << "' noenhanced\nset xlabel 'max position error (cm)'\n"
    << "set ylabel 'max attitude error (deg)'\n"
    << "plot '" << csv << "' every ::1 using ($2 == 1 ? 100 * $4 : 1/0):6 with points pt 7 ps 1.2 lc rgb '#0060ad' "
    << "title 'bounded', '' every ::1 using ($2 == 0 ? 100 * $4 : 1/0):6 with points pt 2 ps 1.5 lc rgb '#dd181f' "
    << "title 'unbounded'\n";
  const std::string gp = stem + "_monte_carlo.gp";
  std::ofstream(out.staging() + "/" + gp) << g.str();
  std::vector<std::string> files = {csv};
  if (run_gnuplot(out.staging(), gp)) files.push_back(png);
  return files;
}

// The equations a run flies, compiled for its file: the controller's model, the exact plant's
// (none on MuJoCo) and the plant's with run-time parameters (Monte Carlo only); and the run's time
// before its closed loop (s): compiling (0 when all came from the cache), and everything, the models
// loaded and the arms read included.
struct RunEquations {
  std::shared_ptr<const CompiledEquations> control, exact, scaled;
  double compile_s = 0, setup_s = 0;
};

// One run on a copter of N coordinates and Arms arms, after run_cli's checks.
template <int N, int Arms>
int run_copter(const SimulateFlags& f, const Model& model, const Copter& c, rt::ArmIk ik, OutputDir& out,
               const RunEquations& eqs) {
  const double compile_s = eqs.compile_s;
  using L = Layout<N, Arms>;
  using Gen = LoadedModel<N>;
  const bool free_base = L::kRot > 0;
  const Experiment e = make_experiment(f.experiment, false, free_base);
  Options o;
  o.plant_hz = f.plant_hz;
  o.controller_hz = f.controller_hz;
  o.reference = f.reference == "full"      ? rt::AttitudeReference::Full
                : f.reference == "printed" ? rt::AttitudeReference::Printed
                                           : rt::AttitudeReference::Thesis;
  const std::string plant = f.plant == "mujoco" ? "mujoco" : "exact-" + model.parameter_set.name;
  o.noise = f.noise;
  o.noise_seed = f.seed;
  o.realistic = f.profile == "realistic";
  if (o.realistic) o.settle_s = kRealisticSettleS;
  if (!f.hardware.empty()) read_hardware_file(f.hardware, o.sensors, o.actuators);
  const auto t0 = std::chrono::steady_clock::now();
  Gen control;
  control.eq = eqs.control;
  auto cfg = controller_config<Gen, Arms>(c, o.reference, o.controller_hz, ik);
  if (o.realistic) cfg.disturbance_observer_bandwidth = kObserverBandwidth;
  Controller<Gen, Arms> controller(control);
  if (!controller.configure(cfg))
    throw InputError(f.model + ": variants." + model.variant + ": the arms' allocation matrix does not have rank 6: " +
                     "the copter is not fully actuated, and the hierarchical controller needs it to be");
  std::vector<MonteCarloRun> mc;
  std::vector<std::string> scaled_names;
  if (f.monte_carlo > 0) {
    Gen nominal;
    nominal.eq = eqs.scaled;
    nominal.params = eqs.scaled->parameter_values;
    const std::vector<bool> scaled = scaled_parameters(model, eqs.scaled->parameter_names);
    for (size_t k = 0; k < scaled.size(); ++k)
      if (scaled[k]) scaled_names.push_back(eqs.scaled->parameter_names[k]);
    progress::stage("Monte Carlo, " + std::to_string(f.monte_carlo) + " runs of " + e.name);
    mc = monte_carlo<N, Arms>(e, c, o, control, cfg, nominal, scaled, f.monte_carlo, f.perturb, f.seed);
  }
  progress::stage("closed loop, " + e.name + " (" + std::to_string(e.duration).substr(0, 4) + " s simulated)");
  ResultN<N> r;
  if (f.plant == "mujoco") {
    r = simulate(MujocoPlant(model, 1.0 / o.plant_hz), controller, e, c, o);
  } else {
    RigidPlant<Disturbed<Gen>> exact;
    exact.model.eq = eqs.exact;
    r = simulate(exact, controller, e, c, o);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string stem = f.experiment + "_hierarchical_" + f.reference + "_" + plant +
                           (free_base ? "_full" : "") +
                           (f.controller_params == "ideal" ? "" : "_controller-" + f.controller_params) +
                           (f.controller_rules == "thesis" ? "" : "_rules-" + f.controller_rules) +
                           (f.allocation == "thesis" ? "" : "_allocation-" + f.allocation) +
                           (f.noise ? "_noise" : "") + (o.realistic ? "_realistic" : "");
  progress::stage("writing the CSV");
  write_csv<N, Arms>(out.staged(stem + ".csv"), r);
  std::vector<std::string> mc_files;
  if (!mc.empty())
    mc_files = write_monte_carlo(out, stem, mc, scaled_names,
                                 std::to_string(mc.size()) + " runs, parameters scaled by U[" +
                                     std::to_string(1 - f.perturb).substr(0, 4) + ", " +
                                     std::to_string(1 + f.perturb).substr(0, 4) + "], " + e.name);
  std::array<double, 3> peak_over_limit{};
  for (int i = L::kBase; i < N; ++i) {
    double& p = peak_over_limit[static_cast<size_t>((i - L::kBase) % 3)];
    p = std::max(p, r.metrics.peak_torque[i] / c.torque_limit[static_cast<size_t>(i)]);
  }
  const std::string what = f.model + " (" + model.variant + ", " + std::to_string(Arms) + " arms), reference " +
                           f.reference + ", controller " + f.controller_rules + "/" + f.controller_params +
                           (f.allocation == "thesis" ? "" : ", allocation " + f.allocation) + ", plant " + plant +
                           (f.noise ? ", sensor noise" : "") + (o.realistic ? ", realistic profile" : "");
  progress::stage("plotting (gnuplot)");
  std::vector<std::string> pngs = plot(out.staging(), stem, e, what, c, free_base, peak_over_limit);
  progress::stop();
  // This run's files of an earlier run (other experiments', references' and plants' stay).
  out.commit([&](const std::string& name) { return name.rfind(stem + ".", 0) == 0 || name.rfind(stem + "_", 0) == 0; });
  const std::string csv = out.final_path(stem + ".csv");
  for (auto& p : pngs) p = out.final_path(p);
  for (auto& p : mc_files) p = out.final_path(p);

  const MetricsN<N>& m = r.metrics;
  std::printf("experiment %s, controller hierarchical (%scomputed torque 4.294 on the %s-rules %s model, "
              "wrench mapper 2.27, arm IK)\n",
              e.name.c_str(), free_base ? "LQI position law 5.23, " : "", f.controller_rules.c_str(),
              model.variant.c_str());
  std::printf("controller model: %s rules, %s parameters (%s, compiled at run time)\n", f.controller_rules.c_str(),
              f.controller_params.c_str(), eqs.control->name.c_str());
  std::printf("plant      %s, %g Hz (RK4), controller %g Hz, zero-order hold, torques clipped at the file's limits%s\n",
              plant == "mujoco" ? ("MuJoCo on the MJCF of the model, " + model.parameter_set.name).c_str()
                                : ("exact/" + model.parameter_set.name + " " + std::to_string(N) + "-DOF, " +
                                   std::to_string(Arms) + " arms (" + eqs.exact->name + ", compiled at run time)").c_str(),
              o.plant_hz, o.controller_hz,
              o.realistic ? "\nprofile    realistic: the estimator's state from the IMU, motion capture, encoders and ESCs; "
                            "the torques one period late through the motors' drives; a hover before t = 0"
                          : "");
  std::printf("equations  %s\n", compile_s > 0 ? ("compiled now in " + std::to_string(compile_s).substr(0, 4) + " s").c_str()
                                                 : "from the cache");
  std::printf("reference  %s; %g of %g s simulated in %.1f s\n",
              o.reference == rt::AttitudeReference::Full ? "full (rates and accelerations fed forward through the hierarchy)"
              : o.reference == rt::AttitudeReference::Printed
                  ? "4.298 and 5.23 to the letter (base rates 0, no accelerations, no arm rates)"
                  : "thesis (4.294 and 5.23 on the errors, without the base's acceleration; base rates from the "
                    "trajectory; the arm set-points' rates and accelerations)",
              r.simulated_s, e.duration, wall);
  std::printf("wrote      %s", csv.c_str());
  for (const auto& p : pngs) std::printf(", %s", p.c_str());
  std::printf("\n\n");
  if (free_base) {
    std::printf("max position error        %8.4f m\n", m.max_position_error);
    std::printf("max z error               %8.4f m\n", m.max_z_error);
    std::printf("RMS position error        %8.4f m\n", m.rms_position_error);
  }
  std::printf("max attitude error        %8.3f deg\n", m.max_attitude_error / kDeg);
  std::printf("RMS attitude error        %8.3f deg\n", m.rms_attitude_error / kDeg);
  std::printf("max arm error (vs IK)     %8.3f deg\n", m.max_arm_error / kDeg);
  std::printf("set-point roughness       %8.3f deg/s^2\n", m.setpoint_roughness / kDeg);
  std::printf("%-10s %12s %12s %12s %12s %12s\n", "joint", "peak (N m)", "applied", "limit", "saturated s", "chatter");
  for (int i = L::kBase; i < N; ++i)
    std::printf("%-10s %12.4f %12.4f %12.4f %12.3f %11.2f%%\n", c.coordinates[static_cast<size_t>(i)].c_str(),
                m.peak_torque[i], m.peak_torque_applied[i], c.torque_limit[static_cast<size_t>(i)], m.saturated_s[i],
                100.0 * m.torque_chatter[i]);
  std::printf("(chatter: the RMS of the commanded torque above %g Hz, of the limit)\n", kChatterHz);
  if (std::isfinite(e.event.t_s))
    std::printf("event at %g s: %s; back within %g cm %s\n", e.event.t_s,
                e.event.payload_fraction > 0 ? "a payload attached (the plant's only)" : "a propeller stopped",
                100 * kRecoveredM, std::isfinite(m.recovery_s) ? ("after " + std::to_string(m.recovery_s).substr(0, 5) + " s").c_str()
                                                               : "never");
  std::printf("bounded                   %s\n", m.bounded() ? "yes" : "NO");
  int bounded_runs = 0;
  MonteCarloRun worst;
  for (const MonteCarloRun& run : mc) {
    bounded_runs += run.bounded ? 1 : 0;
    worst.max_position_error = std::max(worst.max_position_error, run.max_position_error);
    worst.max_z_error = std::max(worst.max_z_error, run.max_z_error);
    worst.max_attitude_error = std::max(worst.max_attitude_error, run.max_attitude_error);
  }
  if (!mc.empty()) {
    std::printf("\nMonte Carlo: %zu runs, parameters scaled by U[%g, %g] (seeds %u-%zu), each after a %g s hover%s\n",
                mc.size(), 1 - f.perturb, 1 + f.perturb, f.seed, f.seed + mc.size() - 1,
                std::max(o.settle_s, kMonteCarloSettleS), f.noise ? ", sensor noise" : o.realistic ? ", realistic profile" : "");
    std::printf("bounded runs              %d of %zu\n", bounded_runs, mc.size());
    std::printf("worst position error      %8.4f m\n", worst.max_position_error);
    std::printf("worst z error             %8.4f m\n", worst.max_z_error);
    std::printf("worst attitude error      %8.3f deg\n", worst.max_attitude_error / kDeg);
    std::printf("wrote      %s\n", mc_files.empty() ? "" : mc_files[0].c_str());
  }

  using nlohmann::ordered_json;
  const auto finite = json_number;
  const auto per_joint = [&](const double* v) {
    ordered_json o = ordered_json::object();
    for (int i = L::kBase; i < N; ++i) o[c.coordinates[static_cast<size_t>(i)]] = finite(v[i]);
    return o;
  };
  ordered_json j = {{"experiment", e.name}, {"controller", "hierarchical"}, {"variant", model.variant},
                    {"plant", plant}, {"reference", f.reference}, {"model", f.model},
                    {"params", model.parameter_set.name}, {"arms", Arms},
                    {"controller_params", f.controller_params},
                    {"controller_rules", f.controller_rules}, {"allocation", f.allocation}, {"profile", f.profile},
                    {"integrator", "rk4"},
                    {"plant_rate_hz", o.plant_hz}, {"controller_rate_hz", o.controller_hz},
                    {"duration_s", e.duration}, {"simulated_s", r.simulated_s}};
  if (free_base) {
    j["max_position_error_m"] = finite(m.max_position_error);
    j["max_z_error_m"] = finite(m.max_z_error);
    j["rms_position_error_m"] = finite(m.rms_position_error);
  }
  j.update(ordered_json{{"max_attitude_error_deg", finite(m.max_attitude_error / kDeg)},
                        {"rms_attitude_error_deg", finite(m.rms_attitude_error / kDeg)},
                        {"max_arm_error_deg", finite(m.max_arm_error / kDeg)},
                        {"setpoint_roughness", finite(m.setpoint_roughness / kDeg)},
                        {"setpoint_roughness_unit", "deg/s^2"},
                        {"peak_torque", per_joint(m.peak_torque)},
                        {"peak_torque_applied", per_joint(m.peak_torque_applied)},
                        {"torque_limit", per_joint(c.torque_limit.data())},
                        {"saturated_s", per_joint(m.saturated_s)},
                        {"torque_chatter", per_joint(m.torque_chatter)}, {"chatter_above_hz", kChatterHz},
                        {"bounded", m.bounded()},
                        {"wall_s", wall}, {"compile_s", compile_s}, {"setup_s", eqs.setup_s}, {"csv", csv}, {"png", pngs}});
  if (f.noise) j["sensor_noise"] = true;
  if (std::isfinite(e.event.t_s)) {
    j["event_s"] = e.event.t_s;
    j["recovery_s"] = finite(m.recovery_s);
  }
  if (!mc.empty())
    j["monte_carlo"] = {{"runs", mc.size()}, {"bounded_runs", bounded_runs}, {"perturb", f.perturb}, {"seed", f.seed},
                        {"noise", f.noise}, {"settle_s", std::max(o.settle_s, kMonteCarloSettleS)},
                        {"worst", {{"max_position_error_m", finite(worst.max_position_error)},
                                   {"max_z_error_m", finite(worst.max_z_error)},
                                   {"max_attitude_error_deg", finite(worst.max_attitude_error / kDeg)}}},
                        {"files", mc_files}};
  std::printf("%s\n", j.dump().c_str());
  return m.bounded() && bounded_runs == static_cast<int>(mc.size()) ? 0 : 1;
}

}  // namespace

// The arm counts compiled in: each instantiates the controller and the closed loop once.
constexpr int kMinArms = 2, kMaxArms = 8;

template <int Arms>
int run_with_arms(const SimulateFlags& f, const Model& model, const Copter& c, rt::ArmIk ik, OutputDir& out,
                  const RunEquations& eqs) {
  if constexpr (Arms > kMaxArms) {
    throw std::logic_error("run_with_arms: the arm count was checked against kMaxArms");
  } else {
    if (static_cast<int>(c.arms.size()) != Arms) return run_with_arms<Arms + 1>(f, model, c, ik, out, eqs);
    if (base_size(c) == 6) return run_copter<6 + 3 * Arms, Arms>(f, model, c, ik, out, eqs);
    return run_copter<3 + 3 * Arms, Arms>(f, model, c, ik, out, eqs);
  }
}

int run_cli(const SimulateFlags& f) {
  const auto t_start = std::chrono::steady_clock::now();
  const bool free_base = f.variant == "full";
  require_member("--experiment", f.experiment, experiment_names(free_base));
  require_member("--controller", f.controller, {"hierarchical"});
  require_member("--plant", f.plant, {"exact-cad", "exact", "mujoco"});
  require_member("--reference", f.reference, {"thesis", "full", "printed"});
  require_member("--controller-rules", f.controller_rules, {"thesis", "thesis-ch3", "exact"});
  require_member("--allocation", f.allocation, {"thesis", "robust"});
  require_member("--profile", f.profile, {"ideal", "realistic"});
  if (!f.hardware.empty() && f.profile != "realistic")
    throw InputError("--hardware: the sensors and drives of --profile realistic; add --profile realistic");
  if (!f.hardware.empty()) {
    SensorSpec sensors;
    ActuatorSpec actuators;
    read_hardware_file(f.hardware, sensors, actuators);  // its errors before anything is compiled
  }
  if (f.profile == "realistic" && f.noise)
    throw InputError("--noise: the realistic profile has its own sensors (docs/CONTROL.md); drop --noise");
  if (f.profile == "realistic" && f.controller_hz != 1000.0)
    throw InputError("--controller-hz: the realistic profile's sensors run at 1000 Hz, the controller's rate");
  const rt::ArmIk ik = f.allocation == "robust" ? rt::ArmIk::Robust : rt::ArmIk::Atan;
  require_plant_params(f);
  loop_rates(f);
  if (f.monte_carlo < 0 || f.monte_carlo > 10000)
    throw InputError("--monte-carlo: " + std::to_string(f.monte_carlo) + ": expected a number of runs, 0 to 10000");
  if (f.monte_carlo > 0 && f.plant == "mujoco")
    throw InputError("--monte-carlo: runs on the exact plant (its parameters scaled in the compiled equations); "
                     "drop --plant mujoco");
  if (!(f.perturb >= 0.0 && f.perturb < 1.0))
    throw InputError("--perturb: " + std::to_string(f.perturb) + ": expected a relative spread in [0, 1)");
  OutputDir out(f.out);  // checked before the run; filled only if it succeeds
  // Where a long run is, on a terminal's stderr after 2 s (compiling, the closed loop, the Monte
  // Carlo runs, the plots); no memory limit here: the closed loop's memory is its log.
  progress::start({2, 0, true});
  struct StopProgress {
    ~StopProgress() { progress::stop(); }
  } stop_progress;

  const Model model = load_model(f.model, f.variant, f.params);
  const Model control_model = load_model(f.model, f.variant, f.controller_params);
  const Copter c = copter_from_model(model);
  const int arms = static_cast<int>(c.arms.size());
  if (arms < kMinArms || arms > kMaxArms)  // before anything is compiled for it
    throw InputError(f.model + ": " + std::to_string(arms) + " arms: the hierarchical controller is built for " +
                     std::to_string(kMinArms) + " to " + std::to_string(kMaxArms));
  // The controller's model, the exact plant and the Monte Carlo runs' plant: compiled together.
  std::vector<EquationsRequest> requests = {{&control_model, f.controller_rules, false}};
  const bool exact_plant = f.plant != "mujoco", monte_carlo = f.monte_carlo > 0;
  if (exact_plant) requests.push_back({&model, "exact", false});
  if (monte_carlo) requests.push_back({&model, "exact", true});
  const auto t0 = std::chrono::steady_clock::now();
  const auto loaded = load_compiled_equations(requests);
  const auto t1 = std::chrono::steady_clock::now();
  RunEquations eqs;
  eqs.control = loaded[0];
  if (exact_plant) eqs.exact = loaded[1];
  if (monte_carlo) eqs.scaled = loaded.back();
  bool compiled = false;
  for (const auto& e : loaded) compiled = compiled || e->compiled_now;
  eqs.compile_s = compiled ? std::chrono::duration<double>(t1 - t0).count() : 0.0;
  eqs.setup_s = std::chrono::duration<double>(t1 - t_start).count();
  return run_with_arms<kMinArms>(f, model, c, ik, out, eqs);
}

}  // namespace ttgen::experiments::attitude
