#pragma once
// Right polar decomposition F = R U (R proper rotation, U symmetric positive definite) of a
// deformation gradient with det F > 0, host and device.
//
// Algorithm: one-sided (Hestenes) Jacobi, i.e. the Jacobi eigen-iteration of C = F^T F carried
// out on F itself without forming C. Rotations V from the right make the columns g_k of
// G = F V mutually orthogonal; each rotation is the 2x2 symmetric Jacobi rotation of the Gram
// pair [[g_p.g_p, g_p.g_q], [g_p.g_q, g_q.g_q]] (the (p,q) block of V^T C V), recomputed from G
// so that no rounding accumulates in C. Then sigma_k = |g_k| (the principal stretches, the
// square roots of the eigenvalues of C), V its eigenvectors, and
//   U = V diag(sigma) V^T,   R = F U^{-1} = sum_k (g_k / sigma_k) v_k^T.
// Same sweep cap and relative stop criterion as sym_eig: a pair is skipped when
// |g_p.g_q| <= eps |g_p| |g_q|.
//
// Why not sym_eig(F^T F): forming C squares the condition number kappa = sigma_max/sigma_min;
// R = F U^{-1} then has ||R^T R - I|| and ||R - R_exact|| ~ eps kappa^2 (measured: 76 eps at
// kappa = 10, 1e4 eps at kappa = 100). Here the columns of R are orthogonal to ~eps for any
// kappa and R, U are accurate to ~eps kappa, which is the conditioning of the problem
// (tests/unit/core/math/polar_test.cpp).
//
// For det F < 0 the same formulas give an R with det R = -1; det F = 0 gives non-finite R.
#include "geosph/core/math/sym_eig.hpp"

namespace geosph::math {

/// F = R U for det F > 0: R proper rotation, U symmetric positive definite (exactly symmetric).
/// Returns the number of one-sided Jacobi sweeps done.
template <int D, class T>
GEOSPH_HD inline int polar(const MatT<T, D>& F, MatT<T, D>& R, MatT<T, D>& U) {
  static_assert(D == 2 || D == 3, "polar: D must be 2 or 3");
  using detail::m_fabs;
  using detail::m_sqrt;
  T g[D * D], v[D * D];  // columns of G = F V and V, column-major
  for (int k = 0; k < D; ++k)
    for (int i = 0; i < D; ++i) {
      g[k * D + i] = F(i, k);
      v[k * D + i] = (i == k) ? T(1) : T(0);
    }
  constexpr int np = D == 2 ? 1 : 3;
  constexpr int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  int sweeps = 0;
  while (sweeps < kJacobiMaxSweeps) {
    ++sweeps;
    bool all_skipped = true;
    for (int ip = 0; ip < np; ++ip) {
      T* gp = g + pairs[ip][0] * D;
      T* gq = g + pairs[ip][1] * D;
      T alpha = T(0), beta = T(0), gamma = T(0);
      for (int i = 0; i < D; ++i) {
        alpha += gp[i] * gp[i];
        beta += gq[i] * gq[i];
        gamma += gp[i] * gq[i];
      }
      const bool skip = m_fabs(gamma) <= epsilon<T>() * m_sqrt(alpha) * m_sqrt(beta);
      all_skipped = all_skipped && skip;
      const T tau = (beta - alpha) / (skip ? T(1) : T(2) * gamma);
      T t = detail::m_copysign(T(1), tau) / (m_fabs(tau) + m_sqrt(T(1) + tau * tau));
      t = skip ? T(0) : t;
      const T c = T(1) / m_sqrt(T(1) + t * t);
      const T s = t * c;
      const T h = s / (T(1) + c);  // correction form, as in sym_eig
      T* vp = v + pairs[ip][0] * D;
      T* vq = v + pairs[ip][1] * D;
      for (int i = 0; i < D; ++i) {
        const T xp = gp[i], xq = gq[i];
        gp[i] = xp - s * (xq + h * xp);
        gq[i] = xq + s * (xp - h * xq);
        const T yp = vp[i], yq = vq[i];
        vp[i] = yp - s * (yq + h * yp);
        vq[i] = yq + s * (yp - h * yq);
      }
    }
    if (all_skipped) break;
  }
  T sigma[D], inv_sigma[D];
  for (int k = 0; k < D; ++k) {
    T n2 = T(0);
    for (int i = 0; i < D; ++i) n2 += g[k * D + i] * g[k * D + i];
    sigma[k] = m_sqrt(n2);
    inv_sigma[k] = T(1) / sigma[k];
  }
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) {
      T r = T(0);
      for (int k = 0; k < D; ++k) r += g[k * D + i] * inv_sigma[k] * v[k * D + j];
      R(i, j) = r;
    }
  for (int i = 0; i < D; ++i)
    for (int j = i; j < D; ++j) {
      T u = T(0);
      for (int k = 0; k < D; ++k) u += v[k * D + i] * sigma[k] * v[k * D + j];
      U(i, j) = u;
      U(j, i) = u;
    }
  return sweeps;
}

}  // namespace geosph::math
