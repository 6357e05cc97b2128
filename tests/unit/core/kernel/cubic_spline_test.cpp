#include "geosph/core/kernel/cubic_spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace geosph;

namespace {

// Midpoint-rule integral of W over a square/cube grid with n cells per radius. The kernel is C^2
// and the rule is second order, so the error is O((h/n)^2): n = 200 gives ~1e-5.
template <int D>
double integrate(const CubicSpline<D>& w, int n) {
  const double R = w.radius(), step = R / n;
  double sum = 0;
  if constexpr (D == 2) {
    for (int i = -n; i < n; ++i)
      for (int j = -n; j < n; ++j)
        sum += w.value(std::hypot((i + 0.5) * step, (j + 0.5) * step));
    return sum * step * step;
  } else {
    for (int i = -n; i < n; ++i)
      for (int j = -n; j < n; ++j)
        for (int k = -n; k < n; ++k) {
          const double x = (i + 0.5) * step, y = (j + 0.5) * step, z = (k + 0.5) * step;
          sum += w.value(std::sqrt(x * x + y * y + z * z));
        }
    return sum * step * step * step;
  }
}

}  // namespace

TEST(CubicSpline, IntegratesToOne2D) {
  const auto w = CubicSpline<2>::from_spacing(0.01);
  EXPECT_NEAR(integrate(w, 400), 1.0, 2e-5);  // midpoint rule error, see integrate()
}

TEST(CubicSpline, IntegratesToOne3D) {
  const auto w = CubicSpline<3>::from_spacing(0.02);
  EXPECT_NEAR(integrate(w, 80), 1.0, 2e-4);  // coarser 3D grid: O((1/80)^2) ~ 1.6e-4
}

TEST(CubicSpline, CompactSupportAndContinuity) {
  const auto w = CubicSpline<3>(1.0);
  EXPECT_DOUBLE_EQ(w.radius(), 1.0);
  EXPECT_EQ(w.value(1.0), 0.0);
  EXPECT_EQ(w.value(1.5), 0.0);
  EXPECT_EQ(w.derivative(1.0), 0.0);
  // Value and first derivative continuous at q = 1 (r = h = 0.5): both pieces agree.
  EXPECT_NEAR(w.value(0.5 - 1e-12), w.value(0.5 + 1e-12), 1e-9);
  EXPECT_NEAR(w.derivative(0.5 - 1e-12), w.derivative(0.5 + 1e-12), 1e-9);
  EXPECT_EQ(w.gradient(Vec3::Zero()), Vec3::Zero());
}

TEST(CubicSpline, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.7, 0.7);
  const auto w3 = CubicSpline<3>(1.0);
  const auto w2 = CubicSpline<2>(1.0);
  const double e = 1e-6;
  for (int t = 0; t < 500; ++t) {
    Vec3 r(u(rng), u(rng), u(rng));
    const Vec3 g = w3.gradient(r);
    for (int c = 0; c < 3; ++c) {
      Vec3 rp = r, rm = r;
      rp[c] += e;
      rm[c] -= e;
      const double fd = (w3.value(rp.norm()) - w3.value(rm.norm())) / (2 * e);
      // Central differences: O(e^2 W''') ~ 1e-11; the kink of W'' at q = 1 and 2 costs O(e) there.
      EXPECT_NEAR(g[c], fd, 1e-6) << "r = " << r.transpose();
    }
    Vec2 r2(u(rng), u(rng));
    const Vec2 g2 = w2.gradient(r2);
    for (int c = 0; c < 2; ++c) {
      Vec2 rp = r2, rm = r2;
      rp[c] += e;
      rm[c] -= e;
      EXPECT_NEAR(g2[c], (w2.value(rp.norm()) - w2.value(rm.norm())) / (2 * e), 1e-6);
    }
  }
}

TEST(CubicSpline, GradientIsAntisymmetricAndRadial) {
  const auto w = CubicSpline<3>(0.3);
  const Vec3 r(0.05, -0.1, 0.07);
  EXPECT_EQ(w.gradient(r), (-w.gradient(Vec3(-r))).eval());
  EXPECT_NEAR(w.gradient(r).normalized().dot(r.normalized()), -1.0, 1e-14);  // points inward
}

TEST(CubicSpline, LatticeNeighbourCountsAtDefaultRadius) {
  // h_inf = 1.99 d: the 26 (3D) / 8 (2D) nearest lattice points lie inside, the shell at 2d not.
  const double d = 1.0;
  const auto w3 = CubicSpline<3>::from_spacing(d);
  int n3 = 0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k)
        if ((i || j || k) && w3.value(std::sqrt(double(i * i + j * j + k * k))) > 0) ++n3;
  EXPECT_EQ(n3, 26);
  const auto w2 = CubicSpline<2>::from_spacing(d);
  int n2 = 0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      if ((i || j) && w2.value(std::hypot(double(i), double(j))) > 0) ++n2;
  EXPECT_EQ(n2, 8);
}
