#include "water_impl.hpp"

GEOSPH_INSTANTIATE_WATER(geosph::exec::Serial, 2)
GEOSPH_INSTANTIATE_WATER(geosph::exec::Serial, 3)
GEOSPH_INSTANTIATE_WATER(geosph::exec::OpenMP, 2)
GEOSPH_INSTANTIATE_WATER(geosph::exec::OpenMP, 3)
