#pragma once
// Scalar helpers for the small-tensor math: float/double overloads of the C math functions that
// exist in both host and device code (no host-only std:: calls), machine epsilon, and the
// fixed-size Eigen aliases templated on the scalar (so float and double can be used side by side;
// geosph::Mat<D> / Vec<D> are MatT<Real, D> / VecT<Real, D>).
#include <cfloat>
#include <cmath>

#include "geosph/core/types.hpp"

namespace geosph::math {

template <class T, int D>
using MatT = Eigen::Matrix<T, D, D>;
template <class T, int D>
using VecT = Eigen::Matrix<T, D, 1>;

namespace detail {

GEOSPH_HD inline float m_sqrt(float x) { return ::sqrtf(x); }
GEOSPH_HD inline double m_sqrt(double x) { return ::sqrt(x); }
GEOSPH_HD inline float m_fabs(float x) { return ::fabsf(x); }
GEOSPH_HD inline double m_fabs(double x) { return ::fabs(x); }
GEOSPH_HD inline float m_log(float x) { return ::logf(x); }
GEOSPH_HD inline double m_log(double x) { return ::log(x); }
GEOSPH_HD inline float m_log1p(float x) { return ::log1pf(x); }
GEOSPH_HD inline double m_log1p(double x) { return ::log1p(x); }
GEOSPH_HD inline float m_exp(float x) { return ::expf(x); }
GEOSPH_HD inline double m_exp(double x) { return ::exp(x); }
GEOSPH_HD inline float m_sin(float x) { return ::sinf(x); }
GEOSPH_HD inline double m_sin(double x) { return ::sin(x); }
GEOSPH_HD inline float m_cos(float x) { return ::cosf(x); }
GEOSPH_HD inline double m_cos(double x) { return ::cos(x); }
GEOSPH_HD inline float m_tan(float x) { return ::tanf(x); }
GEOSPH_HD inline double m_tan(double x) { return ::tan(x); }
GEOSPH_HD inline float m_copysign(float x, float y) { return ::copysignf(x, y); }
GEOSPH_HD inline double m_copysign(double x, double y) { return ::copysign(x, y); }

template <class T>
struct Eps;
template <>
struct Eps<float> {
  static constexpr float value = FLT_EPSILON;
};
template <>
struct Eps<double> {
  static constexpr double value = DBL_EPSILON;
};

}  // namespace detail

/// Machine epsilon of T (float or double), usable in device code.
template <class T>
GEOSPH_HD constexpr T epsilon() {
  return detail::Eps<T>::value;
}

}  // namespace geosph::math
