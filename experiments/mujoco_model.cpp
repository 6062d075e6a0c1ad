#include "mujoco_model.hpp"

#include "mjcf.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace ttgen::experiments {

mjModel* load_mjcf(const std::string& xml, std::string& error) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB of file-name slots: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    error = "cannot make a virtual file for the MJCF";
    return nullptr;
  }
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  char message[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), message, sizeof message);
  mj_deleteVFS(vfs.get());
  if (!m) error = message;
  return m;
}

namespace {
double numeric_value(const GiNaC::ex& e, const GiNaC::exmap& values) {
  const GiNaC::ex v = e.subs(values).evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(v)) throw std::runtime_error("MuJoCo model: a coefficient is not a number");
  return GiNaC::ex_to<GiNaC::numeric>(v).to_double();
}
}  // namespace

MujocoModel::MujocoModel(const Model& model) {
  std::string error;
  m = load_mjcf(to_mjcf(model), error);
  if (!m) throw std::runtime_error("MuJoCo cannot load the MJCF: " + error);
  d = mj_makeData(m);
  if (m->nq != model.size() || m->nv != model.size())
    throw std::runtime_error("the MJCF's coordinates are not the model's");
  for (int i = 0; i < model.size(); ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, model.coordinates[i].name.c_str());
    if (j < 0 || m->jnt_qposadr[j] != i || m->jnt_dofadr[j] != i)
      throw std::runtime_error("MJCF joint order differs from the model's at " + model.coordinates[i].name);
  }
  const GiNaC::exmap values = model.parameter_values();
  for (const auto& body : model.bodies) {
    if (!body.propeller || body.coordinate < 0) continue;
    Propeller p;
    p.body = mj_name2id(m, mjOBJ_BODY, body.name.c_str());
    p.site = mj_name2id(m, mjOBJ_SITE, ("hub_" + body.name).c_str());
    p.joint = mj_name2id(m, mjOBJ_JOINT, model.coordinates[body.coordinate].name.c_str());
    if (p.body < 0 || p.site < 0 || p.joint < 0) throw std::runtime_error("propeller " + body.name + " missing in the MJCF");
    p.dof = m->jnt_dofadr[p.joint];
    p.c_p = numeric_value(body.propeller->thrust, values);
    p.c_t = numeric_value(body.propeller->drag, values);
    propellers_.push_back(p);
  }
}

MujocoModel::~MujocoModel() {
  if (d) mj_deleteData(d);
  if (m) mj_deleteModel(m);
}

void MujocoModel::propeller_forces(mjtNum* qfrc) const {
  std::fill(qfrc, qfrc + m->nv, 0.0);
  for (const auto& p : propellers_) {
    const double gd = d->qvel[p.dof];
    const mjtNum* axis = d->xaxis + 3 * p.joint;
    mjtNum force[3], torque[3], point[3];
    for (int r = 0; r < 3; ++r) {
      force[r] = p.c_p * gd * gd * axis[r];
      torque[r] = -p.c_t * gd * std::abs(gd) * axis[r];
      point[r] = d->site_xpos[3 * p.site + r];
    }
    mj_applyFT(m, d, force, torque, point, p.body, qfrc);
  }
}

}  // namespace ttgen::experiments
