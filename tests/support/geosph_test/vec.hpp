#pragma once
// A D-vector from up to three coordinates (z ignored in 2D), for test set-up code.
#include "geosph/core/types.hpp"

namespace geosph_test {
template <int D>
geosph::Vec<D> vec(double x, double y, double z = 0) {
  geosph::Vec<D> v;
  v[0] = geosph::Real(x);
  v[1] = geosph::Real(y);
  if constexpr (D == 3) v[2] = geosph::Real(z);
  return v;
}
}  // namespace geosph_test
