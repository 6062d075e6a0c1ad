// The free copter's exact/cad model (--variant full; attitude_plant.hpp), in a translation unit of
// its own: the header is large (10,000 lines).
#include "attitude_plant.hpp"
#include "twist_tilt_full_exact_cad.hpp"

namespace ttgen::experiments::attitude {

using PlantModel = ttgen_generated::twist_tilt_full_exact_cad::Equations;
static_assert(PlantModel::kSize == kNFull, "the free copter: 18 coordinates");
TTGEN_DEFINE_COMPILED_MODEL(FullExactCadModel, PlantModel)

}  // namespace ttgen::experiments::attitude
