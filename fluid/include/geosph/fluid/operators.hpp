#pragma once
// Corrected SPH gradients over the wet neighbours of one particle, current configuration:
//   L_i = ( sum_j V_j gradW_ij (x) x_ji )^-1,  <grad f>_i = sum_j V_j (f_j - f_i) L_i gradW_ij,
// exact for linear fields wherever L_i is invertible: core/operators/corrected_gradient.hpp (the
// solid's operator) restricted to wet neighbours.
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/operators/corrected_gradient.hpp"
#include "geosph/fluid/uwp.hpp"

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

/// Accepts pairs whose neighbour is wet (the shared operators' predicate).
struct WetNeighbour {
  exec::View<const Index> wet;
  GEOSPH_HD bool operator()(Index, Index j) const { return wet[j] != 0; }
};

template <int D>
GEOSPH_HD Row<D> as_row(const WetRow<D>& r) {
  return Row<D>{r.nb, r.begin, r.end, r.x, r.V};
}

/// L_i from the moment matrix of the wet row; the identity (the uncorrected gradient) when the
/// moments are ill-conditioned (condition number above 1e4, the solid's fallback) or L is
/// unbounded, |L|_F > 4 sqrt(D), the TL solid's limit: a third above a 3D corner (2.97 sqrt(3),
/// the largest of a lattice), so the rows of an intact wet region keep their correction with a
/// margin for deformation (at 3 sqrt(D) a wet 3D corner would sit 1% under the bound and could
/// flip between the two forms from step to step). Why the bound: in the drained Selborne failure a wet particle of the
/// breaking mass with three or four wet neighbours had a well-conditioned but small moment matrix,
/// and its corrected pressure and water-velocity gradients, several times the pair terms, threw it
/// out at 2.9 km/s in a tenth of a second (docs/fluid.md, "Breaking wet mass").
template <int D>
GEOSPH_HD Mat<D> wet_correction(Index i, const WetRow<D>& row, const CubicSpline<D>& w) {
  Mat<D> L;
  if (!correction_from_moment<D>(moment_matrix<D>(i, as_row(row), w, WetNeighbour{row.wet}), L) ||
      !correction_is_bounded<D>(L, Real(4)))
    L = Mat<D>::Identity();
  return L;
}

template <int D>
GEOSPH_HD Vec<D> wet_scalar_gradient(Index i, const WetRow<D>& row, exec::View<const Real> f, const Mat<D>& L,
                                     const CubicSpline<D>& w) {
  return scalar_gradient<D>(i, as_row(row), f, L, w, WetNeighbour{row.wet});
}

/// G_ab = d f_a / d x_b.
template <int D>
GEOSPH_HD Mat<D> wet_vector_gradient(Index i, const WetRow<D>& row, exec::View<const Vec<D>> f, const Mat<D>& L,
                                     const CubicSpline<D>& w) {
  return vector_gradient<D>(i, as_row(row), f, L, w, WetNeighbour{row.wet});
}

/// One pair's share of (G^T u)_i, G the corrected scalar gradient above
/// (<grad f>_m = sum_k V_k (f_k - f_m) L_m gradW_mk), so that G^T V K G is symmetric and
/// D u = -V^-1 G^T (V u) is the divergence adjoint to G (the exact projection, docs/fluid.md).
/// With gradW_ij = gradW(x_i - x_j):
///   (G^T u)_i = sum_j [ -V_i (L_j gradW_ij) . u_j  -  V_j (L_i gradW_ij) . u_i ].
template <int D>
GEOSPH_HD Real corrected_gradient_adjoint_term(Real Vi, Real Vj, const Mat<D>& Li, const Mat<D>& Lj,
                                               const Vec<D>& gradW_ij, const Vec<D>& ui, const Vec<D>& uj) {
  return -Vi * (Lj * gradW_ij).dot(uj) - Vj * (Li * gradW_ij).dot(ui);
}

// ---- the pair-form sums of an impermeable face row (uwp.hpp, "impermeable faces") -----------
// Pairs beyond the kernel radius (the Verlet skin) have F = 0 and add nothing.

/// beta_i = norm sum_j V_j F_ij x_ji over the wet neighbours, the components held by walls
/// (wall_mask, the water's vw_fixed bits) removed: a wall-held direction stays a wall.
template <int D>
GEOSPH_HD Vec<D> face_truncation(Index i, const WetRow<D>& row, const CubicSpline<D>& w, Real eta2, Real norm,
                                 Index wall_mask) {
  Vec<D> beta = Vec<D>::Zero();
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (row.wet[j]) beta += truncation_term<D>(row.x[i], row.x[j], row.V[j], w, eta2);
  }
  beta *= norm;
  hold_components_mask<D>(beta, wall_mask);
  return beta;
}

/// The uncorrected pair gradient G_i(p) = norm sum_j V_j F_ij (p_j - p_i) x_ji over the wet
/// neighbours (pair_gradient_term).
template <int D>
GEOSPH_HD Vec<D> wet_pair_gradient(Index i, const WetRow<D>& row, exec::View<const Real> p, const CubicSpline<D>& w,
                                   Real eta2, Real norm) {
  Vec<D> g = Vec<D>::Zero();
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (row.wet[j]) g += pair_gradient_term<D>(row.x[i], row.x[j], p[i], p[j], row.V[j], w, eta2);
  }
  return norm * g;
}

}  // namespace geosph::fluid
