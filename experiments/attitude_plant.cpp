// The spherical copter's exact/cad model (attitude_plant.hpp): the committed generated header, in a
// translation unit of its own because it is large (8,300 lines) and slow to compile.
#include "attitude_plant.hpp"
#include "twist_tilt_spherical_exact_cad.hpp"

namespace ttgen::experiments::attitude {

using PlantModel = ttgen_generated::twist_tilt_spherical_exact_cad::Equations;
static_assert(PlantModel::kSize == kN, "the spherical copter: 15 coordinates");
TTGEN_DEFINE_COMPILED_MODEL(ExactCadModel, PlantModel)

}  // namespace ttgen::experiments::attitude
