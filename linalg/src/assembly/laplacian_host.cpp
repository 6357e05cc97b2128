#include "laplacian_impl.hpp"

GEOSPH_INSTANTIATE_LAPLACIAN(geosph::exec::Serial)
GEOSPH_INSTANTIATE_LAPLACIAN(geosph::exec::OpenMP)
