// The spherical copter's exact/cad plant (attitude.hpp): the committed generated header, in a
// translation unit of its own because it is large (3,800 lines) and slow to compile.
#include "attitude_plant.hpp"
#include "twist_tilt_spherical_exact_cad.hpp"

namespace ttgen::experiments::attitude {

using PlantModel = ttgen_generated::twist_tilt_spherical_exact_cad::Equations;
static_assert(PlantModel::kSize == kN, "the spherical copter: 15 coordinates");

TTGEN_DEFINE_COMPILED_MODEL(ExactCadModel, PlantModel)

Vec ExactPlant::acceleration(const Vec& q, const Vec& qd, const Vec& tau) {
  Eigen::Matrix<double, kN, kN, Eigen::RowMajor> M;
  Vec cqd, f, d, g;
  PlantModel::mass_matrix(q.data(), qd.data(), M.data());
  PlantModel::coriolis_times_qd(q.data(), qd.data(), cqd.data());
  PlantModel::thrust(q.data(), qd.data(), f.data());
  PlantModel::drag(q.data(), qd.data(), d.data());
  PlantModel::gravity(q.data(), qd.data(), g.data());
  return M.llt().solve(tau - cqd - f - d - g);
}

void ExactPlant::step(Vec& q, Vec& qd, const Vec& tau, double h) const {
  const Vec k1q = qd, k1v = acceleration(q, qd, tau);
  const Vec k2q = qd + 0.5 * h * k1v, k2v = acceleration(q + 0.5 * h * k1q, k2q, tau);
  const Vec k3q = qd + 0.5 * h * k2v, k3v = acceleration(q + 0.5 * h * k2q, k3q, tau);
  const Vec k4q = qd + h * k3v, k4v = acceleration(q + h * k3q, k4q, tau);
  q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

}  // namespace ttgen::experiments::attitude
