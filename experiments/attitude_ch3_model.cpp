// The spherical copter's thesis-ch3/cad model (--controller-rules thesis-ch3; attitude_plant.hpp),
// in a translation unit of its own: the header is large (8,000 lines).
#include "attitude_plant.hpp"
#include "twist_tilt_spherical_thesis_ch3_cad.hpp"

namespace ttgen::experiments::attitude {

using Ch3Model = ttgen_generated::twist_tilt_spherical_thesis_ch3_cad::Equations;
static_assert(Ch3Model::kSize == kN, "the spherical copter: 15 coordinates");

TTGEN_DEFINE_COMPILED_MODEL(ThesisCh3CadModel, Ch3Model)

}  // namespace ttgen::experiments::attitude
