// Coulomb friction of contact (solid/contact/friction.hpp): a block sliding on a rigid floor
// decelerates at mu g, slides on without it at mu = 0, and sticks with the seed's rough contact;
// coefficients by pair of bodies act on their pair alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "geosph/core/particles/generate.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"
#include "geosph_test/backends.hpp"
#include "geosph_test/vec.hpp"

using namespace geosph;
using namespace geosph::solid;
using geosph_test::vec;

namespace {

template <class Space>
class ContactFrictionTest : public ::testing::Test {};
TYPED_TEST_SUITE(ContactFrictionTest, geosph_test::HostSpaces, geosph_test::SpaceNames);

/// A 40 x 20 mm elastic block (E = 10 MPa) on a rigid floor under 10 g, settled by a damped
/// stage, then given v0 = 0.5 m/s along the floor; returns its mean velocity after 10 ms.
template <class Space>
std::vector<double> blocks_sliding(Real mu, const std::vector<ContactFrictionPair>& pairs, double g, double d, int blocks,
                                   double first_x0 = 0.02);

template <class Space>
double velocity_after_sliding(Real mu, double g, double d = 0.002) {
  return blocks_sliding<Space>(mu, {}, g, d, 1)[0];
}

/// As velocity_after_sliding, with `blocks` blocks (bodies 1.., 0.12 m apart, the first at
/// first_x0) and coefficients by pair; the mean velocity of each block after 10 ms.
template <class Space>
std::vector<double> blocks_sliding(Real mu, const std::vector<ContactFrictionPair>& pairs, double g, double d, int blocks,
                                   double first_x0) {
  constexpr int D = 2;
  const double v0 = 0.5, t1 = 0.01;
  std::vector<BodySpec<D>> specs{{shapes::Box<D>{vec<D>(0, 0), vec<D>(0.3, 0.006)}, Real(7800), 0, "floor"}};
  for (int b = 1; b <= blocks; ++b) {
    const double x0 = first_x0 + 0.12 * (b - 1);
    specs.push_back({shapes::Box<D>{vec<D>(x0, 0.006), vec<D>(x0 + 0.04, 0.026)}, Real(2000), Index(b), "block" + std::to_string(b)});
  }
  auto ps = generate_bodies<D>(specs, Real(d));
  auto kin = ps.template add<Index>(solid::field::kinematic);
  const auto body = ps.template get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) kin[i] = body[i] == 0 ? Index(tool) : Index(deformable);
  SolidParams p{Real(d)};
  p.gravity = Vec3(0, Real(-g), 0);
  p.contact_friction = mu;
  p.contact_friction_pairs = pairs;
  auto s = make_tl_solid<D, Space, ElasticOnly>(ps, {{ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, 0}}, p);
  auto loop = coupling::make_coupled_stepper<D, Space>(*s, nullptr);
  const Real dt = s->stable_dt(Real(0.3));
  loop->geostatic(800, dt, Real(0.02));  // the block settles on the floor, then v = 0
  auto& sp = s->particles();
  auto v = sp.template get<Vec<D>>(geosph::field::velocity);
  const auto b = sp.template get<Index>(geosph::field::body);
  for (Index i = 0; i < sp.size(); ++i)
    if (b[i] >= 1) v[i][0] = Real(v0);
  const int n = int(std::lround(t1 / double(dt)));
  for (int k = 0; k < n; ++k) loop->step(dt);
  std::vector<double> out;
  for (int k = 1; k <= blocks; ++k) out.push_back(double(s->body_momentum(k)[0]) / s->body_mass(k));
  return out;
}

// The friction law adds mu g to the deceleration: measured at d = 2 mm (the block 10 particles
// tall), (a(mu = 0.3) - a(mu = 0)) / g = 0.300; tolerance 15% of mu g, since the increment is itself
// resolution-dependent (0.11 g at d = 4 mm, 0.33 g at 1 mm). Even at mu = 0 the block slows: sliding
// over the floor's particle lattice makes its contact strain rise and fall, and the tension cut-off
// and the 1.5 d reset dissipate that (0.40, 0.16, 0.10 g at d = 4, 2, 1 mm): a discretisation drag
// that halving d must cut by at least a quarter. The seed's contact (no limit) is rougher still.
TYPED_TEST(ContactFrictionTest, SlidingBlockDeceleratesAtMuG) {
  const double g = 98.1, mu = 0.3, t1 = 0.01;
  const double v_mu = velocity_after_sliding<TypeParam>(Real(mu), g);
  const double v_free = velocity_after_sliding<TypeParam>(Real(0), g);
  const double v_rough = velocity_after_sliding<TypeParam>(Real(-1), g);
  const double v_free_fine = velocity_after_sliding<TypeParam>(Real(0), g, 0.001);
  const double a_mu = (0.5 - v_mu) / t1, a_free = (0.5 - v_free) / t1, a_rough = (0.5 - v_rough) / t1;
  const double a_free_fine = (0.5 - v_free_fine) / t1;
  std::printf("deceleration / g at d = 2 mm: mu = 0.3: %.4f, mu = 0: %.4f, rough (no friction limit): %.4f; mu = 0 at d = 1 mm: %.4f\n",
              a_mu / g, a_free / g, a_rough / g, a_free_fine / g);
  EXPECT_NEAR(a_mu - a_free, mu * g, 0.15 * mu * g);
  EXPECT_LT(a_free, 0.2 * g);
  EXPECT_LT(a_free_fine, 0.75 * a_free);
  EXPECT_GT(a_rough, a_mu);
}

// Two blocks on one floor, their pairs with it given different coefficients, the default rough:
// block 1 (mu = 0.3) must decelerate by mu g more than block 2 (mu = 0), each as in the scene with
// one global coefficient (the same 15% of mu g as above), and each exactly as a single block at its
// place with that coefficient given globally (the blocks are 0.08 m apart, out of each other's
// reach, so the pair table alone decides: the same operations in the same order, agreement to
// round-off, 1e-12 m/s).
TYPED_TEST(ContactFrictionTest, CoefficientsByPairActOnTheirPairAlone) {
  const double g = 98.1, t1 = 0.01, d = 0.002;
  const auto v = blocks_sliding<TypeParam>(Real(-1), {{0, 1, Real(0.3)}, {0, 2, Real(0)}}, g, d, 2);
  const double v1_alone = velocity_after_sliding<TypeParam>(Real(0.3), g, d);
  const double v2_alone = blocks_sliding<TypeParam>(Real(0), {}, g, d, 1, 0.14)[0];  // block 2 where it is in the pair scene
  std::printf("by pair: block 1 (mu 0.3) %.6f m/s (alone %.6f), block 2 (mu 0) %.6f m/s (alone %.6f); increment %.4f g\n", v[0],
              v1_alone, v[1], v2_alone, (v[1] - v[0]) / t1 / g);
  EXPECT_NEAR((v[1] - v[0]) / t1, 0.3 * g, 0.15 * 0.3 * g);
  EXPECT_NEAR(v[0], v1_alone, 1e-12);
  EXPECT_NEAR(v[1], v2_alone, 1e-12);
}

// A rough pair in a frictional scene: default mu = 0.3, the pair of block 1 with the floor rough;
// that block must decelerate more than at mu = 0.3 (the rough contact's own drag, as in
// SlidingBlockDeceleratesAtMuG), equal to the global rough scene to round-off.
TYPED_TEST(ContactFrictionTest, RoughPairInAFrictionalScene) {
  const double g = 98.1, d = 0.002;
  const auto v = blocks_sliding<TypeParam>(Real(0.3), {{1, 0, Real(-1)}}, g, d, 1);
  const double v_rough = velocity_after_sliding<TypeParam>(Real(-1), g, d);
  const double v_mu = velocity_after_sliding<TypeParam>(Real(0.3), g, d);
  EXPECT_NEAR(v[0], v_rough, 1e-12);
  EXPECT_LT(v[0], v_mu);
}

}  // namespace
