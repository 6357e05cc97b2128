// Pointwise u–w–p functions (fluid/uwp.hpp) against hand-derived values and limits.
#include <gtest/gtest.h>

#include <cmath>

#include "geosph/linalg/laplacian.hpp"
#include "geosph/fluid/operators.hpp"
#include "geosph/fluid/uwp.hpp"

using namespace geosph;
using namespace geosph::fluid;

namespace {

constexpr Real n = Real(0.3), rs = 2650, rw = 1000, g = Real(9.81), dt = Real(1e-4);

// a = dt n^2 rho_w g / ((1-n) rho_s k), b = dt n g / k, C = dt ((1-n+b)/rho_s + (n+a)/rho_w),
// evaluated by hand for k = 1e-4: a = 1e-4 * 0.09 * 1000 * 9.81 / (0.7 * 2650 * 1e-4) = 0.475957...,
// b = 1e-4 * 0.3 * 9.81 / 1e-4 = 2.943.
TEST(FluidUwp, DragCoefficientsByHand) {
  const DragCoefficients c = drag_coefficients(n, rs, rw, Real(1e-4), g, dt);
  EXPECT_NEAR(c.a, 0.09 * 1000 * 9.81 / (0.7 * 2650), 1e-12);
  EXPECT_NEAR(c.b, 2.943, 1e-12);
  const double C = 1e-4 * ((0.7 + 2.943) / 2650 + (0.3 + c.a) / 1000);
  EXPECT_NEAR(c.C, C, 1e-16);
  EXPECT_NEAR(c.K, C / (1 + c.a + c.b), 1e-16);
  EXPECT_NEAR(c.ws + c.ww, (1 + c.a + c.b) / (1 + c.a + c.b), 1e-12);  // (1-n+b+n+a)/(1+a+b) = 1
}

// The corrector solves the implicit 2x2 system exactly:
//   (v - v*)/dt = -grad p / rho_s + (a/dt)(v_w - v),   (v_w - v_w*)/dt = -grad p / rho_w - (b/dt)(v_w - v).
TEST(FluidUwp, CorrectorSolvesTheImplicitDragSystem) {
  for (Real k : {Real(1e-1), Real(1e-4), Real(1e-9)}) {
    const DragCoefficients c = drag_coefficients(n, rs, rw, k, g, dt);
    const Vec2 vs(0.1, -0.2), vws(-0.3, 0.05), gp(1e3, -2e4);
    const Corrected<2> u = correct<2>(c, n, rs, rw, vs, vws, gp, dt);
    const Vec2 r1 = u.v - vs + dt * gp / rs - c.a * (u.vw - u.v);
    const Vec2 r2 = u.vw - vws + dt * gp / rw + c.b * (u.vw - u.v);
    EXPECT_LT(r1.norm(), 1e-12 * (1 + c.a) ) << "k = " << k;
    EXPECT_LT(r2.norm(), 1e-12 * (1 + c.b)) << "k = " << k;
  }
}

// Small a, b (permeable soil, k large): the implicit corrector tends to the explicit-drag one
// with the drag of the predicted relative velocity; the difference is second order in (a, b).
TEST(FluidUwp, CorrectorTendsToExplicitDragForSmallB) {
  const Vec2 vs(0.1, -0.2), vws(-0.3, 0.05), gp(1e3, -2e4);
  double prev = 0;
  for (Real k : {Real(1e0), Real(1e1), Real(1e2)}) {
    const DragCoefficients c = drag_coefficients(n, rs, rw, k, g, dt);
    const Corrected<2> im = correct<2>(c, n, rs, rw, vs, vws, gp, dt);
    const Vec2 v0 = vs - dt * gp / rs, w0 = vws - dt * gp / rw;  // drag-free
    const Vec2 ve = v0 + c.a * (w0 - v0), we = w0 - c.b * (w0 - v0);
    const double err = (im.v - ve).norm() + (im.vw - we).norm();
    const double ab = double(c.a + c.b);
    EXPECT_LT(err, 2 * ab * ab * (w0 - v0).norm()) << "k = " << k;
    if (prev > 0) { EXPECT_LT(err, prev / 50); }  // k x 10: (a + b)^2 / 100
    prev = err;
  }
}

// k -> 0: the phases move together, v = v_w; k = 0 exactly gives the same common velocity
// without NaN, and the mixture momentum balance.
TEST(FluidUwp, ImpermeableLimitMovesPhasesTogether) {
  const Vec2 vs(0.1, -0.2), vws(-0.3, 0.05), gp(1e3, -2e4);
  const DragCoefficients c9 = drag_coefficients(n, rs, rw, Real(1e-12), g, dt);
  const Corrected<2> u9 = correct<2>(c9, n, rs, rw, vs, vws, gp, dt);
  EXPECT_LT((u9.v - u9.vw).norm(), 1e-6 * u9.v.norm());
  const DragCoefficients c0 = drag_coefficients(n, rs, rw, 0, g, dt);
  const Corrected<2> u0 = correct<2>(c0, n, rs, rw, vs, vws, gp, dt);
  EXPECT_TRUE(u0.v.allFinite());
  EXPECT_LT((u0.v - u0.vw).norm(), 1e-14);
  EXPECT_LT((u0.v - u9.v).norm(), 1e-6 * u9.v.norm());
  // Common velocity: mixture momentum (1-n) rho_s v* + n rho_w v_w* - dt grad p over rho.
  const Real rho = (1 - n) * rs + n * rw;
  const Vec2 vm = ((1 - n) * rs * vs + n * rw * vws - dt * gp) / rho;
  EXPECT_LT((u0.v - vm).norm(), 1e-12);
  EXPECT_TRUE(std::isfinite(c0.K) && c0.K > 0);
}

// The drag is internal: the mixture momentum changes by -dt grad p for every k.
TEST(FluidUwp, CorrectorKeepsMixtureMomentumBalance) {
  const Vec2 vs(0.1, -0.2), vws(-0.3, 0.05), gp(1e3, -2e4);
  for (Real k : {Real(0), Real(1e-9), Real(1e-4), Real(1e-1)}) {
    const DragCoefficients c = drag_coefficients(n, rs, rw, k, g, dt);
    const Corrected<2> u = correct<2>(c, n, rs, rw, vs, vws, gp, dt);
    const Vec2 dm = mixture_momentum_change<2>(n, rs, rw, u, vs, vws);
    EXPECT_LT((dm + dt * gp).norm(), 1e-12 * (dt * gp).norm() * 1e3) << "k = " << k;
  }
}

// The PPE closes continuity: (1-n) v + n v_w after the corrector equals q* - K grad p.
TEST(FluidUwp, MixtureFluxAfterCorrectorIsQStarMinusKGradP) {
  const Vec3 vs(0.1, -0.2, 0.3), vws(-0.3, 0.05, 0.0), gp(1e3, -2e4, 5e2);
  for (Real k : {Real(0), Real(1e-7), Real(1e-3)}) {
    const DragCoefficients c = drag_coefficients(n, rs, rw, k, g, dt);
    const Corrected<3> u = correct<3>(c, n, rs, rw, vs, vws, gp, dt);
    const Vec3 flux = (1 - n) * u.v + n * u.vw;
    const Vec3 expect = mixture_flux<3>(c, vs, vws) - c.K * gp;
    EXPECT_LT((flux - expect).norm(), 1e-12 * (1 + expect.norm())) << "k = " << k;
  }
}

// Relative velocity under the drag alone: implicit factor 1/(1+a+b) (always < 1), explicit
// 1 - a - b (diverges once a + b > 2). 100 steps for k = 1e-1 ... 1e-9 at dt = 1e-4.
TEST(FluidUwp, DragAloneImplicitDecaysExplicitDivergesBeyondTwo) {
  for (int e = 1; e <= 9; ++e) {
    const Real k = Real(std::pow(10.0, -e));
    const DragCoefficients c = drag_coefficients(n, rs, rw, k, g, dt);
    Vec2 v = Vec2::Zero(), vw(1, 0), ve = Vec2::Zero(), vwe(1, 0);
    for (int s = 0; s < 100; ++s) {
      const Corrected<2> u = correct<2>(c, n, rs, rw, v, vw, Vec2::Zero(), dt);
      v = u.v;
      vw = u.vw;
      const Corrected<2> x = correct_explicit_drag<2>(c, rs, rw, ve, vwe, ve, vwe, Vec2::Zero(), dt);
      ve = x.v;
      vwe = x.vw;
    }
    EXPECT_LE((vw - v).norm(), 1.0) << "k = " << k;
    if (c.a + c.b > 2.1) { EXPECT_FALSE((vwe - ve).norm() <= 1e3) << "k = " << k; }  // huge, inf or NaN
    if (c.a + c.b < 1) { EXPECT_LE((vwe - ve).norm(), 1.0) << "k = " << k; }
    // momentum of the mixture is kept by both
    const Vec2 m0 = n * rw * Vec2(1, 0);
    EXPECT_LT(((1 - n) * rs * v + n * rw * vw - m0).norm(), 1e-9 * m0.norm()) << "k = " << k;
  }
}

// Porosity: the exact integral (1-n) J = 1-n0 against many small steps of the rate form.
TEST(FluidUwp, PorosityFromJMatchesRateForm) {
  const Real n0 = Real(0.4), rate = Real(-0.5);  // div v [1/s]: compaction
  Real nr = n0, J = 1;
  for (int s = 0; s < 10000; ++s) {
    nr = porosity_rate_step(nr, rate, Real(1e-5));
    J *= std::exp(rate * Real(1e-5));
  }
  EXPECT_NEAR(porosity_from_J(n0, J), nr, 1e-5);
  EXPECT_NEAR(porosity_from_J(n0, Real(0.9)), 1 - 0.6 / 0.9, 1e-12);
  EXPECT_EQ(porosity_from_J(n0, Real(-1)), n0);  // collapsed particle keeps n0
}

TEST(FluidUwp, TimeTableStepwiseAndLinear) {
  TimeTable t;
  t.count = 4;
  const Real times[4] = {0, 10, 20, 30}, vals[4] = {30e3, 42.5e3, 53.5e3, 70e3};
  for (int k = 0; k < 4; ++k) {
    t.times[k] = times[k];
    t.values[k] = vals[k];
  }
  EXPECT_EQ(t.at(-1), 30e3);
  EXPECT_EQ(t.at(5), 30e3);
  EXPECT_EQ(t.at(10), 42.5e3);
  EXPECT_EQ(t.at(25), 53.5e3);
  EXPECT_EQ(t.at(100), 70e3);
  t.linear = true;
  EXPECT_NEAR(t.at(15), 48e3, 1e-9);
}

TEST(FluidUwp, WallConditions) {
  Vec3 u(1, 2, 3);
  hold_components<3>(u, 2);
  EXPECT_EQ(u, Vec3(1, 0, 3));
  const Vec2 nrm = Vec2(1, 1).normalized();
  EXPECT_NEAR(remove_normal<2>(Vec2(3, 1), nrm).dot(nrm), 0, 1e-15);
  PressureZone<2> z;
  z.lo = Vec2(0, 0);
  z.hi = Vec2(1, 2);
  EXPECT_TRUE(z.contains(Vec2(0.5, 2)));
  EXPECT_FALSE(z.contains(Vec2(1.5, 1)));
}

// Surface tests on a square lattice at h_inf = 1.99 d: interior particle, flat surface row, a
// particle at a wall whose held component explains the missing side, and a corner.
TEST(FluidUwp, FreeSurfaceDetection) {
  const Real d = Real(0.1);
  const CubicSpline<2> w = CubicSpline<2>::from_spacing(d);
  auto shift = [&](bool top, bool left) {
    Vec2 c = Vec2::Zero();
    Real sw = d * d * w.value(0);
    Real divr = 0;
    Index count = 0;
    for (int a = -2; a <= 2; ++a)
      for (int b = -2; b <= 2; ++b) {
        if ((a == 0 && b == 0) || (top && b > 0) || (left && a < 0)) continue;
        const Vec2 r(a * d, b * d);
        if (r.norm() >= w.radius()) continue;
        c += d * d * w.value(r.norm()) * r;
        sw += d * d * w.value(r.norm());
        divr += position_divergence_term<2>(Vec2::Zero(), r, d * d, w);
        ++count;
      }
    struct { Vec2 c; Index count; Real divr; } out{c / sw, count, divr};
    return out;
  };
  const auto in = shift(false, false), top = shift(true, false), wall = shift(false, true), corner = shift(true, true);
  EXPECT_EQ(in.count, 8);
  EXPECT_EQ(top.count, 5);
  EXPECT_FALSE(surface_by_count(in.count, 8, Real(0.75)));
  EXPECT_TRUE(surface_by_count(top.count, 8, Real(0.75)));
  EXPECT_LT(in.c.norm(), 1e-15);
  EXPECT_FALSE(surface_by_shift<2>(in.c, 0, Real(0.1) * d));
  EXPECT_TRUE(surface_by_shift<2>(top.c, 1, Real(0.1) * d));      // x held: still surface
  EXPECT_FALSE(surface_by_shift<2>(wall.c, 1, Real(0.1) * d));    // only the wall is missing
  EXPECT_TRUE(surface_by_shift<2>(corner.c, 1, Real(0.1) * d));
  EXPECT_GT(in.divr, top.divr);  // divergence of position drops at the surface
}

// The pair divergence with the lattice normalisation is the divergence of a linear field on a
// full lattice, and agrees pair by pair with the Morris Laplacian flux of p when K grad p = q.
TEST(FluidUwp, PairDivergenceOfLinearFieldOnLattice) {
  const Real d = Real(0.05);
  const CubicSpline<2> w = CubicSpline<2>::from_spacing(d);
  const Real eta2 = Real(0.01) * w.h * w.h;
  const Real norm = 1 / linalg::lattice_second_moment<2>(w, d, Real(0.1));  // eta = 0.1 h
  Mat2 A;
  A << 2, 0.5, -1, 3;  // q = A x + q0, div q = 5
  const Vec2 q0(1, -2), xi(0.3, 0.7);
  Real s = 0, lap = 0;
  const Real K = Real(2e-7);
  const Vec2 G(3e4, -1e4);  // p = G . x, q = K G
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b) {
      if (a == 0 && b == 0) continue;
      const Vec2 xj = xi + Vec2(a * d, b * d);
      s += pair_divergence_term<2>(xi, xj, A * xi + q0, A * xj + q0, d * d, w, eta2);
      lap += d * d * morris_weight<2>(w, (xj - xi).squaredNorm(), eta2) * 2 * K * (G.dot(xj) - G.dot(xi));
      // consistency of one truncated (wall) half: the q = K G part alone
      const Real pair_lap = d * d * morris_weight<2>(w, (xj - xi).squaredNorm(), eta2) * 2 * K * (G.dot(xj) - G.dot(xi));
      EXPECT_NEAR(pair_divergence_term<2>(xi, xj, K * G, K * G, d * d, w, eta2), pair_lap, 1e-12 * std::abs(pair_lap) + 1e-30);
    }
  EXPECT_NEAR(norm * s, 5.0, 1e-9);
  EXPECT_NEAR(norm * lap, 0.0, 1e-12 * K * G.norm() / d);
}


// The wet rows' kernel correction (fluid/operators.hpp, wet_correction): a particle of a full
// lattice and one at a 2D corner keep L = M^-1 (the corrected gradient of a linear p is exact,
// 1e-9 of |grad p|), and so does a 3D cube corner (|L|_F = 2.97 sqrt(3), the largest of a
// lattice, under the bound 4 sqrt(D) with a third to spare), while a particle of a breaking mass
// with three wet neighbours near the kernel's edge on one side (M well conditioned,
// |L|_F = 21 sqrt(2)) falls back to L = I: its corrected gradient
// would be several times every pair term (the 2.9 km/s ejection in the drained Selborne failure).
TEST(FluidUwp, WetCorrectionIsBoundedAtAFewNeighbours) {
  const Real d = Real(0.5);
  const CubicSpline<2> w = CubicSpline<2>::from_spacing(d);
  auto row_for = [&](const std::vector<Vec2>& xs, std::vector<Index>& nb, std::vector<Real>& V, std::vector<Index>& wet) {
    nb.clear();
    for (Index j = 1; j < Index(xs.size()); ++j)
      if ((xs[std::size_t(j)] - xs[0]).norm() < w.radius()) nb.push_back(j);
    V.assign(xs.size(), d * d);
    wet.assign(xs.size(), 1);
  };
  const Vec2 G(3e4, -1e4);
  for (const int corner : {0, 1}) {
    std::vector<Vec2> xs{Vec2(0, 0)};
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        if ((a || b) && (!corner || (a >= 0 && b >= 0))) xs.push_back(Vec2(a * d, b * d));
    std::vector<Index> nb, wet;
    std::vector<Real> V;
    row_for(xs, nb, V, wet);
    std::vector<Real> p;
    for (const auto& x : xs) p.push_back(G.dot(x));
    const fluid::WetRow<2> r{nb.data(), 0, Index(nb.size()), exec::View<const Vec2>{xs.data(), Index(xs.size())},
                             exec::View<const Real>{V.data(), Index(V.size())}, exec::View<const Index>{wet.data(), Index(wet.size())}};
    const Mat2 L = fluid::wet_correction<2>(0, r, w);
    EXPECT_GT((L - Mat2::Identity()).norm(), 0.01) << "corner " << corner;  // corrected
    const Vec2 g = fluid::wet_scalar_gradient<2>(0, r, exec::View<const Real>{p.data(), Index(p.size())}, L, w);
    EXPECT_LT((g - G).norm(), 1e-9 * G.norm()) << "corner " << corner;
  }
  {  // the 3D cube corner
    const CubicSpline<3> w3 = CubicSpline<3>::from_spacing(d);
    std::vector<Vec3> xs{Vec3(0, 0, 0)};
    for (int a = 0; a <= 3; ++a)
      for (int b = 0; b <= 3; ++b)
        for (int c = 0; c <= 3; ++c)
          if ((a || b || c) && Vec3(a * d, b * d, c * d).norm() < w3.radius()) xs.push_back(Vec3(a * d, b * d, c * d));
    std::vector<Index> nb, wet(xs.size(), 1);
    std::vector<Real> V(xs.size(), d * d * d), p;
    for (Index j = 1; j < Index(xs.size()); ++j) nb.push_back(j);
    const Vec3 G3(3e4, -1e4, 2e4);
    for (const auto& x : xs) p.push_back(G3.dot(x));
    const fluid::WetRow<3> r{nb.data(), 0, Index(nb.size()), exec::View<const Vec3>{xs.data(), Index(xs.size())},
                             exec::View<const Real>{V.data(), Index(V.size())}, exec::View<const Index>{wet.data(), Index(wet.size())}};
    const Mat3 L = fluid::wet_correction<3>(0, r, w3);
    EXPECT_NEAR(L.norm() / std::sqrt(3.0), 2.97, 0.01);  // the corrected corner, not the identity
    const Vec3 g = fluid::wet_scalar_gradient<3>(0, r, exec::View<const Real>{p.data(), Index(p.size())}, L, w3);
    EXPECT_LT((g - G3).norm(), 1e-9 * G3.norm());
  }
  // Three wet neighbours near the kernel's edge (0.85 of its radius), all on one side: invertible
  // moments, but small ones.
  const Real rn = Real(0.85) * w.radius();
  std::vector<Vec2> xs{Vec2(0, 0)};
  for (const double deg : {10.0, 45.0, 80.0}) xs.push_back(rn * Vec2(Real(std::cos(deg * M_PI / 180)), Real(std::sin(deg * M_PI / 180))));
  std::vector<Index> nb, wet;
  std::vector<Real> V;
  row_for(xs, nb, V, wet);
  ASSERT_EQ(nb.size(), 3u);
  const fluid::WetRow<2> r{nb.data(), 0, 3, exec::View<const Vec2>{xs.data(), 4}, exec::View<const Real>{V.data(), 4},
                           exec::View<const Index>{wet.data(), 4}};
  Mat2 Lraw;
  ASSERT_TRUE(correction_from_moment<2>(moment_matrix<2>(0, fluid::as_row(r), w, fluid::WetNeighbour{r.wet}), Lraw));
  EXPECT_GT(Lraw.norm(), 4 * std::sqrt(2.0));  // the unbounded correction the fallback replaces
  std::printf("[ measured ] |L|_F / sqrt(2) of the three-neighbour row: %.1f\n", double(Lraw.norm()) / std::sqrt(2.0));
  EXPECT_EQ(fluid::wet_correction<2>(0, r, w), Mat2::Identity());
}
}  // namespace
