#include "demo_stepper_impl.hpp"

GEOSPH_INSTANTIATE_DEMO(geosph::exec::Cuda)
