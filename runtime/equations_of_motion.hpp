// Eigen-facing adaptor over a generated model (any header in generated/ with baked parameters):
//   M(q) qdd + C(q, qd) qd + f + d + g = tau.
// The generated code itself stays Eigen-free; this is where fixed-size Eigen types come in.
#pragma once

#include <Eigen/Dense>

namespace ttgen::runtime {

template <class Generated, typename T = double>
struct EquationsOfMotion {
  static constexpr int N = Generated::kSize;
  static_assert(!Generated::kRuntimeParams, "use a header generated without --runtime-params");
  using Vector = Eigen::Matrix<T, N, 1>;
  using Matrix = Eigen::Matrix<T, N, N, Eigen::RowMajor>;  // the generated arrays are row-major

  static Matrix mass_matrix(const Vector& q) {
    Matrix M;
    Generated::mass_matrix(q.data(), static_cast<const T*>(nullptr), M.data());
    return M;
  }
  static Matrix coriolis_matrix(const Vector& q, const Vector& qd) { return matrix_of<&call_coriolis>(q, qd); }
  static Vector coriolis_times_qd(const Vector& q, const Vector& qd) { return vector_of<&call_cqd>(q, qd); }
  static Vector thrust(const Vector& q, const Vector& qd) { return vector_of<&call_thrust>(q, qd); }
  static Vector drag(const Vector& q, const Vector& qd) { return vector_of<&call_drag>(q, qd); }
  static Vector gravity(const Vector& q) {
    Vector g;
    Generated::gravity(q.data(), static_cast<const T*>(nullptr), g.data());
    return g;
  }
  // Everything but the inertial term: C qd + f + d + g.
  static Vector bias(const Vector& q, const Vector& qd) {
    return coriolis_times_qd(q, qd) + thrust(q, qd) + drag(q, qd) + gravity(q);
  }
  // qdd for given motor torques.
  static Vector forward_dynamics(const Vector& q, const Vector& qd, const Vector& tau) {
    return mass_matrix(q).ldlt().solve(tau - bias(q, qd));
  }
  // tau needed for a given qdd.
  static Vector inverse_dynamics(const Vector& q, const Vector& qd, const Vector& qdd) {
    return mass_matrix(q) * qdd + bias(q, qd);
  }

 private:
  using Fn = void (*)(const T*, const T*, T*);
  static void call_coriolis(const T* q, const T* qd, T* o) { Generated::coriolis_matrix(q, qd, o); }
  static void call_cqd(const T* q, const T* qd, T* o) { Generated::coriolis_times_qd(q, qd, o); }
  static void call_thrust(const T* q, const T* qd, T* o) { Generated::thrust(q, qd, o); }
  static void call_drag(const T* q, const T* qd, T* o) { Generated::drag(q, qd, o); }
  template <Fn F>
  static Matrix matrix_of(const Vector& q, const Vector& qd) {
    Matrix m;
    F(q.data(), qd.data(), m.data());
    return m;
  }
  template <Fn F>
  static Vector vector_of(const Vector& q, const Vector& qd) {
    Vector v;
    F(q.data(), qd.data(), v.data());
    return v;
  }
};

}  // namespace ttgen::runtime
