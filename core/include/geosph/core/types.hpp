#pragma once
// Basic types shared by every module: the real type, indices, small fixed-size vectors and
// matrices, and the GEOSPH_HD marker for functions that run on host and device.
#include <cstdint>

#include <Eigen/Core>

#if defined(__CUDACC__)
#define GEOSPH_HD __host__ __device__
#else
#define GEOSPH_HD
#endif

namespace geosph {

#if defined(GEOSPH_REAL_FLOAT)
using Real = float;
#else
using Real = double;
#endif

/// Particle and list index. 32 bits: a GPU holds at most a few 1e8 particles; global ids for
/// distributed runs are kept in a separate field when that comes.
using Index = std::int32_t;

template <int D>
using Vec = Eigen::Matrix<Real, D, 1>;
template <int D>
using Mat = Eigen::Matrix<Real, D, D>;

using Vec2 = Vec<2>;
using Vec3 = Vec<3>;
using Mat2 = Mat<2>;
using Mat3 = Mat<3>;

}  // namespace geosph
