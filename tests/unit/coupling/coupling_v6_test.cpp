// V6 (validation.md §A): saturated soil column at rest, water table at the surface, with the
// built-in u–w–p module: p = rho_w g depth within 2% and no drift over many steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph_test/soil_column.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

struct V6 {
  double p_error = 0;     // max |p - rho_w g (H - y)| / (rho_w g H) over the wet particles
  double p_error_layer = 0;  // the same with depth from the surface-particle row, H - d/2
  double speed_ratio = 0; // max |v|, |v_w| / (g t)
  double drift = 0;       // max |x - X| / d
  Index surface = 0;
  int ppe_iterations = 0;
};

template <int D, class Space>
V6 run_v6(int steps, double k, double d, int geostatic = 0, fluid::Projection proj = fluid::Projection::approximate) {
  Spec s;
  s.initial_stress = 1;
  s.H = 0.4;
  s.d = d;
  auto ps = make_particles<D>(s);
  auto solid = make_solid<D, Space>(ps, s);
  auto wp = water_params<D>(s, k);
  wp.projection = proj;
  auto water = fluid::make_pore_water<D, Space>(solid->particles(), wp);
  coupling::UwpSeepage<D> seep(*water);
  auto cs = coupling::make_coupled_stepper<D, Space>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  if (geostatic > 0) cs->geostatic(geostatic, dt, Real(0.02));
  for (int n = 0; n < steps; ++n) cs->step(dt);
  V6 r;
  r.surface = water->surface_count();
  r.ppe_iterations = seep.last_ppe().iterations;
  auto h = solid->host_copy();
  auto p = h.template get<Real>(fluid::field::pressure);
  auto x = h.template get<Vec<D>>(geosph::field::position);
  auto X = h.template get<Vec<D>>(geosph::field::ref_position);
  auto v = h.template get<Vec<D>>(geosph::field::velocity);
  auto vw = h.template get<Vec<D>>(fluid::field::water_velocity);
  auto wet = h.template get<Index>(fluid::field::wet);
  const double scale = s.rho_w * s.g * s.H;
  const double t = steps * double(dt);
  for (Index i = 0; i < h.size(); ++i) {
    r.drift = std::max(r.drift, double((x[i] - X[i]).norm()) / s.d);
    if (!wet[i]) continue;
    r.speed_ratio = std::max({r.speed_ratio, double(v[i].norm()) / (s.g * t), double(vw[i].norm()) / (s.g * t)});
    r.p_error = std::max(r.p_error, std::abs(double(p[i]) - s.rho_w * s.g * (s.H - double(x[i][1]))) / scale);
    r.p_error_layer = std::max(r.p_error_layer, std::abs(double(p[i]) - s.rho_w * s.g * (s.H - s.d / 2 - double(x[i][1]))) / scale);
  }
  std::printf("[ measured ] V6 %dD k=%g%s, %d steps: p error %.4f of rho_w g H (%.1e from the surface row), speed/(g t) %.2e, drift %.2e d, "
              "%d Dirichlet rows, PPE %d iterations\n",
              D, k, proj == fluid::Projection::exact ? " (exact projection)" : "", steps, r.p_error, r.p_error_layer, r.speed_ratio, r.drift, int(r.surface), r.ppe_iterations);
  return r;
}

// 2%: the free-surface particles hold p = 0 (method.md §6) half a spacing below the physical
// surface, an offset of rho_w g d/2 = 1.25% of rho_w g H at d = H/40. Measured from the row of
// surface particles the discrete hydrostatic state is exact (the PPE source is the divergence in
// the Laplacian's own pair form, docs/fluid.md); what remains is the small motion the SPH
// boundary error of the initial effective stress drives (the solid alone is allowed 1% of g t in
// its geostatic test): 2e-3 of rho_w g H, speeds below 1e-3 g t, displacements below 1e-3 d.
TEST(CouplingV6, SaturatedColumnAtRest2D) {
  const V6 r = run_v6<2, exec::Serial>(10000, 1e-5, 0.01);
  EXPECT_LT(r.p_error, 0.02);
  EXPECT_LT(r.p_error_layer, 2e-3);
  EXPECT_LT(r.speed_ratio, 1e-3);
  EXPECT_LT(r.drift, 1e-3);
  EXPECT_EQ(r.surface, 4);  // the top row, corners included
}

// Very high and low permeability (b << 1 and b >> 1), and 3D: shorter runs.
TEST(CouplingV6, SaturatedColumnAtRestAcrossPermeabilities2D) {
  for (double k : {1e-1, 1e-9}) {
    const V6 r = run_v6<2, exec::Serial>(2000, k, 0.02);
    EXPECT_LT(r.p_error_layer, 2e-3) << "k = " << k;
    EXPECT_LT(r.speed_ratio, 1e-3) << "k = " << k;
  }
}

// The exact projection (docs/fluid.md, "Exact projection") with the same marks: its G is the
// corrected gradient at every row, exact for the linear hydrostatic p, and D its adjoint, so the
// discrete hydrostatic state solves it exactly as well; at b >> 1 (k = 1e-9) and b ~ 1 (1e-5).
// At d = H/20 the surface row's offset alone is 2.5% of rho_w g H, so (as in the test above) only
// the error from the surface row is checked.
TEST(CouplingV6, SaturatedColumnAtRestExactProjection2D) {
  for (double k : {1e-5, 1e-9}) {
    const V6 r = run_v6<2, exec::Serial>(2000, k, 0.02, 0, fluid::Projection::exact);
    EXPECT_LT(r.p_error_layer, 2e-3) << "k = " << k;
    EXPECT_LT(r.speed_ratio, 1e-3) << "k = " << k;
    EXPECT_LT(r.drift, 1e-3) << "k = " << k;
  }
}

TEST(CouplingV6, SaturatedColumnAtRest3D) {
  const V6 r = run_v6<3, exec::Serial>(300, 1e-5, 0.02);
  EXPECT_LT(r.p_error_layer, 2e-3);
  EXPECT_LT(r.speed_ratio, 1e-3);
  EXPECT_EQ(r.surface, 8);
}

}  // namespace
