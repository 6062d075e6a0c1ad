// ttgen compare (experiments/compare.hpp): the thesis's validation experiment (sec. 3.2.6, 4.8)
// against MuJoCo's inverse dynamics.
//   - the thesis trajectories are what docs/VALIDATION.md says, and q, qd, qdd are consistent;
//   - our exact model with the CAD parameters reproduces MuJoCo's torques along them (< 1e-9);
//   - a trajectory CSV reads back exactly (same torques); a malformed one is an InputError naming
//     the file, the column and the line;
//   - the revolution average removes terms periodic in the propeller angle;
//   - the errors are the physically expected ones: the ideal parameters' near-constant twist-torque
//     offset is the gravity torque of the CoM offsets, spin-dominant-propeller drops the coupling of
//     the propeller's acceleration into the twist torque (thesis sec. 3.2.6's two explanations),
//     averaged-rotor is exact on average, gyro-dominant-coupling causes the thesis model's base
//     errors during multi-axis base motion (sec. 4.8);
//   - the command writes its files, ends with one JSON line, and skips the plots without gnuplot.
#include "commands.hpp"
#include "torque_comparison.hpp"
#include "trajectory.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace {

using namespace ttgen;
using namespace ttgen::experiments;

const std::string kModel = TTGEN_SOURCE_DIR "/models/twist_tilt.yaml";
constexpr double kPi = 3.14159265358979323846;

int index_of(const Model& model, const std::string& name) {
  for (int i = 0; i < model.size(); ++i)
    if (model.coordinates[i].name == name) return i;
  ADD_FAILURE() << "no coordinate " << name;
  return 0;
}

int sample_at(const Trajectory& tr, double t) {
  int best = 0;
  for (int s = 0; s < tr.samples(); ++s)
    if (std::abs(tr.t[s] - t) < std::abs(tr.t[best] - t)) best = s;
  return best;
}

int model_index(const Comparison& r, const std::string& name) {
  for (size_t m = 0; m < r.models.size(); ++m)
    if (r.models[m].name == name) return static_cast<int>(m);
  ADD_FAILURE() << "no model " << name;
  return 0;
}

std::vector<ComparedModel> pick(const std::vector<std::string>& names) {
  std::vector<ComparedModel> out;
  for (const auto& m : compared_models())
    for (const auto& n : names)
      if (m.name == n) out.push_back(m);
  EXPECT_EQ(out.size(), names.size());
  return out;
}

// qd is the derivative of q and qdd of qd (central differences, interior samples).
void expect_consistent(const Trajectory& tr) {
  const int n = static_cast<int>(tr.coordinates.size());
  double worst_v = 0, worst_a = 0;
  for (int s = 1; s + 1 < tr.samples(); ++s) {
    const double h = tr.t[s + 1] - tr.t[s - 1];
    for (int i = 0; i < n; ++i) {
      worst_v = std::max(worst_v, std::abs((tr.q[s + 1][i] - tr.q[s - 1][i]) / h - tr.qd[s][i]));
      worst_a = std::max(worst_a, std::abs((tr.qd[s + 1][i] - tr.qd[s - 1][i]) / h - tr.qdd[s][i]));
    }
  }
  EXPECT_LT(worst_v, 1e-3);
  EXPECT_LT(worst_a, 1e-2);
}

// The revolution-averaged error series of one model and coordinate.
std::vector<double> averaged_error(const Comparison& r, const Trajectory& tr, int m, int i) {
  std::vector<double> e, speed;
  for (int s = 0; s < tr.samples(); ++s) {
    e.push_back(r.predicted[m][s][i] - r.measured[s][i]);
    speed.push_back(tr.qd[s][r.window_source[i]]);
  }
  return revolution_average(r.t, e, speed);
}

std::string temp_dir(const std::string& name) {
  return testing::TempDir() + "ttgen_compare_" + name + "_" + std::to_string(::getpid());
}

bool exists(const std::string& path) {
  struct stat st{};
  return stat(path.c_str(), &st) == 0;
}

// ---------------------------------------------------------------------------------------------

TEST(ThesisTrajectory, QuarterIsTheSquareOfFig38) {
  const Model model = load_model(kModel, "quarter", "cad");
  const Trajectory tr = thesis_trajectory(model, 1e-3);
  ASSERT_EQ(tr.samples(), 10001);
  EXPECT_DOUBLE_EQ(tr.t.back(), 10.0);
  const int a = index_of(model, "alpha1"), b = index_of(model, "beta1"), g = index_of(model, "gamma1");
  const double side = 30 * kPi / 180;
  // Corners (0,0) -> (30,0) -> (30,30) -> (0,30) -> (0,0) deg, holding between the legs.
  const std::vector<std::pair<double, std::pair<double, double>>> corners = {
      {0.2, {0, 0}}, {2.6, {side, 0}}, {5.0, {side, side}}, {7.4, {0, side}}, {9.8, {0, 0}}};
  for (const auto& [t, ab] : corners) {
    const int s = sample_at(tr, t);
    EXPECT_NEAR(tr.q[s][a], ab.first, 1e-12) << "t = " << t;
    EXPECT_NEAR(tr.q[s][b], ab.second, 1e-12) << "t = " << t;
    EXPECT_EQ(tr.qd[s][a], 0);
    EXPECT_EQ(tr.qd[s][b], 0);
  }
  // Peak twist/tilt rate 2 * 30 deg / 2 s = 5 RPM (the "about 5 RPM" of thesis sec. 3.2.2).
  double peak = 0;
  for (int s = 0; s < tr.samples(); ++s) peak = std::max({peak, std::abs(tr.qd[s][a]), std::abs(tr.qd[s][b])});
  EXPECT_NEAR(peak * 60 / (2 * kPi), 5.0, 1e-6);
  // Propeller: 2600 RPM (hover) at t = 0, 2300-2900 RPM.
  EXPECT_NEAR(tr.qd[0][g] * 60 / (2 * kPi), 2600, 1e-9);
  for (int s = 0; s < tr.samples(); ++s) {
    EXPECT_GE(tr.qd[s][g] * 60 / (2 * kPi), 2300 - 1e-9);
    EXPECT_LE(tr.qd[s][g] * 60 / (2 * kPi), 2900 + 1e-9);
  }
  expect_consistent(tr);
}

TEST(ThesisTrajectory, SphericalIsFig41) {
  const Model model = load_model(kModel, "spherical", "cad");
  const Trajectory tr = thesis_trajectory(model, 2e-3);
  ASSERT_EQ(tr.samples(), 10001);
  EXPECT_DOUBLE_EQ(tr.t.back(), 20.0);
  const double right = kPi / 2;
  // Each base angle 0 -> 90 -> 0 deg: psi peaks at 5 s, theta at 10 s, phi at 15 s.
  for (const auto& [name, t_peak] : std::vector<std::pair<std::string, double>>{{"psi", 5}, {"theta", 10}, {"phi", 15}}) {
    const int i = index_of(model, name);
    EXPECT_NEAR(tr.q[sample_at(tr, t_peak)][i], right, 1e-12) << name;
    EXPECT_NEAR(tr.q[0][i], 0, 1e-12) << name;
    EXPECT_NEAR(tr.q.back()[i], 0, 1e-12) << name;
    for (int s = 0; s < tr.samples(); ++s) EXPECT_LE(tr.q[s][i], right + 1e-12);
  }
  // The square, stretched to 20 s, on all four arms; propellers 2 and 4 spin negatively.
  for (int arm = 1; arm <= 4; ++arm) {
    const int a = index_of(model, "alpha" + std::to_string(arm)), b = index_of(model, "beta" + std::to_string(arm));
    const int g = index_of(model, "gamma" + std::to_string(arm));
    EXPECT_NEAR(tr.q[sample_at(tr, 10.0)][a], kPi / 6, 1e-12);
    EXPECT_NEAR(tr.q[sample_at(tr, 10.0)][b], kPi / 6, 1e-12);
    EXPECT_EQ(tr.qd[0][g] > 0, arm % 2 == 1) << "gamma" << arm;
  }
  // Base rate peaks where two axes move at once: |omega| = sqrt(2) * pi / 5 s = 8.5 RPM at 7.5 s
  // (the thesis reports about 9.5 RPM for its Fig. 4.1).
  const int s = sample_at(tr, 7.5);
  const double rate = std::hypot(tr.qd[s][index_of(model, "psi")], tr.qd[s][index_of(model, "theta")]);
  EXPECT_NEAR(rate, std::sqrt(2.0) * kPi / 5, 1e-9);
  expect_consistent(tr);
}

// ---------------------------------------------------------------------------------------------

TEST(TrajectoryCsv, RoundTripIsExactAndGivesTheSameTorques) {
  const Model model = load_model(kModel, "quarter", "ideal");
  const Trajectory tr = thesis_trajectory(model, 2e-3);
  const std::string path = temp_dir("roundtrip") + ".csv";
  { std::ofstream(path) << trajectory_csv(tr); }
  const Trajectory back = read_trajectory_csv(path, model);
  std::remove(path.c_str());
  ASSERT_EQ(back.samples(), tr.samples());
  EXPECT_EQ(back.coordinates, tr.coordinates);
  EXPECT_EQ(back.t, tr.t);
  EXPECT_EQ(back.q, tr.q);
  EXPECT_EQ(back.qd, tr.qd);
  EXPECT_EQ(back.qdd, tr.qdd);

  // Same torques, from a CSV whose columns are in another order, with comments and CRLF.
  std::istringstream in(trajectory_csv(tr));
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  {
    std::stringstream hs(header);
    std::string c;
    while (std::getline(hs, c, ',')) names.push_back(c);
  }
  std::string shuffled = "# written by the test\r\n";
  for (size_t k = names.size(); k-- > 0;) shuffled += names[k] + (k ? "," : "\r\n");
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) f.push_back(c);
    for (size_t k = f.size(); k-- > 0;) shuffled += " " + f[k] + (k ? "," : "\r\n");
  }
  const Trajectory shuffled_back = parse_trajectory_csv(shuffled, "shuffled.csv", model);
  const ModelTorques exact(kModel, "quarter", "exact", "ideal");
  std::vector<double> t1(3), t2(3);
  for (int s = 0; s < tr.samples(); s += 7) {
    exact(tr.q[s].data(), tr.qd[s].data(), tr.qdd[s].data(), t1.data());
    exact(shuffled_back.q[s].data(), shuffled_back.qd[s].data(), shuffled_back.qdd[s].data(), t2.data());
    ASSERT_EQ(t1, t2) << "sample " << s;
  }
}

// Expects parse_trajectory_csv to throw an InputError whose message contains every fragment.
void expect_input_error(const std::string& text, const std::vector<std::string>& fragments) {
  const Model model = load_model(kModel, "quarter", "cad");
  try {
    parse_trajectory_csv(text, "bad.csv", model);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.csv: ", 0), 0u) << what;
    for (const auto& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
  }
}

TEST(TrajectoryCsv, MalformedFileIsAnInputErrorNamingTheColumn) {
  const std::string header = "t,q_alpha1,q_beta1,q_gamma1,qd_alpha1,qd_beta1,qd_gamma1,qdd_alpha1,qdd_beta1,qdd_gamma1\n";
  const std::string row0 = "0,0,0,0,0,0,0,0,0,0\n";
  expect_input_error("t,q_alpha1,q_beta1,q_gamma1,qd_alpha1,qd_beta1,qd_gamma1,qdd_alpha1,qdd_beta1\n" + row0,
                     {"column 'qdd_gamma1'", "missing", "alpha1, beta1, gamma1"});
  expect_input_error(header + row0 + "0.1,0,0,0,0,abc,0,0,0,0\n", {"column 'qd_beta1'", "line 3", "'abc' is not a number"});
  expect_input_error(header + row0 + "0.1,0,0,0,0,0,0,0,0,inf\n", {"column 'qdd_gamma1'", "line 3", "not finite"});
  expect_input_error("t,q_alpha1,q_beta,q_gamma1\n", {"column 'q_beta'", "not expected"});
  expect_input_error("t,q_alpha1,q_alpha1\n", {"column 'q_alpha1'", "twice"});
  expect_input_error(header + row0 + "0,0,0,0,0,0,0,0,0,0\n", {"column 't'", "line 3", "increase strictly"});
  expect_input_error(header + row0 + "0.1,0,0,0,0,0,0,0,0\n", {"line 3", "9 fields", "10 columns"});
  expect_input_error(header + row0, {"at least 2"});
  expect_input_error("\n# nothing\n", {"no header row"});

  const Model model = load_model(kModel, "quarter", "cad");
  EXPECT_THROW(read_trajectory_csv(temp_dir("does_not_exist") + ".csv", model), InputError);
  EXPECT_THROW(thesis_trajectory(model, 0.0), InputError);
}

// ---------------------------------------------------------------------------------------------

TEST(RevolutionAverage, RemovesTermsPeriodicInThePropellerAngle) {
  // gamma_dot = 272 rad/s +- 11 %, the thesis profile; x = slow part + once- and twice-per-revolution
  // terms whose amplitudes drift (as the arms' speeds do).
  std::vector<double> t, x, speed, slow;
  for (int k = 0; k <= 4000; ++k) {
    const double tt = k * 1e-3, w0 = 272.27, dw = 31.4, P = 5;
    const double g = w0 * tt + dw * P / (2 * kPi) * (1 - std::cos(2 * kPi * tt / P));
    t.push_back(tt);
    speed.push_back(w0 + dw * std::sin(2 * kPi * tt / P));
    slow.push_back(0.3 + 0.2 * std::sin(tt));
    x.push_back(slow.back() + (1 + 0.5 * std::sin(tt)) * (std::cos(2 * g + 0.3) + 0.5 * std::cos(g)));
  }
  const std::vector<double> a = revolution_average(t, x, speed);
  // Away from the ends (one revolution, ~23 ms, where the windows are shifted inside and only one
  // pass is effective) the residual is ~1e-5 of an oscillation of amplitude ~2; one pass leaves ~2e-3.
  double worst = 0, worst_end = 0;
  for (size_t k = 0; k < t.size(); ++k)
    (t[k] >= 0.025 && t[k] <= t.back() - 0.025 ? worst : worst_end) =
        std::max(t[k] >= 0.025 && t[k] <= t.back() - 0.025 ? worst : worst_end, std::abs(a[k] - slow[k]));
  EXPECT_LT(worst, 2e-5);
  EXPECT_LT(worst_end, 1e-2);
  // A constant is kept exactly, also at the ends; no propeller speed -> the whole-range mean.
  const std::vector<double> c = revolution_average(t, std::vector<double>(t.size(), 1.5), speed);
  for (double v : c) EXPECT_NEAR(v, 1.5, 1e-12);
  const std::vector<double> z = revolution_average(t, slow, std::vector<double>(t.size(), 0.0), 1.0);
  EXPECT_NEAR(z[2000], 0.3 + 0.2 * std::sin(2.0) * std::sin(0.5) / 0.5 * std::sin(0.5) / 0.5, 1e-6);
}

// ---------------------------------------------------------------------------------------------

TEST(Compare, QuarterAgainstMujoco) {
  const Model cad = load_model(kModel, "quarter", "cad");
  const Trajectory tr = thesis_trajectory(cad, 1e-3);
  const Comparison r = compare_torques(kModel, "quarter", tr, compared_models());
  const int n = cad.size();
  const int exact_cad = model_index(r, "exact-cad"), exact_ideal = model_index(r, "exact-ideal");
  const int thesis = model_index(r, "thesis"), thesis_cad = model_index(r, "thesis-cad");
  const int spin = model_index(r, "spin-dominant-propeller"), rotor = model_index(r, "averaged-rotor");
  const int a = index_of(cad, "alpha1"), b = index_of(cad, "beta1"), g = index_of(cad, "gamma1");

  // The exact model with the plant's parameters is MuJoCo, along the whole trajectory.
  for (int i = 0; i < n; ++i) {
    EXPECT_LT(r.max[exact_cad][i] / r.measured_max[i], 1e-9) << r.coordinates[i];
    EXPECT_GT(r.measured_max[i], 1e-2) << r.coordinates[i];
    EXPECT_GT(r.max[thesis_cad][i], 1e3 * r.max[exact_cad][i]) << r.coordinates[i];
  }
  // The thesis model (its rules on the ideal parameters) is worse than the exact ideal model on the
  // tilt and propeller torques (the rules drop the two-bladed propeller's oscillating torques and
  // the propeller's coupling); on the twist torque both are dominated by the CoM offsets.
  EXPECT_GT(r.rms[thesis][b], 1.2 * r.rms[exact_ideal][b]);
  EXPECT_GT(r.max[thesis][b], 2.0 * r.max[exact_ideal][b]);
  EXPECT_GT(r.rms[thesis][g], 10 * r.rms[exact_ideal][g]);

  // The near-constant twist-torque offset of the ideal parameters (thesis sec. 3.2.6) is the
  // gravity torque of the arc's and shaft's CoM offsets: at rest, arm level, -g0 (m_A d_A_y +
  // m_S d_S_y).
  const auto& p = cad.parameter_set.values;
  const double offset = -p.at("g0") * (p.at("m_A") * p.at("d_A_y") + p.at("m_S") * p.at("d_S_y"));
  const std::vector<double> e_ideal = averaged_error(r, tr, exact_ideal, a);
  EXPECT_NEAR(e_ideal[sample_at(tr, 0.1)], offset, 1e-3 * std::abs(offset));

  // spin-dominant-propeller drops the propeller acceleration's coupling into the twist torque
  // (thesis sec. 3.2.6): at t = 5 s (beta = 30 deg, arm at rest) the averaged error is
  // -I_P^z sin(beta) gamma_ddot.
  const int s5 = sample_at(tr, 5.0);
  const double coupling = -p.at("I_P_zz") * std::sin(tr.q[s5][b]) * tr.qdd[s5][g];
  const std::vector<double> e_spin = averaged_error(r, tr, spin, a);
  EXPECT_NEAR(e_spin[s5], coupling, 0.02 * std::abs(coupling));
  EXPECT_GT(std::abs(coupling), 5e-3);

  // averaged-rotor removes only what oscillates within a revolution: large instantaneous error,
  // ~0 on average.
  for (int i : {a, b}) {
    EXPECT_GT(r.rms[rotor][i], 1e-2) << r.coordinates[i];
    EXPECT_LT(r.rms_averaged[rotor][i], 1e-4) << r.coordinates[i];
  }
}

TEST(Compare, SphericalAgainstMujoco) {
  const Model cad = load_model(kModel, "spherical", "cad");
  const Trajectory tr = thesis_trajectory(cad, 2e-3);
  const Comparison r =
      compare_torques(kModel, "spherical", tr, pick({"exact-cad", "thesis-cad", "gyro-dominant-coupling"}));
  const int exact_cad = model_index(r, "exact-cad"), thesis_cad = model_index(r, "thesis-cad");
  const int gyro = model_index(r, "gyro-dominant-coupling");
  for (int i = 0; i < cad.size(); ++i)
    EXPECT_LT(r.max[exact_cad][i] / r.measured_max[i], 1e-9) << r.coordinates[i];
  // The thesis model's base-torque error is what gyro-dominant-coupling drops (the base's
  // quadratic velocity terms), and it peaks while two base axes move at once (5-15 s, sec. 4.8).
  for (const char* name : {"psi", "theta", "phi"}) {
    const int i = index_of(cad, name);
    EXPECT_GT(r.rms_averaged[gyro][i], 0.9 * r.rms_averaged[thesis_cad][i]) << name;
    EXPECT_GT(r.rms_averaged[thesis_cad][i], 0.1 * r.measured_rms[i]) << name;
    const std::vector<double> e = averaged_error(r, tr, thesis_cad, i);
    int worst = 0;
    for (int s = 0; s < tr.samples(); ++s)
      if (std::abs(e[s]) > std::abs(e[worst])) worst = s;
    EXPECT_GE(tr.t[worst], 5.0) << name;
    EXPECT_LE(tr.t[worst], 15.0) << name;
  }
}

// ---------------------------------------------------------------------------------------------

struct CommandRun {
  int code = -1;
  std::string out, err;
};

CommandRun run_command(const std::vector<std::string>& args) {
  CLI::App app;
  auto [cmd, action] = add_compare_command(app);
  std::vector<std::string> argv = {"ttgen", "compare"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> ptrs;
  for (auto& a : argv) ptrs.push_back(a.data());
  CommandRun r;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  try {
    app.parse(static_cast<int>(ptrs.size()), ptrs.data());
    r.code = (cmd && *cmd) ? action() : -2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "ttgen: error: %s\n", e.what());
    r.code = 2;
  } catch (const CLI::ParseError& e) {
    r.code = -3;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  r.out = testing::internal::GetCapturedStdout();
  r.err = testing::internal::GetCapturedStderr();
  return r;
}

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const size_t k = t.rfind('\n');
  return k == std::string::npos ? t : t.substr(k + 1);
}

TEST(CompareCommand, WritesCsvAndEndsWithOneJsonLine) {
  const std::string dir = temp_dir("cmd") + "/nested";
  const CommandRun r = run_command({"--model", kModel, "--variant", "quarter", "--trajectory", "thesis", "--dt", "0.002",
                             "--out", dir, "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"trajectory.csv", "torques.csv", "torques_revolution_averaged.csv", "errors.csv"})
    EXPECT_TRUE(exists(dir + "/" + f)) << f;
  EXPECT_FALSE(exists(dir + "/plots.gp"));
  const std::string json = last_line(r.out);
  const auto j = nlohmann::json::parse(json);  // throws (and fails the test) if it is not JSON
  EXPECT_EQ(j["coordinates"], nlohmann::json({"alpha1", "beta1", "gamma1"})) << json;
  EXPECT_EQ(j["reference"], "mujoco-cad");
  EXPECT_EQ(j["measured_rms"].size(), 3u);
  for (const char* key : {"rms_error", "max_error", "rms_error_revolution_averaged", "max_error_revolution_averaged"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j[key].size(), compared_models().size()) << key;
    for (const auto& m : compared_models()) {
      ASSERT_TRUE(j[key].contains(m.name)) << key << " " << m.name;
      ASSERT_EQ(j[key][m.name].size(), 3u) << key << " " << m.name;
      for (const auto& v : j[key][m.name]) EXPECT_TRUE(v.is_number() && v.get<double>() >= 0) << key << " " << m.name;
    }
  }
  // The table is printed before it.
  EXPECT_NE(r.out.find("RMS error, revolution-averaged"), std::string::npos);
  // The trajectory it wrote reads back as a trajectory and gives the same JSON.
  const CommandRun again = run_command({"--model", kModel, "--variant", "quarter", "--trajectory", dir + "/trajectory.csv",
                                 "--out", dir + "/again", "--no-plots"});
  ASSERT_EQ(again.code, 0) << again.err;
  const auto j2 = nlohmann::json::parse(last_line(again.out));
  for (const char* key : {"rms_error", "max_error", "rms_error_revolution_averaged", "max_error_revolution_averaged"})
    EXPECT_EQ(j[key], j2[key]) << key;
  std::system(("rm -rf '" + temp_dir("cmd") + "'").c_str());
}

TEST(CompareCommand, BadCsvFailsWithExitCode2AndWritesNothing) {
  const std::string dir = temp_dir("bad");
  const std::string csv = dir + ".csv";
  { std::ofstream(csv) << "t,q_alpha1,q_beta1,q_gamma1,qd_alpha1,qd_beta1,qd_gamma1,qdd_alpha1,qdd_beta1\n0,0,0,0,0,0,0,0,0\n"; }
  const CommandRun r = run_command({"--model", kModel, "--variant", "quarter", "--trajectory", csv, "--out", dir});
  std::remove(csv.c_str());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("ttgen: error: " + csv + ": column 'qdd_gamma1' is missing"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir));
}

TEST(CompareCommand, MissingGnuplotSkipsThePlotsWithAWarning) {
  const std::string dir = temp_dir("nognuplot");
  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  ::setenv("PATH", "/nonexistent-ttgen-test", 1);
  const CommandRun r = run_command({"--model", kModel, "--variant", "quarter", "--dt", "0.002", "--models", "thesis",
                             "--out", dir});
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: gnuplot not found"), std::string::npos) << r.err;
  EXPECT_TRUE(exists(dir + "/torques.csv"));
  EXPECT_TRUE(exists(dir + "/plots.gp"));
  EXPECT_FALSE(exists(dir + "/torques_thesis.png"));
  EXPECT_EQ(last_line(r.out).front(), '{');
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
