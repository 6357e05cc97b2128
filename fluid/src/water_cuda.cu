#include "water_impl.hpp"

GEOSPH_INSTANTIATE_WATER(geosph::exec::Cuda, 2)
GEOSPH_INSTANTIATE_WATER(geosph::exec::Cuda, 3)
