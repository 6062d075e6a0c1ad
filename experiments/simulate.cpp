// ttgen simulate: the quarter copter's closed loop (thesis 3.1.2, 3.3), SISO against MIMO.
//
// Runs one experiment with one controller on the plant compiled in from generated/ (exact model,
// CAD parameters), writes DIR/<experiment>_<controller>.csv, the gnuplot script and PNG plot(s)
// laid out like the thesis's figures, prints a table and, as the last line, one JSON object.
// --model is loaded and checked (variant quarter, coordinates alpha1 beta1 gamma1), but what runs
// is the code compiled from generated/: regenerate and rebuild after changing the model.
#include "commands.hpp"
#include "model.hpp"

// lqr.hpp's Eigen decompositions trip GCC's -Wmaybe-uninitialized inside Eigen itself.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "simulation.hpp"
#pragma GCC diagnostic pop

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
namespace sim = ttgen::runtime::sim;
using sim::kDeg;
using sim::kRpm;

struct Flags {
  std::string model = "models/twist_tilt.yaml", variant = "quarter", experiment, controller, out;
  std::string plant = "exact-cad", reference = "thesis";
  double plant_hz = 10000.0, controller_hz = 1000.0;
};

const char* kAxis[3] = {"alpha", "beta", "gamma"};

std::string one_of(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? (i + 1 == v.size() ? " or " : ", ") : "") + v[i];
  return s;
}

void require_member(const std::string& flag, const std::string& value, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (value == a) return;
  throw InputError(flag + ": '" + value + "': expected " + one_of(allowed));
}

// The model file must describe what the compiled-in code is: the quarter copter with alpha1,
// beta1, gamma1 and both parameter sets the simulation uses.
void validate_model(const Flags& f) {
  if (f.variant != "quarter")
    throw InputError("--variant: '" + f.variant + "': expected quarter (the controllers are for the quarter copter)");
  for (const char* set : {"cad", "ideal"}) {
    const Model m = load_model(f.model, f.variant, set);
    const std::vector<std::string> expected = {"alpha1", "beta1", "gamma1"};
    bool ok = m.size() == 3;
    for (int i = 0; ok && i < 3; ++i) ok = m.coordinates[i].name == expected[i];
    if (!ok) throw InputError(f.model + ": variants: quarter: expected the coordinates alpha1, beta1, gamma1");
  }
}

std::string num(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// ---- CSV ------------------------------------------------------------------------------------

void write_csv(const std::string& path, const sim::Result& r) {
  std::ofstream o(path);
  o << "t_s,alpha_d_deg,beta_d_deg,gamma_dot_d_rpm,alpha_deg,beta_deg,gamma_rad,alpha_dot_deg_s,beta_dot_deg_s,"
       "gamma_dot_rpm,tau_cmd_alpha_Nm,tau_cmd_beta_Nm,tau_cmd_gamma_Nm,tau_alpha_Nm,tau_beta_Nm,tau_gamma_Nm,"
       "v_alpha_Nm,v_beta_Nm,v_gamma_Nm\n";
  char line[512];
  for (const sim::Sample& s : r.log) {
    std::snprintf(line, sizeof line,
                  "%.4f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t,
                  s.ref.q[0] / kDeg, s.ref.q[1] / kDeg, s.ref.qd[2] / kRpm, s.q[0] / kDeg, s.q[1] / kDeg, s.q[2],
                  s.qd[0] / kDeg, s.qd[1] / kDeg, s.qd[2] / kRpm, s.tau_cmd[0], s.tau_cmd[1], s.tau_cmd[2], s.tau[0],
                  s.tau[1], s.tau[2], s.feedback[0], s.feedback[1], s.feedback[2]);
    o << line;
  }
  if (!o) throw std::runtime_error("cannot write " + path);
}

// ---- Plots (gnuplot) --------------------------------------------------------------------------
// CSV columns (1-based): 1 t, 2-4 references, 5 alpha, 6 beta, 7 gamma, 8-9 rates, 10 gamma_dot,
// 11-13 commanded torques, 14-16 applied torques, 17-19 state-feedback torques.

bool have_pngcairo() { return std::system("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0; }

std::string plot_header(const std::string& png, int width, int height, bool cairo) {
  std::ostringstream g;
  if (cairo) g << "set terminal pngcairo size " << width << "," << height << " font 'sans,10'\n";
  else g << "set terminal png size " << width << "," << height << "\n";
  g << "set output '" << png << "'\nset datafile separator ','\nset grid\n"
    << "set key outside right top\nset lmargin at screen 0.08\nset rmargin at screen 0.78\n"  // panels aligned
    << "set offsets 0, 0, graph 0.05, graph 0.05\n"
    << "set style line 1 lc rgb '#0060ad' lw 2.5\nset style line 2 lc rgb 'black' lw 1.5 dt 2\n"
    << "set style line 3 lc rgb '#dd181f' lw 1.5\nset style line 4 lc rgb '#009e73' lw 1.5 dt 4\n"
    << "set style line 5 lc rgb '#999999' lw 1.5\nunset xlabel\n";
  return g.str();
}

// Figs. 3.4-3.6: the stepped quantity over its reference, then the motor's torque with its limit.
std::string step_script(const std::string& csv, const std::string& png, int c, const std::string& title, double limit,
                        bool cairo) {
  const int y = c == 2 ? 10 : 5 + c, yd = 2 + c;
  const int tc = 11 + c, ta = 14 + c, tv = 17 + c;
  const char* sym[3] = {"α", "β", "γ̇"};
  std::ostringstream g;
  g << plot_header(png, 1000, 700, cairo) << "set multiplot layout 2,1 title '" << title << "'\n"
    << "set ylabel '" << (c == 2 ? "propeller speed (RPM)" : c == 0 ? "twist angle (deg)" : "tilt angle (deg)")
    << "'\nplot '" << csv << "' using 1:" << y << " with lines ls 1 title '" << sym[c] << "', '' using 1:" << yd
    << " with lines ls 2 title '" << sym[c] << "_d'";
  if (c == 0) g << ", '' using 1:6 with lines ls 5 title 'β (β_d = 0)'";
  if (c == 1) g << ", '' using 1:5 with lines ls 5 title 'α (α_d = 0)'";
  const char* sub[3] = {"α", "β", "γ"};
  g << "\nset xlabel 'time (s)'\nset ylabel 'torque (N m)'\n"
    << "plot '" << csv << "' using 1:" << tv << " with lines ls 4 title 'v_" << sub[c] << " (state feedback)', '' using 1:"
    << tc << " with lines ls 3 title 'τ_" << sub[c] << " commanded', '' using 1:" << ta
    << " with lines ls 1 title 'τ_" << sub[c] << " applied', " << limit << " with lines ls 2 title 'max torque', " << -limit
    << " with lines ls 2 notitle\nunset multiplot\n";
  return g.str();
}

// Fig. 3.7 / 3.10: the three tracked quantities over their references.
std::string square_script(const std::string& csv, const std::string& png, const std::string& title, bool cairo) {
  std::ostringstream g;
  g << plot_header(png, 1000, 900, cairo) << "set multiplot layout 3,1 title '" << title << "'\n"
    << "set ylabel 'α (deg)'\nplot '" << csv << "' using 1:5 with lines ls 1 title 'α', '' using 1:2 with lines ls 2 title 'α_d'\n"
    << "set ylabel 'β (deg)'\nplot '" << csv << "' using 1:6 with lines ls 1 title 'β', '' using 1:3 with lines ls 2 title 'β_d'\n"
    << "set xlabel 'time (s)'\nset ylabel 'γ̇ (RPM)'\nplot '" << csv
    << "' using 1:10 with lines ls 1 title 'γ̇', '' using 1:4 with lines ls 2 title 'γ̇_d'\nunset multiplot\n";
  return g.str();
}

// Fig. 3.11: the commanded torques with the motors' limits.
std::string torque_script(const std::string& csv, const std::string& png, const std::string& title,
                          const rt::TorqueLimits<double>& lim, bool cairo) {
  std::ostringstream g;
  g << plot_header(png, 1000, 900, cairo) << "set multiplot layout 3,1 title '" << title << "'\n";
  const char* label[3] = {"τ_α (N m)", "τ_β (N m)", "τ_γ (N m)"};
  for (int i = 0; i < 3; ++i) {
    if (i == 2) g << "set xlabel 'time (s)'\n";
    g << "set yrange [" << -1.4 * lim.max[i] << ":" << 1.4 * lim.max[i] << "]\n";
    g << "set ylabel '" << label[i] << "'\nplot '" << csv << "' using 1:" << 11 + i
      << " with lines ls 3 title 'commanded', '' using 1:" << 14 + i << " with lines ls 1 title 'applied', "
      << lim.max[i] << " with lines ls 2 title 'max torque', " << -lim.max[i] << " with lines ls 2 notitle\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

// Writes the script next to the CSV and runs gnuplot in DIR; returns the PNG names made.
std::vector<std::string> plot(const std::string& dir, const std::string& stem, const sim::Experiment& e,
                              const std::string& controller) {
  const bool cairo = have_pngcairo();
  const auto lim = rt::appendix_a_torque_limits<double>();
  const std::string csv = stem + ".csv", ctrl = controller == "siso" ? "SISO" : "MIMO";
  std::string script;
  std::vector<std::string> pngs;
  if (e.step_coordinate >= 0) {
    const char* what[3] = {"twist angle", "tilt angle", "propeller speed"};
    pngs = {stem + ".png"};
    script = step_script(csv, pngs[0], e.step_coordinate,
                         std::string("Step response of the ") + what[e.step_coordinate] + ", " + ctrl + " controller",
                         lim.max[e.step_coordinate], cairo);
  } else {
    pngs = {stem + ".png", stem + "_torque.png"};
    script = square_script(csv, pngs[0], "Square trajectory, " + ctrl + " controller", cairo) +
             torque_script(csv, pngs[1], "Motor torques, square trajectory, " + ctrl + " controller", lim, cairo);
  }
  const std::string gp = stem + ".gp";
  std::ofstream(dir + "/" + gp) << script;
  const std::string cmd = "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(gp) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "ttgen: warning: gnuplot failed on %s/%s (is gnuplot installed?); no PNG written\n",
                 dir.c_str(), gp.c_str());
    return {};
  }
  return pngs;
}

// ---- Report ---------------------------------------------------------------------------------

void print_table(const sim::Metrics& m) {
  const auto lim = rt::appendix_a_torque_limits<double>();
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

std::string json(const Flags& f, const sim::Experiment& e, const sim::Result& r, const std::string& csv,
                 const std::vector<std::string>& pngs) {
  const sim::Metrics& m = r.metrics;
  const auto lim = rt::appendix_a_torque_limits<double>();
  auto opt_deg = [](const std::optional<double>& v) { return v ? num(*v / kDeg) : std::string("null"); };
  auto per_motor = [](const double* v) {
    return std::string("{\"alpha\": ") + num(v[0]) + ", \"beta\": " + num(v[1]) + ", \"gamma\": " + num(v[2]) + "}";
  };
  std::ostringstream j;
  j << "{\"experiment\": \"" << e.name << "\", \"controller\": \"" << f.controller << "\", \"plant\": \"" << f.plant
    << "\", \"reference\": \"" << f.reference << "\", \"integrator\": \"rk4\", \"plant_rate_hz\": " << num(f.plant_hz)
    << ", \"controller_rate_hz\": " << num(f.controller_hz) << ", \"duration_s\": " << num(e.duration)
    << ", \"simulated_s\": " << num(r.simulated_s)
    << ", \"max_beta_dev_during_alpha_deg\": " << opt_deg(m.max_beta_dev_during_alpha)
    << ", \"max_alpha_dev_during_beta_deg\": " << opt_deg(m.max_alpha_dev_during_beta)
    << ", \"rms_error\": {\"alpha_deg\": " << num(m.rms_error[0] / kDeg) << ", \"beta_deg\": " << num(m.rms_error[1] / kDeg)
    << ", \"gamma_dot_rpm\": " << num(m.rms_error[2] / kRpm) << "}, \"peak_torque\": " << per_motor(m.peak_torque_cmd)
    << ", \"peak_torque_applied\": " << per_motor(m.peak_torque) << ", \"torque_limit\": " << per_motor(lim.max)
    << ", \"saturated_s\": " << per_motor(m.saturated_s) << ", \"bounded\": " << (m.bounded() ? "true" : "false");
  if (m.step) {
    const sim::StepMetrics& s = *m.step;
    const double unit = e.step_coordinate == 2 ? kRpm : kDeg;
    j << ", \"step\": {\"coordinate\": \"" << (e.step_coordinate == 2 ? "gamma_dot" : kAxis[e.step_coordinate])
      << "\", \"unit\": \"" << (e.step_coordinate == 2 ? "rpm" : "deg") << "\", \"initial\": " << num(s.initial / unit)
      << ", \"target\": " << num(s.target / unit) << ", \"final_error\": " << num(s.final_error / unit)
      << ", \"rise_time_s\": " << num(s.rise_time_s) << ", \"overshoot_pct\": " << num(100.0 * s.overshoot)
      << ", \"settling_time_s\": " << num(s.settling_time_s) << "}";
  }
  j << ", \"csv\": \"" << csv << "\", \"png\": [";
  for (size_t i = 0; i < pngs.size(); ++i) j << (i ? ", " : "") << "\"" << pngs[i] << "\"";
  j << "]}";
  return j.str();
}

template <class Plant>
sim::Result run_with_plant(const std::string& controller, const sim::Experiment& e, const sim::Options& o) {
  if (controller == "siso") return sim::simulate<Plant>(rt::SisoController<double>(), e, o);
  return sim::simulate<Plant>(rt::MimoController<double>(), e, o);
}

int run(const Flags& f) {
  require_member("--experiment", f.experiment, sim::experiment_names());
  require_member("--controller", f.controller, {"siso", "mimo"});
  require_member("--plant", f.plant, {"exact-cad", "simplified"});
  require_member("--reference", f.reference, {"thesis", "full"});
  for (const auto& [flag, hz] : {std::pair{"--plant-hz", f.plant_hz}, std::pair{"--controller-hz", f.controller_hz}})
    if (!(hz > 0.0) || !std::isfinite(hz)) throw InputError(std::string(flag) + ": expected a positive rate in Hz");
  const double ratio = f.plant_hz / f.controller_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
    throw InputError("--plant-hz: expected an integer multiple of --controller-hz");
  validate_model(f);
  std::error_code ec;
  std::filesystem::create_directories(f.out, ec);
  if (!std::filesystem::is_directory(f.out)) throw InputError("--out: '" + f.out + "' is not a directory and cannot be created");

  const sim::Experiment e = sim::make_experiment(f.experiment);
  sim::Options o;
  o.plant_hz = f.plant_hz;
  o.controller_hz = f.controller_hz;
  o.full_reference = f.reference == "full";
  const sim::Result r = f.plant == "simplified" ? run_with_plant<sim::SimplifiedPlant>(f.controller, e, o)
                                                : run_with_plant<sim::ExactCadPlant>(f.controller, e, o);

  const std::string stem = f.experiment + "_" + f.controller;
  const std::string csv = f.out + "/" + stem + ".csv";
  write_csv(csv, r);
  std::vector<std::string> pngs = plot(f.out, stem, e, f.controller);
  for (auto& p : pngs) p = f.out + "/" + p;

  std::printf("experiment %s, controller %s (%s)\n", e.name.c_str(), f.controller.c_str(),
              f.controller == "siso" ? "decoupled SISO laws 3.10-3.12" : "computed torque 3.65 on thesis-ch3/ideal");
  std::printf("plant      %s, RK4 at %g Hz (step %g ms); controller at %g Hz, zero-order hold; torques clipped at "
              "Appendix A's limits\n",
              f.plant == "simplified" ? "simplified models 3.1-3.3 (ideal parameters)" : "exact model, CAD parameters",
              f.plant_hz, 1e3 / f.plant_hz, f.controller_hz);
  std::printf("reference  %s; %g s simulated\n",
              o.full_reference ? "full (positions, speeds and accelerations)"
                               : "as the thesis (alpha_d, beta_d, gamma_dot_d; the rest zero)",
              r.simulated_s);
  std::printf("model      %s validated (variant quarter); the compiled-in generated/ code is what runs\n",
              f.model.c_str());
  std::printf("wrote      %s", csv.c_str());
  for (const auto& p : pngs) std::printf(", %s", p.c_str());
  std::printf("\n\n");
  print_table(r.metrics);
  std::printf("%s\n", json(f, e, r, csv, pngs).c_str());
  return r.metrics.bounded() ? 0 : 1;
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "closed-loop simulation of the quarter copter (thesis ch. 3): SISO or MIMO controller on the exact model with "
      "the CAD parameters. --model is checked (variant quarter) but the code compiled from generated/ is what runs. "
      "Writes DIR/<experiment>_<controller>.csv, .gp and .png; prints a table and, last, one JSON line.");
  cmd->add_option("--model", f->model, "model file (validated; the compiled-in generated/ headers run)")
      ->capture_default_str();
  cmd->add_option("--variant", f->variant, "variant (only quarter)")->capture_default_str();
  cmd->add_option("--experiment", f->experiment, "square | step-propeller | step-tilt | step-twist")->required();
  cmd->add_option("--controller", f->controller, "siso | mimo")->required();
  cmd->add_option("--out", f->out, "output directory (created if missing)")->required();
  cmd->add_option("--plant", f->plant, "exact-cad | simplified (eq. 3.1-3.3, the plant of Figs. 3.4-3.6)")
      ->capture_default_str();
  cmd->add_option("--reference", f->reference,
                  "thesis (alpha_d, beta_d, gamma_dot_d only) | full (with speeds and accelerations)")
      ->capture_default_str();
  cmd->add_option("--plant-hz", f->plant_hz, "RK4 rate of the plant")->capture_default_str();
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

}  // namespace ttgen::experiments
