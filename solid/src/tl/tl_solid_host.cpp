#include "tl_solid_impl.hpp"

GEOSPH_INSTANTIATE_TL_SOLID(geosph::exec::Serial, 2)
GEOSPH_INSTANTIATE_TL_SOLID(geosph::exec::Serial, 3)
GEOSPH_INSTANTIATE_TL_SOLID(geosph::exec::OpenMP, 2)
GEOSPH_INSTANTIATE_TL_SOLID(geosph::exec::OpenMP, 3)
