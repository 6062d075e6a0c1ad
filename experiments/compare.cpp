// ttgen compare: validation of our models against MuJoCo's inverse dynamics along a prescribed
// trajectory (the thesis's virtual experiments, sec. 3.2.6 and 4.8): the command, its files
// (CSV, gnuplot script and plots), its table and its JSON. The pieces are trajectory.hpp and
// torque_comparison.hpp; docs/VALIDATION.md describes the experiment and its results.
#include "commands.hpp"
#include "emit.hpp"
#include "output_dir.hpp"
#include "progress.hpp"
#include "profiles.hpp"
#include "report.hpp"
#include "torque_comparison.hpp"
#include "trajectory.hpp"

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace ttgen::experiments {

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// ---------------------------------------------------------------------------------------------
// The command: files, plots, table, JSON.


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
    << "set key top right font ',8' samplen 3\n"
    << "set format y '%g'\n";  // plain tick labels, never 5x10^-5 beside 0.0001
  // Every figure names the run: the model file and its variant (not enhanced text: an underscore
  // of a file name is no subscript).
  const std::string run = model.file + " (" + model.variant + ")";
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
          << (averaged ? "" : "; a band is the range within each propeller revolution") << "\\n" << run
          << "\" font ',10' noenhanced\n";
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
    << " title \"error (predicted - measured) of each model, averaged over a propeller revolution\\n" << run
    << "\" font ',11' noenhanced\n"
    << "set key outside right font ',9' samplen 4\n";
  static const char* colors[] = {"#000000", "#1f77b4", "#d62728", "#ff7f0e", "#2ca02c",
                                 "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  for (int i = 0; i < n; ++i) {
    g << "set ylabel \"" << gnuplot_label(model, i) << "\"\nset xlabel 't [s]'\n";
    g << (i == cols - 1 ? "set key\n" : "unset key\n") << "plot ";
    for (size_t m = 0; m < r.models.size(); ++m) {
      const int pred = 2 + n + static_cast<int>(m) * n + i, meas = 2 + i;
      g << (m ? ", " : "") << "'torques_revolution_averaged.csv' skip 1 using 1:($" << pred << "-$" << meas
        << ") with lines lw 1.6 dt " << 1 + static_cast<int>(m) % 5 << " lc rgb '" << colors[m % 9] << "' title '"
        << r.models[m].name << "'";  // colour and dash apart
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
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
            // stdout has listed the models as they were done; the long writing and plotting after
            // them say where they are on stderr, on a terminal only.
            progress::start({0, progress::default_max_memory_bytes(), true});
            progress::stage("writing the CSV files");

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
              write_file(out.staged("plot_envelope.csv"), envelope_csv(r, tr));
              write_file(out.staged("plots.gp"), gnuplot_script(plant, r, gnuplot_png_terminal()));
              progress::stage("plotting (gnuplot)");
              plotted = run_gnuplot(out.staging(), "plots.gp");
            }
            progress::stop();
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
