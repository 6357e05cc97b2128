// nbr::label_components for the host spaces.
#include "geosph/core/neighbours/detail/components_impl.hpp"

GEOSPH_INSTANTIATE_COMPONENTS(geosph::exec::Serial)
GEOSPH_INSTANTIATE_COMPONENTS(geosph::exec::OpenMP)
