#include "tl_solid_impl.hpp"

GEOSPH_INSTANTIATE_TL_SOLID(geosph::exec::Cuda, 2)
GEOSPH_INSTANTIATE_TL_SOLID(geosph::exec::Cuda, 3)
