#include "coupled_impl.hpp"

GEOSPH_INSTANTIATE_COUPLED(geosph::exec::Cuda, 2)
GEOSPH_INSTANTIATE_COUPLED(geosph::exec::Cuda, 3)
