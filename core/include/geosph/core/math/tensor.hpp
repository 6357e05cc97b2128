#pragma once
// Small tensor helpers for D x D matrices (D = 2 or 3), host and device.
//
// dev() removes trace/D. Plane-strain and axisymmetric solid codes usually keep full 3x3 stress
// and strain tensors (the out-of-plane component is not zero) and call dev<3>; dev<2> is the
// purely two-dimensional deviator, which is a different thing.
#include "geosph/core/math/scalar.hpp"

namespace geosph::math {

/// tr A.
template <int D, class T>
GEOSPH_HD inline T trace(const MatT<T, D>& A) {
  T s = A(0, 0);
  for (int i = 1; i < D; ++i) s += A(i, i);
  return s;
}

/// det A (closed form; e.g. J = det F).
template <int D, class T>
GEOSPH_HD inline T det(const MatT<T, D>& A) {
  static_assert(D == 2 || D == 3, "det: D must be 2 or 3");
  if constexpr (D == 2) {
    return A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
  } else {
    return A(0, 0) * (A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1)) -
           A(0, 1) * (A(1, 0) * A(2, 2) - A(1, 2) * A(2, 0)) +
           A(0, 2) * (A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0));
  }
}

/// Deviatoric part A - (tr A / D) I.
template <int D, class T>
GEOSPH_HD inline MatT<T, D> dev(const MatT<T, D>& A) {
  MatT<T, D> B = A;
  const T m = trace<D>(A) / T(D);
  for (int i = 0; i < D; ++i) B(i, i) -= m;
  return B;
}

/// A : B = sum_ij A_ij B_ij.
template <int D, class T>
GEOSPH_HD inline T double_contract(const MatT<T, D>& A, const MatT<T, D>& B) {
  T s = T(0);
  for (int j = 0; j < D; ++j)
    for (int i = 0; i < D; ++i) s += A(i, j) * B(i, j);
  return s;
}

/// (A + A^T) / 2; the result is exactly symmetric.
template <int D, class T>
GEOSPH_HD inline MatT<T, D> symmetrize(const MatT<T, D>& A) {
  MatT<T, D> S;
  for (int i = 0; i < D; ++i) {
    S(i, i) = A(i, i);
    for (int j = i + 1; j < D; ++j) {
      const T v = T(0.5) * (A(i, j) + A(j, i));
      S(i, j) = v;
      S(j, i) = v;
    }
  }
  return S;
}

}  // namespace geosph::math
