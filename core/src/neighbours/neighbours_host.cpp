// Neighbour builders for the host spaces.
#include "geosph/core/neighbours/detail/neighbour_list_impl.hpp"

GEOSPH_INSTANTIATE_NEIGHBOURS(geosph::exec::Serial, 2)
GEOSPH_INSTANTIATE_NEIGHBOURS(geosph::exec::Serial, 3)
GEOSPH_INSTANTIATE_NEIGHBOURS(geosph::exec::OpenMP, 2)
GEOSPH_INSTANTIATE_NEIGHBOURS(geosph::exec::OpenMP, 3)
