// The u–w–p module on the GPU against the serial host run: a loaded saturated column (V7 set-up,
// k = 1e-4) for 100 steps; pressures and velocities agree to round-off-level differences of the
// two backends (FMA contraction, reduction order in the solver input is the same: the PPE is
// solved on the host from identical rows).
#include <gtest/gtest.h>

#include <cmath>

#include "geosph_test/soil_column.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

template <class Space>
ParticleSet<2> run(int steps) {
  Spec s;
  s.d = 0.02;
  s.H = 0.4;
  s.initial_stress = 1;
  auto ps = make_particles<2>(s);
  auto solid = make_solid<2, Space>(ps, s);
  auto water = fluid::make_pore_water<2, Space>(solid->particles(), water_params<2>(s, 1e-4));
  coupling::UwpSeepage<2> seep(*water);
  auto cs = coupling::make_coupled_stepper<2, Space>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  for (int n = 0; n < steps; ++n) cs->step(dt);
  return solid->host_copy();
}

TEST(FluidGpu, SaturatedColumnMatchesHost) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  auto a = run<exec::Serial>(100);
  auto b = run<exec::Cuda>(100);
  auto pa = a.get<Real>(fluid::field::pressure);
  auto pb = b.get<Real>(fluid::field::pressure);
  auto va = a.get<Vec<2>>(geosph::field::velocity);
  auto vb = b.get<Vec<2>>(geosph::field::velocity);
  double pmax = 0;
  for (Index i = 0; i < a.size(); ++i) pmax = std::max(pmax, std::abs(double(pa[i])));
  for (Index i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(pa[i], pb[i], 1e-8 * pmax) << "particle " << i;
    EXPECT_LT((va[i] - vb[i]).norm(), 1e-9) << "particle " << i;
  }
}

}  // namespace
