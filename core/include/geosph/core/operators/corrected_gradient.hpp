#pragma once
// Corrected kernel gradients of the mixed total/updated Lagrangian scheme (method.md §3, seed
// eq. 1, 4, 5). One correction matrix per particle mixes both neighbour sets:
//
//   L_i = ( sum_{j in T_i} V0_j gradW0_ij (x) R_ji  +  sum_{j in U_i} V_j gradW_ij (x) r_ji )^-1
//
// and the TL gradient sums over T with reference quantities, the UL gradient over U with current
// ones (the seed's eq. 4 swaps the sets; that is a typo, see method.md):
//
//   <grad0 f>_i = sum_{j in T_i} V0_j (f_j - f_i) (x) L_i gradW0_ij
//   <grad  f>_i = sum_{j in U_i} V_j  (f_j - f_i) (x) L_i gradW_ij
//
// Convention: for a vector field f the gradient returned is G_ab = d f_a / d X_b, so the TL
// velocity gradient is directly dF/dt (the seed writes (grad0 v)^T with the other index order).
// For a linear field f = A X + b the sum <grad0 f> + <grad f> equals A to round-off wherever L_i
// is invertible (patch test, tests/unit/core/operators). Shared by the solid (T and U sets) and
// the pore water (wet neighbours).
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"

namespace geosph {

/// One neighbour row of a CSR list, with the positions and volumes it is summed with.
template <int D>
struct Row {
  const Index* nb;
  Index begin, end;
  exec::View<const Vec<D>> pos;  // X for the T set, x for the U set
  exec::View<const Real> vol;    // V0 for the T set, V for the U set
};

/// Accept every neighbour of a row (masks for damage, set membership or wetness come with the
/// module that sums).
struct EveryNeighbour {
  GEOSPH_HD bool operator()(Index, Index) const { return true; }
};

/// sum_j V_j gradW_ij (x) (pos_j - pos_i) over the accepted neighbours of one row; entries
/// beyond the kernel radius (Verlet skin) contribute zero through the kernel.
template <int D, class Accept = EveryNeighbour>
GEOSPH_HD Mat<D> moment_matrix(Index i, const Row<D>& row, const CubicSpline<D>& w, const Accept& accept = {}) {
  Mat<D> M = Mat<D>::Zero();
  const Vec<D> pi = row.pos[i];
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (!accept(i, j)) continue;
    const Vec<D> r_ij = pi - row.pos[j];
    M -= row.vol[j] * w.gradient(r_ij) * r_ij.transpose();  // gradW (x) r_ji, r_ji = -r_ij
  }
  return M;
}

/// Inverse of a 2x2 or 3x3 matrix by cofactors; returns the determinant (0 when singular, and
/// then inv is zero).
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

/// Default limit on the condition number ||M||_F ||M^-1||_F of the moment matrix. A full
/// lattice gives M = I (condition D); a free corner a few times that; an isolated particle, a
/// pair or a line of particles is singular. Beyond 1e4 the correction amplifies round-off more
/// than it corrects the kernel, so the particle falls back to the uncorrected gradient.
inline constexpr Real default_max_condition = Real(1e4);

/// L = M^-1 when M is well conditioned (returns true), else L = I, the uncorrected gradient
/// (returns false; the solid counts these fallbacks).
template <int D>
GEOSPH_HD bool correction_from_moment(const Mat<D>& M, Mat<D>& L, Real max_condition = default_max_condition) {
  Mat<D> inv;
  const Real det = invert_small<D>(M, inv);
  const Real cond = M.norm() * inv.norm();
  if (det != 0 && cond == cond && cond <= max_condition) {
    L = inv;
    return true;
  }
  L = Mat<D>::Identity();
  return false;
}

/// A correction L = M^-1 from a well-conditioned but small moment matrix (a particle left with a
/// few neighbours: debris in contact, an intact particle whose neighbour set the damage has
/// emptied, a lump of a breaking wet mass) multiplies every pair term of the particle several
/// times over. On a lattice with the cubic spline at h_inf = 1.99 d, |L|_F / sqrt(D) is 0.99
/// inside, 1.6 (2D) / 1.5 (3D) on a face, 2.1 on a 3D edge, 2.5 at a 2D corner and 3.0 at a 3D
/// corner. True when |L|_F <= limit sqrt(D); the solid (tl/detail/passes.hpp) and the pore water
/// (fluid/operators.hpp) say what they use instead.
template <int D>
GEOSPH_HD bool correction_is_bounded(const Mat<D>& L, Real limit) {
  return L.squaredNorm() <= limit * limit * Real(D);
}

/// sum_j V_j (f_j - f_i) (x) L gradW_ij over one row: the corrected gradient of a vector field,
/// G_ab = d f_a / d pos_b. The caller adds the TL and UL parts.
template <int D, class Accept = EveryNeighbour>
GEOSPH_HD Mat<D> vector_gradient(Index i, const Row<D>& row, exec::View<const Vec<D>> f, const Mat<D>& L,
                                 const CubicSpline<D>& w, const Accept& accept = {}) {
  // L is the same for every pair of the row: sum the uncorrected outer products and apply it
  // once, G = (sum_j V_j (f_j - f_i) (x) gradW_ij) L^T (a D x D product per row, not per pair).
  Mat<D> G = Mat<D>::Zero();
  const Vec<D> pi = row.pos[i];
  const Vec<D> fi = f[i];
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (!accept(i, j)) continue;
    G += row.vol[j] * (f[j] - fi) * w.gradient(pi - row.pos[j]).transpose();
  }
  return G * L.transpose();
}

/// The corrected gradient of a scalar field over one row.
template <int D, class Accept = EveryNeighbour>
GEOSPH_HD Vec<D> scalar_gradient(Index i, const Row<D>& row, exec::View<const Real> f, const Mat<D>& L,
                                 const CubicSpline<D>& w, const Accept& accept = {}) {
  Vec<D> g = Vec<D>::Zero();
  const Vec<D> pi = row.pos[i];
  const Real fi = f[i];
  for (Index k = row.begin; k < row.end; ++k) {
    const Index j = row.nb[k];
    if (!accept(i, j)) continue;
    g += row.vol[j] * (f[j] - fi) * w.gradient(pi - row.pos[j]);
  }
  return L * g;  // L applied once per row, as in vector_gradient
}

}  // namespace geosph
