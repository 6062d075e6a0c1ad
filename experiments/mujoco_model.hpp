// MuJoCo as an independent engine for the same model file: the MJCF of derive/mjcf.hpp loaded
// from memory (MuJoCo's virtual file system, no temporary file), and the propellers' thrust and
// drag as wrenches at their hub sites, the convention of the derived f and d.
#pragma once

#include "model.hpp"

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

namespace ttgen::experiments {

// Loads MJCF text; returns nullptr and MuJoCo's message in `error` if it cannot.
mjModel* load_mjcf(const std::string& xml, std::string& error);

class MujocoModel {
 public:
  // The model's MJCF with its data; checks that MuJoCo's coordinates are the model's, in order.
  // Throws std::runtime_error otherwise.
  explicit MujocoModel(const Model& model);
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  mjModel* m = nullptr;
  mjData* d = nullptr;

  // The generalized force of the propellers at d's current kinematics (after mj_forward,
  // mj_inverse or mj_kinematics): thrust c_p gd^2 along each propeller's joint axis at its hub
  // site and drag -c_t gd |gd| about it (mj_applyFT; xfrc_applied would act at the CoM). Our
  // f + d is minus this. qfrc has nv entries; it is overwritten.
  void propeller_forces(mjtNum* qfrc) const;

 private:
  struct Propeller {
    int body, site, joint, dof;
    double c_p, c_t;
  };
  std::vector<Propeller> propellers_;
};

}  // namespace ttgen::experiments
