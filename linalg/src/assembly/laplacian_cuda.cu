#include "laplacian_impl.hpp"

GEOSPH_INSTANTIATE_LAPLACIAN(geosph::exec::Cuda)
