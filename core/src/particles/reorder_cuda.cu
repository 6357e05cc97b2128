#include "reorder_impl.hpp"

GEOSPH_INSTANTIATE_REORDER(geosph::exec::Cuda)
