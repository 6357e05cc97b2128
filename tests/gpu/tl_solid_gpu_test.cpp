// The TL solid on the GPU (label gpu) against the same solid on the host: a jittered 3D block
// and a 2D block with random initial velocities, 100 steps each; every field must agree to a
// few ulps times the number of steps (same operations; only FMA contraction and the order of
// library reductions differ between nvcc and g++).
#include <gtest/gtest.h>

#include <random>

#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
template <int D>
ParticleSet<D> moving_block(unsigned seed) {
  // Two bodies 3 d apart with random velocities: they meet, so the U set and the collision
  // stress run too.
  Vec<D> hi = Vec<D>::Constant(Real(0.1)), lo2 = Vec<D>::Zero(), hi2 = hi;
  lo2[0] = Real(0.12);
  hi2[0] = Real(0.22);
  auto ps = generate_bodies<D>({{shapes::Box<D>{Vec<D>::Zero(), hi}, Real(2000), 0, "a"},
                                {shapes::Box<D>{lo2, hi2}, Real(2000), 1, "b"}},
                               Real(0.01));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  for (Index i = 0; i < ps.size(); ++i)
    for (int k = 0; k < D; ++k) v[i][k] = Real(0.5 * u(rng));
  return ps;
}

template <int D, class Model>
void compare(const Model& model) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  const auto ps = moving_block<D>(D);
  SolidParams p{Real(0.01)};
  p.eps_limit = Real(0.05);
  auto cpu = make_tl_solid<D, exec::Serial>(ps, model, p);
  auto gpu = make_tl_solid<D, exec::Cuda>(ps, model, p);
  const Real dt = cpu->stable_dt(Real(0.3));
  EXPECT_EQ(dt, gpu->stable_dt(Real(0.3)));
  for (int k = 0; k < 100; ++k) {
    cpu->step(dt);
    gpu->step(dt);
  }
  const auto a = cpu->host_copy(), b = gpu->host_copy();
  for (const auto& f : a.fields()) {
    if (f.type != FieldType::real) continue;
    const auto& ra = a.raw(f.name).reals;
    const auto& rb = b.raw(f.name).reals;
    double scale = 0, diff = 0;
    for (Index k = 0; k < ra.size(); ++k) {
      scale = std::max(scale, std::abs(double(ra.host(k))));
      diff = std::max(diff, std::abs(double(ra.host(k)) - double(rb.host(k))));
    }
    EXPECT_LE(diff, 1e-9 * scale + 1e-300) << f.name << ": max diff " << diff << " of " << scale;
  }
}
}  // namespace

TEST(TLSolidGpu, ElasticMatchesHost2D) { compare<2>(ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}); }
TEST(TLSolidGpu, ElasticMatchesHost3D) { compare<3>(ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}); }
// Elastic stresses stay far from the Mohr-Coulomb surface here (c = 1 MPa), so no return-mode
// switch can amplify round-off differences; the return-mapping code paths are still compiled
// and run for the device.
TEST(TLSolidGpu, MohrCoulombMatchesHost3D) {
  compare<3>(MohrCoulomb::make(Elastic::from_E_nu(Real(1e7), Real(0.3)), Real(1e6), Real(0.5), Real(0.1)));
}
