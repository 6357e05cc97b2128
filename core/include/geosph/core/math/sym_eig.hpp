#pragma once
// Eigen-decomposition of a small symmetric matrix, host and device:
//
//   sym_eig(A, lambda, Q):  A = Q diag(lambda) Q^T, Q orthonormal with det Q = +1 (columns are
//                           the eigenvectors), lambda sorted descending.
//
// Only the symmetric part of A is used (off-diagonal entries are read as (A_ij + A_ji) / 2).
//
// Algorithm: Jacobi rotations. 2x2: one rotation diagonalises the matrix exactly (closed form).
// 3x3: cyclic Jacobi sweeps over the pairs (0,1), (0,2), (1,2), at most kJacobiMaxSweeps sweeps.
// A rotation of the pair (p,q) is skipped when |a_pq| <= eps * sqrt(|a_pp| |a_qq|) (relative
// threshold, Demmel-Veselic), and the iteration stops after the first sweep that skips all three
// pairs. Repeated eigenvalues need no special case: A = c I stops at once with Q = I, and
// (near-)repeated pairs converge like any other (Jacobi's quadratic convergence does not depend on
// the eigenvalue gaps). The rotation angle is the closed form theta = atan2(2 a_pq, a_qq - a_pp)/2
// with |theta| <= pi/4, computed algebraically (t = tan theta, no trigonometric calls) as in
// Golub & Van Loan, "Matrix Computations", Alg. 8.5.1; the skip is a select, not a branch.
//
// Accuracy (tests/unit/core/math/sym_eig_test.cpp): eigenvalue error <= a few eps * ||A||,
// ||Q diag(lambda) Q^T - A|| / ||A|| and ||Q^T Q - I|| a few eps.
#include "geosph/core/math/scalar.hpp"

namespace geosph::math {

/// Sweep cap of the 3x3 Jacobi iteration. Converged inputs need 2-4 sweeps; the cap only bounds
/// the work for pathological (e.g. non-finite) input.
constexpr int kJacobiMaxSweeps = 12;

namespace detail {

/// One Jacobi rotation of the pair (p,q) of a symmetric matrix held as scalars: app, aqq, apq
/// and the two entries arp, arq of the remaining row r (3x3 only; pass dummies for 2x2). The
/// eigenvector columns vp, vq (n entries each) are rotated too. Returns true when the rotation was
/// skipped because apq is already negligible.
template <class T>
GEOSPH_HD inline bool jacobi_rotate(T& app, T& aqq, T& apq, T& arp, T& arq, T* vp, T* vq, int n) {
  const T b = apq;
  const T thr = epsilon<T>() * m_sqrt(m_fabs(app)) * m_sqrt(m_fabs(aqq));
  const bool skip = m_fabs(b) <= thr;  // also true for b == 0
  // tau = cot(2 theta); t = tan(theta) is the root of t^2 + 2 tau t - 1 = 0 of smaller modulus.
  // Huge tau (tau^2 overflows) gives t = 0, the correct limit.
  const T tau = (aqq - app) / (skip ? T(1) : T(2) * b);
  T t = m_copysign(T(1), tau) / (m_fabs(tau) + m_sqrt(T(1) + tau * tau));
  t = skip ? T(0) : t;
  const T c = T(1) / m_sqrt(T(1) + t * t);
  const T s = t * c;
  app -= t * b;
  aqq += t * b;
  apq = skip ? b : T(0);
  // Rotations written as corrections, x' = x - s (y + h x) with h = tan(theta/2) = s / (1 + c),
  // equivalent to x' = c x - s y but with rounding proportional to s (Numerical Recipes, jacobi).
  const T h = s / (T(1) + c);
  const T rp = arp, rq = arq;
  arp = rp - s * (rq + h * rp);
  arq = rq + s * (rp - h * rq);
  for (int i = 0; i < n; ++i) {
    const T xp = vp[i], xq = vq[i];
    vp[i] = xp - s * (xq + h * xp);
    vq[i] = xq + s * (xp - h * xq);
  }
  return skip;
}

template <class T>
GEOSPH_HD inline void cswap(T& a, T& b) {
  const T t = a;
  a = b;
  b = t;
}

}  // namespace detail

/// Symmetric eigen-decomposition A = Q diag(lambda) Q^T, lambda descending, Q orthonormal with
/// det Q = +1. D = 2 (closed form) or 3 (cyclic Jacobi). Returns the number of sweeps done
/// (2x2: 1; 3x3: at most kJacobiMaxSweeps, the last one being the sweep that found nothing to
/// rotate unless the cap was hit).
template <int D, class T>
GEOSPH_HD inline int sym_eig(const MatT<T, D>& A, VecT<T, D>& lambda, MatT<T, D>& Q) {
  static_assert(D == 2 || D == 3, "sym_eig: D must be 2 or 3");
  // Eigenvector columns as plain arrays, column-major: v[k * D + i] = Q(i, k).
  T v[D * D];
  for (int k = 0; k < D; ++k)
    for (int i = 0; i < D; ++i) v[k * D + i] = (i == k) ? T(1) : T(0);

  int sweeps = 0;
  if constexpr (D == 2) {
    T a00 = A(0, 0), a11 = A(1, 1), a01 = T(0.5) * (A(0, 1) + A(1, 0));
    T d0 = T(0), d1 = T(0);  // no third row
    detail::jacobi_rotate(a00, a11, a01, d0, d1, v, v + 2, 2);
    sweeps = 1;
    // Descending order; swapping the columns and negating one keeps det Q = +1.
    if (a00 < a11) {
      detail::cswap(a00, a11);
      for (int i = 0; i < 2; ++i) {
        const T x = v[i];
        v[i] = v[2 + i];
        v[2 + i] = -x;
      }
    }
    lambda(0) = a00;
    lambda(1) = a11;
  } else {
    T a00 = A(0, 0), a11 = A(1, 1), a22 = A(2, 2);
    T a01 = T(0.5) * (A(0, 1) + A(1, 0));
    T a02 = T(0.5) * (A(0, 2) + A(2, 0));
    T a12 = T(0.5) * (A(1, 2) + A(2, 1));
    while (sweeps < kJacobiMaxSweeps) {
      ++sweeps;
      // Pair (p,q) with r the remaining index; arp, arq are a_rp and a_rq.
      const bool s01 = detail::jacobi_rotate(a00, a11, a01, a02, a12, v + 0, v + 3, 3);
      const bool s02 = detail::jacobi_rotate(a00, a22, a02, a01, a12, v + 0, v + 6, 3);
      const bool s12 = detail::jacobi_rotate(a11, a22, a12, a01, a02, v + 3, v + 6, 3);
      if (s01 && s02 && s12) break;
    }
    T l[3] = {a00, a11, a22};
    // Sorting network (0,1), (1,2), (0,1). Each swap of two columns negates one of them so that
    // det Q stays +1.
    const int pairs[3][2] = {{0, 1}, {1, 2}, {0, 1}};
    for (const auto& pr : pairs) {
      const int p = pr[0], q = pr[1];
      if (l[p] < l[q]) {
        detail::cswap(l[p], l[q]);
        for (int i = 0; i < 3; ++i) {
          const T x = v[p * 3 + i];
          v[p * 3 + i] = v[q * 3 + i];
          v[q * 3 + i] = -x;
        }
      }
    }
    for (int i = 0; i < 3; ++i) lambda(i) = l[i];
  }
  for (int k = 0; k < D; ++k)
    for (int i = 0; i < D; ++i) Q(i, k) = v[k * D + i];
  return sweeps;
}

}  // namespace geosph::math
