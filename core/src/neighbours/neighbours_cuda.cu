// Neighbour builders for the Cuda space: the same source as the host builders.
#include "geosph/core/neighbours/detail/neighbour_list_impl.hpp"

GEOSPH_INSTANTIATE_NEIGHBOURS(geosph::exec::Cuda, 2)
GEOSPH_INSTANTIATE_NEIGHBOURS(geosph::exec::Cuda, 3)
