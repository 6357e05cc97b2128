#pragma once
// Pointwise physics of the total-Lagrangian solid passes (method.md §3–4), one particle at a
// time over its reference-configuration neighbour row T_i. No loops over particles and no memory
// management here: the drivers in solid/src/tl call these from exec::for_each on every backend.
//
//   deformation_and_stress:  L_i, F_i = <grad0 x>_i (F from positions: exactly orthogonal for a
//                            rigid rotation, so objectivity holds to round-off; it equals the
//                            incremental F^n + dt <grad0 v^{n+1}> because the operator is linear),
//                            dF = F^{n+1} (F^n)^-1, B_e^trial = dF B_e dF^T, return mapping,
//                            nominal stress P = tau F^-T
//   internal_force:          f_i = sum_j V0_i V0_j (P_i L_i + P_j L_j) gradW0_ij  (equal and
//                            opposite pair forces) + Ganzenmüller's hourglass force
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/solid/constitutive/stress_update.hpp"
#include "geosph/solid/operators/corrected_gradient.hpp"

namespace geosph::solid {

/// Views of the solid state used by the TL passes (trivially copyable: captured by kernels).
template <int D>
struct TLState {
  exec::View<const Index> offsets, neighbours;  // T lists (CSR)
  exec::View<const Vec<D>> X, x;
  exec::View<const Real> V0, m;
  exec::View<Mat<D>> L, F, Be, tau, P;
  exec::View<Real> Be_zz, tau_zz, eps_p;  // Be_zz, tau_zz: 2D plane strain only
  exec::View<Index> corrected;            // 1 where L_i = M_i^-1, 0 where it fell back to I
  CubicSpline<D> w;
};

/// Correction matrix, deformation gradient, stress update and nominal stress of particle i.
template <int D, class Model>
GEOSPH_HD void deformation_and_stress(Index i, const TLState<D>& s, const Model& model) {
  const Row<D> row{s.neighbours.data(), s.offsets[i], s.offsets[i + 1], s.X, s.V0};
  Mat<D> L;
  s.corrected[i] = correction_from_moment<D>(moment_matrix<D>(i, row, s.w), L) ? 1 : 0;
  const Mat<D> F_new = vector_gradient<D>(i, row, s.x, L, s.w);
  Mat<D> F_old_inv, F_new_inv;
  invert_small<D>(s.F[i], F_old_inv);
  const Real J = invert_small<D>(F_new, F_new_inv);
  const Mat<D> dF = F_new * F_old_inv;
  const Mat<D> Be_trial = dF * s.Be[i] * dF.transpose();
  StressUpdate<D> u;
  if constexpr (D == 2)
    u = stress_update(model, Be_trial, s.Be_zz[i], s.eps_p[i]);  // plane strain: F_zz = 1
  else
    u = stress_update(model, Be_trial, s.eps_p[i]);
  s.L[i] = L;
  s.F[i] = F_new;
  s.Be[i] = u.Be;
  s.tau[i] = u.tau;
  s.eps_p[i] = u.eps_p;
  if constexpr (D == 2) {
    s.Be_zz[i] = u.Be_zz;
    s.tau_zz[i] = u.tau_zz;
  }
  // An inverted or collapsed particle (J <= 0) carries no nominal stress rather than NaN; the
  // watchdog reports the run if that spreads.
  s.P[i] = J > 0 ? Mat<D>(u.tau * F_new_inv.transpose()) : Mat<D>(Mat<D>::Zero());
}

/// Internal force on particle i from its T neighbours, with hourglass control of strength
/// `hourglass` (Ganzenmüller, CMAME 286, 2015, eq. 23; E the Young's modulus).
template <int D>
GEOSPH_HD Vec<D> internal_force(Index i, const TLState<D>& s, Real hourglass, Real E) {
  Vec<D> f = Vec<D>::Zero();
  const Vec<D> Xi = s.X[i], xi = s.x[i];
  const Mat<D> PLi = s.P[i] * s.L[i];
  const Mat<D> Fi = s.F[i];
  for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
    const Index j = s.neighbours[k];
    const Vec<D> X_ij = s.X[j] - Xi;  // reference separation, from i to j
    const Real R = X_ij.norm();
    if (R <= 0) continue;
    const Vec<D> gradW = s.w.gradient(-X_ij);  // d W(|X_i - X_j|) / d X_i
    const Real VV = s.V0[i] * s.V0[j];
    f += VV * (PLi + s.P[j] * s.L[j]) * gradW;
    if (hourglass > 0) {
      // Error of the separation the two deformation gradients predict against the actual one,
      // projected on the pair: a zero-energy mode shows as a nonzero error.
      const Vec<D> x_ij = s.x[j] - xi;
      const Real r = x_ij.norm();
      if (r > 0) {
        const Vec<D> e = x_ij / r;
        const Real delta = ((Fi + s.F[j]) * X_ij - 2 * x_ij).dot(e);
        f -= Real(0.5) * hourglass * VV * s.w.value(R) * E / (R * R) * delta * e;
      }
    }
  }
  return f;
}

}  // namespace geosph::solid
