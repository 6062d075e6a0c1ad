// The free copter's thesis-ch3/cad model (--variant full --controller-rules thesis-ch3;
// attitude_plant.hpp), in a translation unit of its own: the header is large.
#include "attitude_plant.hpp"
#include "twist_tilt_full_thesis_ch3_cad.hpp"

namespace ttgen::experiments::attitude {

using Ch3Model = ttgen_generated::twist_tilt_full_thesis_ch3_cad::Equations;
static_assert(Ch3Model::kSize == kNFull, "the free copter: 18 coordinates");
TTGEN_DEFINE_COMPILED_MODEL(FullThesisCh3CadModel, Ch3Model)

}  // namespace ttgen::experiments::attitude
