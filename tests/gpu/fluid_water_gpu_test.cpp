// The u–w–p module on the GPU against the serial host run: a loaded saturated column (V7 set-up,
// k = 1e-4) for 100 steps; pressures and velocities agree to round-off-level differences of the
// two backends (FMA contraction, reduction order in the solver input is the same: the PPE is
// solved on the host from identical rows). The exact projection (matrix-free FCG on the space,
// its reductions in the space's order) with k = 1e-8 (b >> 1): the same answer to its tolerance.
// A wet block with no Dirichlet row: the same rows found and held at p = 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "geosph_test/soil_column.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

template <class Space>
ParticleSet<2> run(int steps, fluid::Projection proj = fluid::Projection::approximate, double k = 1e-4) {
  Spec s;
  s.d = 0.02;
  s.H = 0.4;
  s.initial_stress = 1;
  auto ps = make_particles<2>(s);
  auto solid = make_solid<2, Space>(ps, s);
  auto wp = water_params<2>(s, k);
  wp.projection = proj;
  // The same solver on both backends (the comparison is of the passes, not of two solvers); the
  // device default would need a CUDA hypre (refused without one, fluid/src/ppe.cpp).
  wp.ppe.solver = "eigen-cg";
  auto water = fluid::make_pore_water<2, Space>(solid->particles(), wp);
  coupling::UwpSeepage<2> seep(*water);
  auto cs = coupling::make_coupled_stepper<2, Space>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  for (int n = 0; n < steps; ++n) cs->step(dt);
  return solid->host_copy();
}

void expect_same(ParticleSet<2> a, ParticleSet<2> b, double p_rel, double v_abs) {
  auto pa = a.get<Real>(fluid::field::pressure);
  auto pb = b.get<Real>(fluid::field::pressure);
  auto va = a.get<Vec<2>>(geosph::field::velocity);
  auto vb = b.get<Vec<2>>(geosph::field::velocity);
  double pmax = 0;
  for (Index i = 0; i < a.size(); ++i) pmax = std::max(pmax, std::abs(double(pa[i])));
  ASSERT_GT(pmax, 0);
  for (Index i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(pa[i], pb[i], p_rel * pmax) << "particle " << i;
    EXPECT_LT((va[i] - vb[i]).norm(), v_abs) << "particle " << i;
  }
}

TEST(FluidGpu, SaturatedColumnMatchesHost) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  expect_same(run<exec::Serial>(100), run<exec::Cuda>(100), 1e-8, 1e-9);
}

// The exact projection's FCG stops at |r| <= 1e-10 |b|; both backends solve to it from the same
// warm start, so p differs by that tolerance times the operator's conditioning, well inside 1e-7.
TEST(FluidGpu, ExactProjectionMatchesHost) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  expect_same(run<exec::Serial>(100, fluid::Projection::exact, 1e-8), run<exec::Cuda>(100, fluid::Projection::exact, 1e-8),
              1e-7, 1e-8);
}

}  // namespace

// The impermeable-face terms (uwp.hpp, "impermeable faces"; the face search, the exchange in the
// assembly, the lagged pair-gradient term, the push in the corrector) give the same column on the
// GPU as on the host: the base-drained column loaded through its sealed top (coupling test
// CouplingImpermeableFace), 200 steps, eigen-cg at rtol 1e-12 on both (p to 1e-8 of p0).
TEST(FluidGpu, ImpermeableFaceMatchesHost) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  auto column = [](auto space) {
    using Space = decltype(space);
    Spec s;
    s.d = 0.02;
    s.H = 0.4;
    s.gravity = false;
    auto wp = water_params<2>(s, 1e-4);
    wp.zones = {bottom_row_zone(s, 0, 0)};
    wp.detect_surface = false;
    wp.ppe.solver = "eigen-cg";
    wp.ppe.rtol = 1e-12;
    LoadedColumn c = make_loaded_column<Space>(s, -1e4, wp, s.H - 2 * s.d);
    for (int n = 0; n < 200; ++n) c.cs->step(c.dt);
    return c.solid->host_copy();
  };
  const auto host = column(exec::Serial{});
  const auto gpu = column(exec::Cuda{});
  auto face = host.get<Index>(fluid::field::ppe_face);
  auto face_gpu = gpu.get<Index>(fluid::field::ppe_face);
  Index faces = 0;
  for (Index i = 0; i < host.size(); ++i) {
    faces += face[i];
    EXPECT_EQ(face_gpu[i], face[i]) << "particle " << i;
  }
  EXPECT_EQ(faces, 4);
  auto p = host.get<Real>(fluid::field::pressure);
  auto pg = gpu.get<Real>(fluid::field::pressure);
  double pmax = 0;
  for (Index i = 0; i < host.size(); ++i) pmax = std::max(pmax, std::abs(double(p[i])));
  EXPECT_GT(pmax, 0.5e4);  // the load is in the pore water
  for (Index i = 0; i < host.size(); ++i) EXPECT_NEAR(pg[i], p[i], 1e-8 * 1e4) << "particle " << i;
}

// The floating-block search (pin_floating_components: union-find on the space) finds the
// same 80 rows on the GPU as on the host, and the grounded block's pressure agrees to the solver's
// tolerance (eigen-cg at rtol 1e-12 on identical rows: 1e-8 of rho_w g H is far above it).
TEST(FluidGpu, FloatingBlockIsHeldAtZeroAsOnTheHost) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  const auto host = run_split_column<exec::Serial>(true, 20);
  const auto gpu = run_split_column<exec::Cuda>(true, 20);
  EXPECT_EQ(host.floating, 80);
  EXPECT_EQ(gpu.floating, host.floating);
  ASSERT_EQ(gpu.p.size(), host.p.size());
  const double scale = 1000 * 9.81 * 0.2;
  for (std::size_t i = 0; i < host.p.size(); ++i) EXPECT_NEAR(gpu.p[i], host.p[i], 1e-8 * scale) << "particle " << i;
}
