// nbr::label_components for the Cuda space: the same source as the host spaces'.
#include "geosph/core/neighbours/detail/components_impl.hpp"

GEOSPH_INSTANTIATE_COMPONENTS(geosph::exec::Cuda)
