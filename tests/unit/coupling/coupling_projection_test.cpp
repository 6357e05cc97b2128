// The two projections of the PPE (docs/fluid.md, "Consolidation at large b" and "Exact
// projection") on the consolidation benchmark's column: Selborne clay (k = 1e-8 m/s, b = 4.9e5 at
// d = 0.5 m, dt = 1e-3 s), weightless, the bottom wet row raised to dp over 1 s. Physically the
// pressure reaches 2 sqrt(c_v t) = 0.03 m into the column in 5 s (c_v = 4.4e-5 m^2/s): less than a
// tenth of a spacing, so on this lattice p should stay near 0 beyond the kernel's reach (2h ~ 1 m)
// of the zone's row. The approximate projection spreads it by a numerical hyper-diffusion that does not
// depend on k (front at 5.0 m after 5 s here; bench/results/consolidation-host.csv); the exact one
// must not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geosph_test/soil_column.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

struct Spread {
  double front = 0;     // the lowest height above the zone where p < 0.1 dp (the bench's front)
  double max_far = 0;   // max |p| / dp over the rows 3 m above the zone and higher
  double p_1m = 0;      // p / dp two rows (1 m) above the zone
  int outer_iterations = 0;
};

Spread run(fluid::Projection proj, double t_end) {
  Spec s;
  s.d = 0.5;
  s.H = 10;
  s.E = 2e7;
  s.nu = 0.4;
  s.rho_s = 2000;
  s.n0 = 0.5;
  s.gravity = false;
  const double dp = 1e4;
  auto wp = water_params<2>(s, 1e-8);
  wp.zones.push_back(bottom_row_zone(s, dp, 1.0));
  wp.projection = proj;
  auto col = make_loaded_column<exec::Serial>(s, 0.0, wp);
  const Real dt = Real(1e-3);  // the Selborne case's step (stable bound 1.09e-3 s at cfl 0.45)
  Spread r;
  while (col.cs->time() + 0.5 * double(dt) < t_end) {
    col.cs->step(dt);
    r.outer_iterations = std::max(r.outer_iterations, col.seep->last_ppe().outer_iterations);
  }
  auto h = col.solid->host_copy();
  auto p = h.get<Real>(fluid::field::pressure);
  auto X = h.get<Vec<2>>(geosph::field::ref_position);
  auto wet = h.get<Index>(fluid::field::wet);
  r.front = s.H;
  for (Index i = 0; i < h.size(); ++i) {
    if (!wet[i]) continue;
    const double z = double(X[i][1]) - s.d / 2;  // height above the zone row
    if (std::abs(z - 1.0) < 0.25 * s.d) r.p_1m = double(p[i]) / dp;
    if (z > 0.25 * s.d && double(p[i]) < 0.1 * dp) r.front = std::min(r.front, z);
    if (z > 3.0 - 0.25 * s.d) r.max_far = std::max(r.max_far, std::abs(double(p[i])) / dp);
  }
  std::printf("[ measured ] %s projection, t = %.1f s: front %.2f m, p(1 m) %.3f dp, max |p| beyond 3 m %.3f dp, "
              "largest outer FCG count %d\n",
              proj == fluid::Projection::exact ? "exact" : "approximate", t_end, r.front, r.p_1m, r.max_far,
              r.outer_iterations);
  return r;
}

// Marks. Exact: the front at 2.0 m (the zone's row plus the kernel's reach, 2h ~ 2 d, and one row
// of 0.5 m: the lattice cannot hold the 0.03-m physical front) and |p| <= 0.19 dp beyond 3 m (the
// wiggles of the rows near the drained top, where D, the sum-form adjoint of G, sees the truncated
// support); the marks 2.5 m and 0.25 dp leave a row and that. Approximate: its front is at 5.0 m
// and p(1 m) 0.88 dp after 5 s, the contrast that makes the test able to fail: were the exact path
// to fall back to the compact Laplacian, its front would be the approximate's.
TEST(CouplingProjection, ExactProjectionKeepsARechargeLocalAtLargeB) {
  const Spread a = run(fluid::Projection::approximate, 5.0);
  const Spread e = run(fluid::Projection::exact, 5.0);
  EXPECT_GT(a.front, 4.0);  // the known defect (bench/consolidation), for contrast
  EXPECT_LT(e.front, 2.5);
  EXPECT_LT(e.max_far, 0.25);
  EXPECT_LT(e.p_1m, 0.6 * a.p_1m);
  EXPECT_GT(e.outer_iterations, 0);  // the exact path ran its own iterations
}

}  // namespace
