#pragma once
// Pointwise pieces of the particle Laplacian (laplacian.hpp): the pair weight and the symmetric
// pair coefficient. Written so that c(i, j) and c(j, i) are bitwise equal: every factor is a
// symmetric expression evaluated in a fixed order.
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/math/scalar.hpp"
#include "geosph/core/types.hpp"

namespace geosph::linalg {

/// F(r) = -r W'(r) / (r^2 + eta^2) >= 0, i.e. -(x_ij . grad_i W_ij) / (r_ij^2 + eta^2).
template <int D>
GEOSPH_HD inline Real pair_weight(const CubicSpline<D>& w, Real r2, Real eta2) {
  const Real r = math::detail::m_sqrt(r2);
  return -w.derivative(r) * r / (r2 + eta2);
}

/// c_ij = n_ij V_i V_j (kappa_i + kappa_j) F_ij  (>= 0, symmetric in i and j).
GEOSPH_HD inline Real pair_coefficient(Real n_ij, Real Vi, Real Vj, Real ki, Real kj, Real F) {
  return ((n_ij * (Vi * Vj)) * (ki + kj)) * F;
}

/// Insertion sort of (cols, vals) by column, for one short CSR row.
template <class I>
GEOSPH_HD inline void sort_row(I* cols, Real* vals, Index n) {
  for (Index a = 1; a < n; ++a) {
    const I c = cols[a];
    const Real v = vals[a];
    Index b = a - 1;
    while (b >= 0 && cols[b] > c) {
      cols[b + 1] = cols[b];
      vals[b + 1] = vals[b];
      --b;
    }
    cols[b + 1] = c;
    vals[b + 1] = v;
  }
}

}  // namespace geosph::linalg
