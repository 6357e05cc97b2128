#include "coupled_impl.hpp"

GEOSPH_INSTANTIATE_COUPLED(geosph::exec::Serial, 2)
GEOSPH_INSTANTIATE_COUPLED(geosph::exec::Serial, 3)
GEOSPH_INSTANTIATE_COUPLED(geosph::exec::OpenMP, 2)
GEOSPH_INSTANTIATE_COUPLED(geosph::exec::OpenMP, 3)
