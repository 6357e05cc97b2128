#pragma once
// Test support for the small-tensor math tests: random symmetric matrices with prescribed
// spectra built in long double (x86 80-bit: eps 1.1e-19, ~2000x below double's), norms and
// error measures evaluated in long double, and the scalar/dimension configurations the typed
// tests run over.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "geosph/core/math/math.hpp"

namespace math_test {

using LD = long double;
template <int D>
using MatL = Eigen::Matrix<LD, D, D>;
template <int D>
using VecL = Eigen::Matrix<LD, D, 1>;
using geosph::math::MatT;
using geosph::math::VecT;

/// Typed-test configuration: scalar T and dimension D.
template <class T_, int D_>
struct Cfg {
  using T = T_;
  static constexpr int D = D_;
};
using Configs = ::testing::Types<Cfg<double, 2>, Cfg<double, 3>, Cfg<float, 2>, Cfg<float, 3>>;
struct CfgNames {
  template <class C>
  static std::string GetName(int) {
    const char* t = sizeof(typename C::T) == 8 ? "double" : "float";
    return std::string(t) + std::to_string(C::D) + "d";
  }
};

template <class T>
constexpr LD eps() {
  return LD(geosph::math::epsilon<T>());
}

/// Uniformly distributed random rotation (det +1), long double.
template <int D>
MatL<D> random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  MatL<D> R;
  if constexpr (D == 2) {
    const LD th = std::atan2(LD(n01(rng)), LD(n01(rng)));
    R << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  } else {
    // Unit quaternion with normally distributed components: uniform on SO(3).
    LD w = n01(rng), x = n01(rng), y = n01(rng), z = n01(rng);
    const LD n = std::sqrt(w * w + x * x + y * y + z * z);
    w /= n, x /= n, y /= n, z /= n;
    R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  }
  return R;
}

/// Q diag(l) Q^T in long double, exactly symmetric.
template <int D>
MatL<D> compose(const VecL<D>& l, const MatL<D>& Q) {
  MatL<D> A = Q * l.asDiagonal() * Q.transpose();
  return (A + A.transpose()) / 2;
}

template <class T, int D>
MatT<T, D> to_t(const MatL<D>& A) {
  return A.template cast<T>();
}
template <int D, class T>
MatL<D> to_ld(const MatT<T, D>& A) {
  return A.template cast<LD>();
}
template <int D, class T>
VecL<D> to_ld(const VecT<T, D>& v) {
  return v.template cast<LD>();
}

template <int D>
LD fro(const MatL<D>& A) {
  return A.norm();
}
/// max_i |l_i|: the 2-norm of a symmetric matrix with spectrum l.
template <int D>
LD max_abs(const VecL<D>& l) {
  return l.cwiseAbs().maxCoeff();
}

/// Sorted copy, descending.
template <int D>
VecL<D> sorted_desc(VecL<D> l) {
  std::sort(l.data(), l.data() + D, [](LD a, LD b) { return a > b; });
  return l;
}

/// Running maximum of an error ratio, printed at the end of a test so that the accuracy seen is
/// on record (docs/math.md quotes these lines).
struct MaxRatio {
  const char* what;
  LD worst = 0;
  void add(LD r) { worst = std::max(worst, r); }
  ~MaxRatio() { std::printf("[ accuracy ] %-58s max %.3Lg\n", what, worst); }
};

/// Spectrum families used by the eigen tests. Each returns D prescribed eigenvalues.
enum class Spectrum {
  distinct,       // uniform in [-1, 1] times a random scale 10^[-3, 3]
  pair_repeated,  // l0 == l1 exactly
  all_repeated,   // l0 == l1 == l2 (rotated c I: not exactly c I after rounding)
  near_repeated,  // l1 = l0 (1 + 1e-10)
  wide,           // magnitudes 10^[-8, 8], positive
  negative,       // all negative
  with_zero       // one exact zero eigenvalue
};
constexpr Spectrum kAllSpectra[] = {Spectrum::distinct,      Spectrum::pair_repeated,
                                    Spectrum::all_repeated,  Spectrum::near_repeated,
                                    Spectrum::wide,          Spectrum::negative,
                                    Spectrum::with_zero};
inline const char* name(Spectrum s) {
  switch (s) {
    case Spectrum::distinct: return "distinct";
    case Spectrum::pair_repeated: return "pair_repeated";
    case Spectrum::all_repeated: return "all_repeated";
    case Spectrum::near_repeated: return "near_repeated";
    case Spectrum::wide: return "wide";
    case Spectrum::negative: return "negative";
    case Spectrum::with_zero: return "with_zero";
  }
  return "?";
}

template <int D>
VecL<D> random_spectrum(Spectrum s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const LD scale = std::pow(LD(10), LD(3 * u(rng)));
  VecL<D> l;
  for (int i = 0; i < D; ++i) l(i) = scale * LD(u(rng));
  switch (s) {
    case Spectrum::distinct: break;
    case Spectrum::pair_repeated: l(1) = l(0); break;
    case Spectrum::all_repeated: l.setConstant(l(0)); break;
    case Spectrum::near_repeated: l(1) = l(0) * (1 + LD(1e-10)); break;
    case Spectrum::wide:
      for (int i = 0; i < D; ++i) l(i) = std::pow(LD(10), LD(8 * u(rng)));
      l(0) = LD(1e8), l(1) = LD(1e-8);  // always the full spread
      break;
    case Spectrum::negative:
      for (int i = 0; i < D; ++i) l(i) = -std::fabs(l(i)) - scale * LD(1e-3);
      break;
    case Spectrum::with_zero: l(D - 1) = 0; break;
  }
  std::shuffle(l.data(), l.data() + D, rng);
  return l;
}

/// Positive spectrum 10^[-decades, decades], with the same repeated / near-repeated variants
/// as random_spectrum (family chosen by c % 4: distinct, pair, all equal, near pair).
template <int D>
VecL<D> positive_spectrum(int c, LD decades, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecL<D> l;
  for (int i = 0; i < D; ++i) l(i) = std::pow(LD(10), decades * LD(u(rng)));
  switch (c % 4) {
    case 1: l(1) = l(0); break;
    case 2: l.setConstant(l(0)); break;
    case 3: l(1) = l(0) * (1 + LD(1e-10)); break;
    default: break;
  }
  std::shuffle(l.data(), l.data() + D, rng);
  return l;
}

/// Q diag(f(l)) Q^T in long double.
template <int D, class F>
MatL<D> compose_f(const VecL<D>& l, const MatL<D>& Q, F f) {
  VecL<D> fl;
  for (int i = 0; i < D; ++i) fl(i) = f(l(i));
  return compose<D>(fl, Q);
}

}  // namespace math_test
