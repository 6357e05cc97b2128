#pragma once
// Cubic spline (M4) kernel of Monaghan & Lattanzio (1985), written with the influence radius
// h_inf = 2h that method.md §1 uses: h_inf = 1.99 d by default, so a particle on a cubic lattice
// has 26 neighbours in 3D and 8 in 2D (the next shell, at 2d, falls just outside).
//
//   W(r) = sigma_D / h^D * { 1 - 3/2 q^2 + 3/4 q^3   0 <= q < 1
//                          { 1/4 (2 - q)^3           1 <= q < 2        q = r / h
//                          { 0                       q >= 2
//   sigma_2 = 10 / (7 pi), sigma_3 = 1 / pi.
#include <cmath>

#include "geosph/core/types.hpp"

namespace geosph {

/// Default ratio of the influence radius to the particle spacing (method.md §1).
inline constexpr Real default_radius_factor = Real(1.99);

template <int D>
struct CubicSpline {
  static_assert(D == 2 || D == 3, "2D and 3D only");
  Real h = 1;       // smoothing length
  Real inv_h = 1;
  Real norm = 1;    // sigma_D / h^D

  CubicSpline() = default;
  /// Kernel with influence radius h_inf (h = h_inf / 2).
  GEOSPH_HD explicit CubicSpline(Real influence_radius) { set_radius(influence_radius); }
  /// Kernel for particle spacing d: h_inf = factor * d.
  GEOSPH_HD static CubicSpline from_spacing(Real d, Real factor = default_radius_factor) {
    return CubicSpline(factor * d);
  }

  GEOSPH_HD void set_radius(Real influence_radius) {
    h = influence_radius / 2;
    inv_h = 1 / h;
    const Real pi = Real(3.14159265358979323846);
    norm = D == 2 ? Real(10) / (7 * pi) * inv_h * inv_h : inv_h * inv_h * inv_h / pi;
  }

  GEOSPH_HD Real radius() const { return 2 * h; }

  GEOSPH_HD Real value(Real r) const {
    const Real q = r * inv_h;
    if (q < 1) return norm * (1 - Real(1.5) * q * q + Real(0.75) * q * q * q);
    if (q < 2) {
      const Real t = 2 - q;
      return norm * Real(0.25) * t * t * t;
    }
    return 0;
  }

  /// dW/dr (<= 0).
  GEOSPH_HD Real derivative(Real r) const {
    const Real q = r * inv_h;
    if (q < 1) return norm * inv_h * (-3 * q + Real(2.25) * q * q);
    if (q < 2) {
      const Real t = 2 - q;
      return norm * inv_h * Real(-0.75) * t * t;
    }
    return 0;
  }

  /// Gradient with respect to x_i of W(|x_i - x_j|), given r_ij = x_i - x_j. Zero at r = 0.
  GEOSPH_HD Vec<D> gradient(const Vec<D>& r_ij) const {
    const Real r = r_ij.norm();
    if (r <= 0) return Vec<D>::Zero();
    return (derivative(r) / r) * r_ij;
  }
};

}  // namespace geosph
