#pragma once
// Functions of symmetric matrices through the eigen-decomposition (sym_eig.hpp), host and device:
//
//   sym_from_eig(lambda, Q) = Q diag(lambda) Q^T  (exactly symmetric result)
//   sym_apply(A, f)         = Q diag(f(lambda)) Q^T  with A = Q diag(lambda) Q^T
//   sym_log(A)   A symmetric positive definite (a non-positive eigenvalue gives -inf/NaN)
//   sym_log1p(E) = log(I + E), E symmetric with I + E positive definite: eigen-decomposes E
//                itself, so a small strain-like E (||E|| << 1) keeps its relative accuracy, which
//                sym_log(I + E) loses when I + E is rounded (absolute error ~eps instead of
//                ~eps ||E||)
//   sym_exp(S)   S symmetric
//   sym_sqrt(A)  A symmetric positive semi-definite; eigenvalues that rounding made slightly
//                negative are clamped to 0
//
// f is any callable T -> T usable where sym_apply is called (a functor with a GEOSPH_HD
// operator() for device code).
#include "geosph/core/math/sym_eig.hpp"

namespace geosph::math {

/// Q diag(lambda) Q^T; the upper triangle is computed and mirrored, so the result is exactly
/// symmetric.
template <int D, class T>
GEOSPH_HD inline MatT<T, D> sym_from_eig(const VecT<T, D>& lambda, const MatT<T, D>& Q) {
  MatT<T, D> M;
  for (int i = 0; i < D; ++i)
    for (int j = i; j < D; ++j) {
      T s = T(0);
      for (int k = 0; k < D; ++k) s += Q(i, k) * lambda(k) * Q(j, k);
      M(i, j) = s;
      M(j, i) = s;
    }
  return M;
}

/// Q diag(f(lambda_k)) Q^T for A = Q diag(lambda) Q^T.
template <int D, class T, class F>
GEOSPH_HD inline MatT<T, D> sym_apply(const MatT<T, D>& A, const F& f) {
  VecT<T, D> lambda;
  MatT<T, D> Q;
  sym_eig<D>(A, lambda, Q);
  for (int k = 0; k < D; ++k) lambda(k) = f(lambda(k));
  return sym_from_eig<D>(lambda, Q);
}

namespace detail {
struct LogFn {
  template <class T>
  GEOSPH_HD T operator()(T x) const {
    return m_log(x);
  }
};
struct Log1pFn {
  template <class T>
  GEOSPH_HD T operator()(T x) const {
    return m_log1p(x);
  }
};
struct ExpFn {
  template <class T>
  GEOSPH_HD T operator()(T x) const {
    return m_exp(x);
  }
};
struct SqrtFn {
  template <class T>
  GEOSPH_HD T operator()(T x) const {
    return m_sqrt(x > T(0) ? x : T(0));
  }
};
}  // namespace detail

/// Matrix logarithm of a symmetric positive definite A.
template <int D, class T>
GEOSPH_HD inline MatT<T, D> sym_log(const MatT<T, D>& A) {
  return sym_apply<D>(A, detail::LogFn{});
}

/// log(I + E) for symmetric E with I + E positive definite, accurate relative to ||E|| for small
/// E (e.g. the Hencky strain 1/2 log C from C - I = H + H^T + H^T H, H = F - I).
template <int D, class T>
GEOSPH_HD inline MatT<T, D> sym_log1p(const MatT<T, D>& E) {
  return sym_apply<D>(E, detail::Log1pFn{});
}

/// Matrix exponential of a symmetric S.
template <int D, class T>
GEOSPH_HD inline MatT<T, D> sym_exp(const MatT<T, D>& S) {
  return sym_apply<D>(S, detail::ExpFn{});
}

/// Symmetric positive semi-definite square root of a symmetric positive semi-definite A.
template <int D, class T>
GEOSPH_HD inline MatT<T, D> sym_sqrt(const MatT<T, D>& A) {
  return sym_apply<D>(A, detail::SqrtFn{});
}

}  // namespace geosph::math
