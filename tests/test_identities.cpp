// Physics identities of the exact equations, the way Pinocchio tests its algorithms: each
// against a computation that does not share the derivation's shortcuts.
//   Mdot = C + C^T      against central finite differences of M along qd (not the complex step
//                       the checks use);
//   C(q, 0) = 0         exactly, at random configurations;
//   T + U conserved     along the unforced exact plant (no thrust, drag or torque) over 10 s.
#include "evaluator.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace ttgen::test {
namespace {

struct Case {
  const char* variant;
  const char* params;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.variant << "/" << c.params; }
std::string case_name(const testing::TestParamInfo<Case>& info) {
  return std::string(info.param.variant) + "_" + info.param.params;
}

class Identities : public testing::TestWithParam<Case> {};

TEST_P(Identities, MdotEqualsCPlusCTransposeByFiniteDifferences) {
  const Derived r = derive_model(GetParam().variant, "exact", GetParam().params);
  const Evaluator eval(r);
  double worst = 0;
  for (const State& s : sample_states(*r.model, 20, 7u)) {
    // Central differences along qd (propellers at ~300 rad/s): a step of 1e-4 rad in the fastest
    // coordinate balances truncation (~step^2) against round-off (~eps / step): 1e-3 and 1e-5 are
    // 10x worse.
    const double h = 1e-4 / Eigen::Map<const Eigen::VectorXd>(s.qd.data(), s.qd.size()).cwiseAbs().maxCoeff();
    State plus = s, minus = s;
    for (int k = 0; k < r.model->size(); ++k) {
      plus.q[k] += h * s.qd[k];
      minus.q[k] -= h * s.qd[k];
    }
    const Eigen::MatrixXd Mdot = (eval(plus).M - eval(minus).M) / (2 * h);
    const Eigen::MatrixXd C = eval(s).C;
    worst = std::max(worst, relative_error(Eigen::MatrixXd(C + C.transpose()), Mdot));
  }
  std::printf("%s/%s: max |C + C^T - Mdot_fd| / max |Mdot| = %.1e\n", GetParam().variant, GetParam().params, worst);
  EXPECT_LT(worst, 1e-7);  // measured 1.2e-8 (quarter/cad), 3.4e-9 (spherical)
}

TEST_P(Identities, CoriolisVanishesAtRest) {
  const Derived r = derive_model(GetParam().variant, "exact", GetParam().params);
  const Evaluator eval(r);
  for (State s : sample_states(*r.model, 20, 8u)) {
    std::fill(s.qd.begin(), s.qd.end(), 0.0);
    const Numeric v = eval(s);
    EXPECT_EQ(v.C.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(v.Cqd.cwiseAbs().maxCoeff(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Exact, Identities,
                         testing::Values(Case{"quarter", "cad"}, Case{"spherical", "ideal"}, Case{"spherical", "cad"}),
                         case_name);

// The total energy of a model file's variant at a state, T = 1/2 qd^T M qd plus U = sum m g0 z.
class Energy {
 public:
  explicit Energy(const Derived& r) : r_(r), eq_(r.d) {
    GiNaC::ex U = 0;
    for (const auto& e : r.d.energies) U += potential_energy(e, r.d.kinematics.bodies[e.body], *r.model);
    U_ = std::make_unique<CompiledProgram>(Program({{0, U}}, r.model->parameter_values()), state_slots(*r.model));
  }
  double operator()(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    const int n = r_.model->size();
    Eigen::MatrixXd M(n, n);
    Eigen::VectorXd unused(n);
    eq_.evaluate(q.data(), qd.data(), M.data(), unused.data(), unused.data(), unused.data(), unused.data());
    const State s{{q.data(), q.data() + n}, {qd.data(), qd.data() + n}};
    double u = 0.0;  // stays 0 if U is 0 (no output)
    U_->run(state_array(*r_.model, s).data(), &u);
    return 0.5 * qd.dot(M * qd) + u;
  }
  // qdd of the unforced plant: M qdd = -(C qd + g).
  Eigen::VectorXd acceleration(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    const int n = r_.model->size();
    Eigen::MatrixXd M(n, n);
    Eigen::VectorXd cqd(n), f(n), d(n), g(n);
    eq_.evaluate(q.data(), qd.data(), M.data(), cqd.data(), f.data(), d.data(), g.data());
    return M.ldlt().solve(-cqd - g);
  }

 private:
  const Derived& r_;
  NumericEquations eq_;
  std::unique_ptr<CompiledProgram> U_;
};

// RK4 over 10 s; the drift of T + U relative to T is RK4's truncation error, O(h^4).
double energy_drift(const Derived& r, Eigen::VectorXd q, Eigen::VectorXd qd, double h) {
  const Energy E(r);
  const double E0 = E(q, qd), T0 = E0 - E(q, Eigen::VectorXd::Zero(q.size()));  // E(q, 0) = U
  double worst = 0;
  const long steps = std::lround(10.0 / h);
  for (long k = 0; k < steps; ++k) {
    const Eigen::VectorXd a1 = E.acceleration(q, qd), v1 = qd;
    const Eigen::VectorXd v2 = qd + 0.5 * h * a1, a2 = E.acceleration(q + 0.5 * h * v1, v2);
    const Eigen::VectorXd v3 = qd + 0.5 * h * a2, a3 = E.acceleration(q + 0.5 * h * v2, v3);
    const Eigen::VectorXd v4 = qd + h * a3, a4 = E.acceleration(q + h * v3, v4);
    q += h / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
    qd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (k % 1000 == 999) worst = std::max(worst, std::abs(E(q, qd) - E0) / std::abs(T0));
  }
  return worst;
}

// One arm with the propeller at 300 rad/s: gravity, the two-bladed rotor's gyroscopic coupling.
TEST(EnergyConservation, QuarterCopterExactCad) {
  const Derived r = derive_model("quarter", "exact", "cad");
  Eigen::VectorXd q(3), qd(3);
  q << 0.3, -0.4, 0.0;
  qd << 1.0, -1.5, 300.0;
  const double drift = energy_drift(r, q, qd, 1e-4);
  std::printf("quarter/exact/cad: max |E - E0| / T0 over 10 s = %.1e\n", drift);
  EXPECT_LT(drift, 5e-11);  // measured 4.2e-12 (quarter), 1.6e-12 (pendulum)
}

// A model that is not the copter: the double pendulum, chaotic under gravity.
TEST(EnergyConservation, DoublePendulumExact) {
  const Derived r = derive_model("two_links", "exact", "offset", false, "double_pendulum");
  Eigen::VectorXd q(2), qd(2);
  q << 1.2, -0.5;
  qd << 0.0, 2.0;
  const double drift = energy_drift(r, q, qd, 1e-4);
  std::printf("double_pendulum/exact/offset: max |E - E0| / T0 over 10 s = %.1e\n", drift);
  EXPECT_LT(drift, 5e-11);  // measured 4.2e-12 (quarter), 1.6e-12 (pendulum)
}

}  // namespace
}  // namespace ttgen::test
