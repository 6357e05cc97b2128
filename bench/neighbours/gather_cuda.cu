#include "gather_impl.hpp"
GEOSPH_INSTANTIATE_BENCH_GATHER(geosph::exec::Cuda)
