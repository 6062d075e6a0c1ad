// Equivalence of the exact derived equations with MuJoCo (libmujoco 2.2.2), an independent
// recursive rigid-body engine, through the MJCF export (derive/mjcf.hpp). For each variant and
// parameter set, at random states:
//   (1) M(q)            vs MuJoCo's joint-space inertia (mj_fullM of qM after mj_forward),
//   (2) C(q, qd) qd + g vs qfrc_bias (RNE with zero acceleration),
//   (3) f + d           vs minus the generalized force of the propeller wrenches: thrust
//       c_p gd^2 along the propeller joint axis applied at the hub site, drag torque
//       -c_t gd |gd| about it (mj_applyFT; xfrc_applied would act at the CoM, not the hub),
// plus the body frames (our R_NB, p_NB against MuJoCo's xmat, xpos).
// Errors are relative to the largest absolute entry of MuJoCo's matrix/vector at that state
// (relative_error of test_support.hpp).
#include "derivation.hpp"
#include "mjcf.hpp"
#include "mujoco_model.hpp"
#include "program.hpp"
#include "spatial.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

using ttgen::test::relative_error;

// Per quantity, about 10x the largest error measured over every model file, variant and set:
// M agrees to round-off; C qd + g carries MuJoCo's own round-off in its RNE pass.
constexpr double kToleranceM = 1e-14;         // measured 2.2e-15 (iiwa_arm)
constexpr double kToleranceBias = 3e-11;     // measured 3.2e-12 (quarter/ideal)
constexpr double kToleranceForces = 1e-13;   // measured 8.0e-15
constexpr double kToleranceFrames = 1e-14;   // measured 1.0e-15
constexpr int kStates = 60;
constexpr unsigned kSeed = 20210611u;

// Every model file in models/, with each of its variants and parameter sets (read from the file).
struct Case {
  std::string model_file, model, variant, set;
};

std::vector<Case> all_cases() {
  std::vector<std::string> paths;
  for (const char* file : {"twist_tilt", "hexa_twist_tilt", "x_twist_tilt", "octo_twist_tilt", "double_pendulum", "iiwa_arm",
                           "quadruped"})
    paths.push_back(std::string(TTGEN_SOURCE_DIR "/models/") + file + ".yaml");
  paths.push_back(TTGEN_CHAIN_DIR "/chain12.yaml");  // scripts/chain-model 12
  std::vector<Case> cases;
  for (const std::string& path : paths) {
    const ttgen::Model any = ttgen::load_model(path);
    for (const auto& variant : any.variant_names)
      for (const auto& set : any.parameter_set_names) cases.push_back({path, any.name, variant, set});
  }
  return cases;
}

// Readable in test listings (gtest would print the struct's raw bytes).
void PrintTo(const Case& c, std::ostream* os) { *os << c.model << "/" << c.variant << "/" << c.set; }

std::string case_name(const testing::TestParamInfo<Case>& info) {
  return info.param.model + "_" + info.param.variant + "_" + info.param.set;
}


// The sum of some of a derivation's compiled programs (ttgen::Program::combine), flat index ->
// value, on a state's input array (ttgen::state_array); a symmetric program's upper triangle is
// mirrored.
class Evaluator {
 public:
  Evaluator(const std::vector<const ttgen::Program*>& parts, const std::map<std::string, int>& slots, int size,
            int cols = 1, bool symmetric = false)
      : size_(size), cols_(cols), symmetric_(symmetric), program_(sum(parts, size), slots) {}
  Eigen::VectorXd operator()(const std::vector<double>& in) const {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(size_);
    program_.run(in.data(), out.data());
    if (symmetric_)
      for (int i = 0; i < size_ / cols_; ++i)
        for (int j = 0; j < i; ++j) out[i * cols_ + j] = out[j * cols_ + i];
    return out;
  }

 private:
  static ttgen::Program sum(const std::vector<const ttgen::Program*>& parts, int size) {
    std::vector<ttgen::Program::Sum> outputs;
    for (int k = 0; k < size; ++k) {
      ttgen::Program::Sum s{k, {}};
      for (const ttgen::Program* p : parts) s.terms.push_back({p, k});
      outputs.push_back(s);
    }
    return ttgen::Program::combine(outputs);
  }
  int size_, cols_;
  bool symmetric_;
  ttgen::CompiledProgram program_;
};

class MujocoEquivalence : public testing::TestWithParam<Case> {};

TEST_P(MujocoEquivalence, MatchesDerivedEquations) {
  const Case c = GetParam();
  const ttgen::Model model = ttgen::load_model(c.model_file, c.variant, c.set);
  // The structural checks are not what this test is about; skip them to keep it fast.
  const ttgen::Derivation der = ttgen::derive(model, ttgen::parse_rule_set("exact"), /*run_checks=*/false);
  const int n = model.size();
  const GiNaC::exmap values = model.parameter_values();

  // MJCF -> MuJoCo, from memory; the propeller wrenches are compare's (experiments/mujoco_model.hpp).
  const ttgen::experiments::MujocoModel mujoco(model);
  mjModel* m = mujoco.m;
  mjData* d = mujoco.d;
  ASSERT_EQ(m->nq, n);
  ASSERT_EQ(m->nv, n);
  ASSERT_EQ(m->njnt, n);

  // Our coordinate order must be MuJoCo's.
  for (int i = 0; i < n; ++i) {
    const auto& k = model.coordinates[i];
    const int j = mj_name2id(m, mjOBJ_JOINT, k.name.c_str());
    ASSERT_GE(j, 0) << k.name;
    EXPECT_EQ(m->jnt_qposadr[j], i) << k.name;
    EXPECT_EQ(m->jnt_dofadr[j], i) << k.name;
    EXPECT_EQ(m->jnt_type[j], k.type == ttgen::JointType::Prismatic ? mjJNT_SLIDE : mjJNT_HINGE) << k.name;
    EXPECT_EQ(m->dof_damping[i], 0);
    EXPECT_EQ(m->dof_armature[i], 0);
    EXPECT_EQ(m->dof_frictionloss[i], 0);
  }

  // The derivation's own programs: what the emitted code computes.
  const std::map<std::string, int> slots = ttgen::state_slots(model);
  const std::vector<ttgen::Program>& p = der.compiled;  // M, C, C qd, f, d, g
  const Evaluator M_of({&p[0]}, slots, n * n, n, true), bias_of({&p[2], &p[5]}, slots, n), forces_of({&p[3], &p[4]}, slots, n);

  // Body frames present in MuJoCo (merged massless frames are not): R_NB and p_NB, composed body by
  // body from each joint's own rotation and pivot (the expanded R_NB of a deep tree is exponential).
  const ttgen::JointGeometry joints = ttgen::joint_geometry(model);
  std::vector<std::unique_ptr<ttgen::CompiledProgram>> local_programs;  // per body: R_PB (row-major), its pivot
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const auto& bk = der.kinematics.bodies[b];
    const ttgen::Vec3& r = joints.r_PB[b];
    std::vector<std::pair<int, GiNaC::ex>> e;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e.emplace_back(3 * i + j, bk.R_PB[i][j]);
    for (int i = 0; i < 3; ++i) e.emplace_back(9 + i, r[i]);
    local_programs.push_back(std::make_unique<ttgen::CompiledProgram>(ttgen::Program(e, values), slots));
  }
  struct Frame {
    int body, mj_body;
  };
  std::vector<Frame> frames;
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const int id = mj_name2id(m, mjOBJ_BODY, model.bodies[b].name.c_str());
    if (id < 0) {
      EXPECT_TRUE(model.bodies[b].massless) << model.bodies[b].name << " missing in the MJCF";
      continue;
    }
    frames.push_back({static_cast<int>(b), id});
  }
  const auto poses = [&](const std::vector<double>& in) {  // per body: R_NB, p_NB
    std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> pose(model.bodies.size());
    for (size_t b = 0; b < model.bodies.size(); ++b) {
      double v[12] = {0};
      local_programs[b]->run(in.data(), v);
      const Eigen::Matrix3d R_PB = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v);
      const Eigen::Vector3d r(v[9], v[10], v[11]);
      const int parent = model.bodies[b].parent;
      if (parent < 0) pose[b] = {R_PB, r};
      else pose[b] = {pose[parent].first * R_PB, pose[parent].second + pose[parent].first * r};
    }
    return pose;
  };

  // Propellers: each has its hub site (where the thrust acts).
  for (const auto& body : model.bodies)
    if (body.propeller && body.coordinate >= 0) EXPECT_GE(mj_name2id(m, mjOBJ_SITE, ("hub_" + body.name).c_str()), 0) << body.name;

  double err_M = 0, err_bias = 0, err_forces = 0, err_frames = 0;
  std::vector<double> theirs(static_cast<size_t>(n) * n);
  const auto states = ttgen::sample_states(model, kStates, kSeed);
  for (size_t s = 0; s < states.size(); ++s) {
    const auto& st = states[s];
    const std::vector<double> in = ttgen::state_array(model, st);
    mj_resetData(m, d);
    for (int i = 0; i < n; ++i) {
      d->qpos[i] = st.q[i];
      d->qvel[i] = st.qd[i];
    }
    mj_forward(m, d);

    // (1) mass matrix
    mj_fullM(m, theirs.data(), d->qM);
    const Eigen::VectorXd M_ours = M_of(in);
    const Eigen::VectorXd M_theirs = Eigen::Map<const Eigen::VectorXd>(theirs.data(), n * n);
    const double eM = relative_error(M_ours, M_theirs);
    err_M = std::max(err_M, eM);
    EXPECT_LT(eM, kToleranceM) << "M at state " << s;

    // (2) C qd + g
    const Eigen::VectorXd b_ours = bias_of(in);
    const Eigen::VectorXd b_theirs = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, n);
    const double eb = relative_error(b_ours, b_theirs);
    err_bias = std::max(err_bias, eb);
    EXPECT_LT(eb, kToleranceBias) << "C qd + g at state " << s << "\nours:   " << b_ours.transpose()
                              << "\nmujoco: " << b_theirs.transpose();

    // (3) f + d = -(generalized force of thrust at the hub and drag torque)
    std::vector<mjtNum> qfrc(n, 0.0);
    mujoco.propeller_forces(qfrc.data());
    const Eigen::VectorXd f_ours = forces_of(in);
    const Eigen::VectorXd f_theirs = -Eigen::Map<const Eigen::VectorXd>(qfrc.data(), n);
    const double ef = relative_error(f_ours, f_theirs);
    err_forces = std::max(err_forces, ef);
    EXPECT_LT(ef, kToleranceForces) << "f + d at state " << s << "\nours:   " << f_ours.transpose()
                              << "\nmujoco: " << f_theirs.transpose();

    // Frames (absolute: rotations are O(1), positions O(1 m)).
    const auto pose = poses(in);
    for (const Frame& fr : frames) {
      const auto& [R_NB, p_NB] = pose[fr.body];
      double e = 0;
      for (int r = 0; r < 9; ++r) e = std::max(e, std::abs(R_NB(r / 3, r % 3) - d->xmat[9 * fr.mj_body + r]));
      for (int r = 0; r < 3; ++r) e = std::max(e, std::abs(p_NB[r] - d->xpos[3 * fr.mj_body + r]));
      err_frames = std::max(err_frames, e);
      EXPECT_LT(e, kToleranceFrames) << "frame of body " << mj_id2name(m, mjOBJ_BODY, fr.mj_body) << " at state " << s;
    }
  }
  std::printf("  [%s/%s/%s] %d states, n = %d: max rel. error M %.3e, C qd + g %.3e, f + d %.3e; frames %.3e\n",
              c.model.c_str(), c.variant.c_str(), c.set.c_str(), kStates, n, err_M, err_bias, err_forces, err_frames);
  RecordProperty("max_rel_error_M", std::to_string(err_M));
  RecordProperty("max_rel_error_bias", std::to_string(err_bias));
  RecordProperty("max_rel_error_forces", std::to_string(err_forces));

}

INSTANTIATE_TEST_SUITE_P(Models, MujocoEquivalence, testing::ValuesIn(all_cases()), case_name);

// The MJCF itself: principal-axis inertials (no fullinertia), welded fixed joints, hub sites.
TEST(Mjcf, Structure) {
  const ttgen::Model model = ttgen::load_model(TTGEN_SOURCE_DIR "/models/twist_tilt.yaml", "quarter", "cad");
  const std::string xml = ttgen::to_mjcf(model);
  EXPECT_EQ(xml.find("fullinertia"), std::string::npos);
  EXPECT_NE(xml.find("<flag contact=\"disable\"/>"), std::string::npos);
  EXPECT_NE(xml.find("site name=\"hub_propeller1\""), std::string::npos);
  EXPECT_EQ(xml.find("name=\"x\""), std::string::npos);  // locked in this variant
  EXPECT_NE(xml.find("<joint name=\"alpha1\" type=\"hinge\""), std::string::npos);
}

}  // namespace
