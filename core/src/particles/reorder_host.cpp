#include "reorder_impl.hpp"

GEOSPH_INSTANTIATE_REORDER(geosph::exec::Serial)
GEOSPH_INSTANTIATE_REORDER(geosph::exec::OpenMP)
