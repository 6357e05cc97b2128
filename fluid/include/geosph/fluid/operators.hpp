#pragma once
// Corrected SPH gradients over the wet neighbours of one particle, current configuration:
//   L_i = ( sum_j V_j gradW_ij (x) x_ji )^-1,  <grad f>_i = sum_j V_j (f_j - f_i) L_i gradW_ij,
// exact for linear fields wherever L_i is invertible (the same operator as
// solid/operators/corrected_gradient.hpp; fluid may not include solid, so the few lines are here
// until the operator moves to core: docs/fluid.md "What is weak").
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"

namespace geosph::fluid {

/// The wet neighbours of particle i in a CSR row: both wet, within the kernel radius.
template <int D>
struct WetRow {
  const Index* nb;
  Index begin, end;
  exec::View<const Vec<D>> x;
  exec::View<const Real> V;
  exec::View<const Index> wet;
};

template <int D>
GEOSPH_HD Real invert_small(const Mat<D>& A, Mat<D>& inv) {
  inv = Mat<D>::Zero();
  if constexpr (D == 2) {
    const Real det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    if (det == 0) return 0;
    inv << A(1, 1), -A(0, 1), -A(1, 0), A(0, 0);
    inv /= det;
    return det;
  } else {
    Mat<3> c;
    c(0, 0) = A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
    c(0, 1) = A(0, 2) * A(2, 1) - A(0, 1) * A(2, 2);
    c(0, 2) = A(0, 1) * A(1, 2) - A(0, 2) * A(1, 1);
    c(1, 0) = A(1, 2) * A(2, 0) - A(1, 0) * A(2, 2);
    c(1, 1) = A(0, 0) * A(2, 2) - A(0, 2) * A(2, 0);
    c(1, 2) = A(0, 2) * A(1, 0) - A(0, 0) * A(1, 2);
    c(2, 0) = A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0);
    c(2, 1) = A(0, 1) * A(2, 0) - A(0, 0) * A(2, 1);
    c(2, 2) = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    const Real det = A(0, 0) * c(0, 0) + A(0, 1) * c(1, 0) + A(0, 2) * c(2, 0);
    if (det == 0) return 0;
    inv = c / det;
    return det;
  }
}

/// L_i from the moment matrix of the wet row; the identity when the moments are ill-conditioned
/// (condition number above 1e4, as the solid's fallback).
template <int D>
GEOSPH_HD Mat<D> wet_correction(Index i, const WetRow<D>& row, const CubicSpline<D>& w) {
  Mat<D> M = Mat<D>::Zero();
  const Vec<D> xi = row.x[i];
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (!row.wet[j]) continue;
    const Vec<D> r_ij = xi - row.x[j];
    M -= row.V[j] * w.gradient(r_ij) * r_ij.transpose();
  }
  Mat<D> inv;
  const Real det = invert_small<D>(M, inv);
  const Real cond = M.norm() * inv.norm();
  if (det != 0 && cond == cond && cond <= Real(1e4)) return inv;
  return Mat<D>::Identity();
}

template <int D>
GEOSPH_HD Vec<D> wet_scalar_gradient(Index i, const WetRow<D>& row, exec::View<const Real> f, const Mat<D>& L,
                                     const CubicSpline<D>& w) {
  Vec<D> g = Vec<D>::Zero();
  const Vec<D> xi = row.x[i];
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (!row.wet[j]) continue;
    g += row.V[j] * (f[j] - f[i]) * (L * w.gradient(xi - row.x[j]));
  }
  return g;
}

/// G_ab = d f_a / d x_b.
template <int D>
GEOSPH_HD Mat<D> wet_vector_gradient(Index i, const WetRow<D>& row, exec::View<const Vec<D>> f, const Mat<D>& L,
                                     const CubicSpline<D>& w) {
  Mat<D> G = Mat<D>::Zero();
  const Vec<D> xi = row.x[i];
  const Vec<D> fi = f[i];
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (!row.wet[j]) continue;
    G += row.V[j] * (f[j] - fi) * (L * w.gradient(xi - row.x[j])).transpose();
  }
  return G;
}

}  // namespace geosph::fluid
