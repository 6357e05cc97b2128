// V7 (validation.md §A): Terzaghi 1D consolidation with the built-in u–w–p module. Column 1 m,
// E = 10 MPa, nu = 0.3, rho_s = 2650, n0 = 0.3, top load 10 kPa, drained top, impermeable base,
// no gravity (excess pore pressure). Compared with the series solution at T = 0.1, 0.2, 0.5.
// And the implicit-drag stability check: k from 1e-1 to 1e-9 m/s stays bounded, where the
// explicit drag of the same step diverges once a + b > 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph_test/soil_column.hpp"
#include "geosph_test/terzaghi.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

using terzaghi::v7_spec;

using Column = LoadedColumn;

template <class Space>
Column make_column(double d, double k, bool explicit_drag = false,
                   fluid::Projection proj = fluid::Projection::approximate) {
  const Spec s = v7_spec(d);
  auto wp = water_params<2>(s, k);
  wp.explicit_drag = explicit_drag;
  wp.projection = proj;
  return make_loaded_column<Space>(s, -1e4, wp);  // 10 kPa on the top row
}

double cv(const Spec& s, double k) {
  const double M = s.E * (1 - s.nu) / ((1 + s.nu) * (1 - 2 * s.nu));
  return k * M / (s.rho_w * s.g);
}

struct Profile {
  double l2 = 0;       // ||p - p_ref|| / ||p_ref|| over the wet particles
  double l2_p0 = 0;    // RMS(p - p_ref) / p0
  double U = 0;        // 1 - mean p / p0 over the wet rows below the surface row
  double U_ref = 0;    // the same mean of the series at the same points
  double T = 0;
};

Profile compare(Column& c, double k) {
  auto h = c.solid->host_copy();
  auto p = h.template get<Real>(fluid::field::pressure);
  auto X = h.template get<Vec<2>>(geosph::field::ref_position);
  auto wet = h.template get<Index>(fluid::field::wet);
  const double Hd = c.s.H - c.s.d / 2;  // drained at the surface row, impermeable at y = 0
  Profile r;
  r.T = cv(c.s, k) * c.cs->time() / (Hd * Hd);
  double e2 = 0, r2 = 0, sp = 0, sr = 0;
  int count = 0;
  for (Index i = 0; i < h.size(); ++i) {
    if (!wet[i]) continue;
    const double z = Hd - double(X[i][1]);
    const double ref = c.p0 * terzaghi::series(std::max(z, 0.0), Hd, r.T);
    e2 += (p[i] - ref) * (p[i] - ref);
    r2 += ref * ref;
    sp += p[i];
    sr += ref;
    ++count;
  }
  r.l2 = std::sqrt(e2 / r2);
  r.l2_p0 = std::sqrt(e2 / count) / c.p0;
  r.U = 1 - sp / (count * c.p0);
  r.U_ref = 1 - sr / (count * c.p0);
  return r;
}

Profile run_to(Column& c, double k, double T) {
  const double Hd = c.s.H - c.s.d / 2;
  const double t = T * Hd * Hd / cv(c.s, k);
  while (c.cs->time() + 0.5 * double(c.dt) < t) c.cs->step(c.dt);
  const Profile r = compare(c, k);
  std::printf("[ measured ] V7 k=%g d=%g T=%.3f (%lld steps): L2 %.4f (RMS %.4f p0), U %.4f (series at the same points %.4f)\n",
              k, c.s.d, r.T, (long long)c.cs->steps(), r.l2, r.l2_p0, r.U, r.U_ref);
  return r;
}

// L2 < 5% at T = 0.1 and 0.5 and U(0.2) = 0.504 +- 0.03 (validation.md). d = 0.02 m here (the
// table's d = 0.01 m is in docs/fluid.md; it costs 4x the CI time).
TEST(CouplingV7, TerzaghiConsolidationK1e3) {
  const double k = 1e-3;
  Column c = make_column<exec::Serial>(0.02, k);
  const Profile a = run_to(c, k, 0.1);
  EXPECT_LT(a.l2, 0.05);
  const Profile b = run_to(c, k, 0.2);
  EXPECT_NEAR(b.U, 0.504, 0.03);
  const Profile e = run_to(c, k, 0.5);
  EXPECT_LT(e.l2, 0.05);
}

}  // namespace

namespace {

// k = 1e-4: the same checks at T = 0.1 and 0.2 (T = 0.5 takes 5e4 steps; measured once and kept
// in docs/fluid.md).
TEST(CouplingV7, TerzaghiConsolidationK1e4) {
  const double k = 1e-4;
  Column c = make_column<exec::Serial>(0.02, k);
  const Profile a = run_to(c, k, 0.1);
  EXPECT_LT(a.l2, 0.05);
  const Profile b = run_to(c, k, 0.2);
  EXPECT_NEAR(b.U, 0.504, 0.03);
  if (std::getenv("GEOSPH_LONG_TESTS")) {
    const Profile e = run_to(c, k, 0.5);
    EXPECT_LT(e.l2, 0.05);
  }
}

// The exact projection (docs/fluid.md, "Exact projection") on the same column and marks: where
// b is of order 1 (2.1 here) the approximate one is accurate already, and the exact one must be
// too (its D is the sum-form adjoint of G, a different divergence next to the drained row).
TEST(CouplingV7, TerzaghiConsolidationK1e4ExactProjection) {
  const double k = 1e-4;
  Column c = make_column<exec::Serial>(0.02, k, false, fluid::Projection::exact);
  const Profile a = run_to(c, k, 0.1);
  EXPECT_LT(a.l2, 0.05);
  const Profile b = run_to(c, k, 0.2);
  EXPECT_NEAR(b.U, 0.504, 0.03);
}

struct Stability {
  bool finite = true;
  double p_max = 0;  // / p0
  double v_max = 0;  // max |v|, |v_w| [m/s]
};

Stability run_stability(double k, bool explicit_drag, int steps) {
  Stability r;
  Column c = make_column<exec::Serial>(0.02, k, explicit_drag);
  try {
    for (int n = 0; n < steps; ++n) c.cs->step(c.dt);
  } catch (const std::exception&) {
    r.finite = false;  // the PPE refuses a non-finite system
    return r;
  }
  auto h = c.solid->host_copy();
  auto p = h.template get<Real>(fluid::field::pressure);
  auto v = h.template get<Vec<2>>(geosph::field::velocity);
  auto vw = h.template get<Vec<2>>(fluid::field::water_velocity);
  for (Index i = 0; i < h.size(); ++i) {
    if (!std::isfinite(p[i]) || !v[i].allFinite() || !vw[i].allFinite()) r.finite = false;
    r.p_max = std::max(r.p_max, std::abs(double(p[i])) / c.p0);
    r.v_max = std::max({r.v_max, double(v[i].norm()), double(vw[i].norm())});
  }
  return r;
}

// Implicit drag: every k from 1e-1 to 1e-9 m/s stays finite with p <= 1.1 p0 (the undrained
// response of the loaded column is p = p0 below the drained row; 10% for the first-step
// transient) and speeds below 1 m/s (the largest physical one is the Darcy flow at k = 0.1,
// v_w <= k p0 / (rho_w g H n) = 0.34 m/s). Explicit drag of the same step: bounded and equal to
// the implicit result while b < 0.5 (k >= 1e-3 here), divergent once b > 2 (k <= 1e-4) within
// 200 steps.
TEST(CouplingV7, ImplicitDragStableWhereExplicitDiverges) {
  const int steps = 200;
  std::printf("[ measured ]     k [m/s]          b   implicit p_max/p0  v_max   | explicit\n");
  for (int e = 1; e <= 9; ++e) {
    const double k = std::pow(10.0, -e);
    const Stability im = run_stability(k, false, steps);
    const Stability ex = run_stability(k, true, steps);
    Column c = make_column<exec::Serial>(0.02, k);
    const double b = double(c.dt) * 0.3 * 9.81 / k;
    std::printf("[ measured ] %10.0e %10.3g   %s %8.3f %9.2e | %s %9.2e\n", k, b, im.finite ? "finite" : "NaN   ", im.p_max,
                im.v_max, ex.finite && ex.v_max < 1 ? "bounded " : "DIVERGED", ex.v_max);
    EXPECT_TRUE(im.finite) << "k = " << k;
    EXPECT_LT(im.p_max, 1.1) << "k = " << k;
    EXPECT_LT(im.v_max, 1.0) << "k = " << k;
    if (b < 0.5) {
      EXPECT_TRUE(ex.finite && ex.v_max < 1) << "explicit drag, k = " << k;
      EXPECT_NEAR(ex.v_max, im.v_max, 0.05 * im.v_max) << "explicit and implicit drag differ at k = " << k;
    }
    if (b > 2) {
      EXPECT_FALSE(ex.finite && ex.v_max < 1) << "explicit drag should diverge at k = " << k;
    }
  }
}

}  // namespace
