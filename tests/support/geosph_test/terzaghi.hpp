#pragma once
// Terzaghi's one-dimensional consolidation: the series solution and V7's column (validation.md
// §A), shared by the drained-top (coupling_v7_test) and base-drained (coupling_impermeable_face_test)
// columns.
#include <cmath>

#include "geosph_test/soil_column.hpp"

namespace terzaghi {

inline constexpr double pi = 3.14159265358979323846;

/// p(z, T) / p0 of Terzaghi's series, z from the drained end, Hd the drainage length.
inline double series(double z, double Hd, double T) {
  double s = 0;
  for (int m = 0; m < 200; ++m) {
    const double M = (2 * m + 1) * pi / 2;
    s += 2 / M * std::sin(M * z / Hd) * std::exp(-M * M * T);
  }
  return s;
}

/// V7's column: 1 m, E = 10 MPa, nu = 0.3, rho_s = 2650, n0 = 0.3, no gravity, spacing d.
inline soil_column::Spec v7_spec(double d) {
  soil_column::Spec s;
  s.d = d;
  s.H = 1.0;
  s.E = 1e7;
  s.nu = 0.3;
  s.rho_s = 2650;
  s.n0 = 0.3;
  s.gravity = false;
  return s;
}

}  // namespace terzaghi
