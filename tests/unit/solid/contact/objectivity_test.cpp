// The contact of bodies that have rotated since their reference configuration (review item 1):
// a scene and the same scene with every body turned by Q relative to its reference (x = Q X,
// v = Q v, zero stress: F = Q) must evolve as Q times each other. The contact correction mixes the
// T moment (reference frame) with the U moment (current frame); contact_update pushes the T
// moment forward (current_T_moment) so the mix is objective.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph/core/particles/generate.hpp"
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
class ContactObjectivity : public ::testing::Test {};
TYPED_TEST_SUITE(ContactObjectivity, geosph_test::HostSpaces, geosph_test::SpaceNames);

/// Two 20 x 20 mm elastic blocks one spacing apart, closing at 1 m/s, after `steps` steps; the
/// scene is turned by Q (positions and velocities; the reference configuration is not).
template <class Space>
ParticleSet<2> collide(const Mat<2>& Q, int steps, Vec<2>* force_on_a) {
  constexpr int D = 2;
  const double d = 0.002;
  auto ps = generate_bodies<D>({{shapes::Box<D>{vec<D>(0, 0), vec<D>(0.02, 0.02)}, Real(2000), 0, "a"},
                                {shapes::Box<D>{vec<D>(0.022, 0.004), vec<D>(0.042, 0.024)}, Real(2000), 1, "b"}},
                               Real(d));
  auto x = ps.template get<Vec<D>>(geosph::field::position);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  const auto body = ps.template get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) {
    v[i] = Q * vec<D>(body[i] == 0 ? 0.5 : -0.5, 0);
    x[i] = Q * x[i];
  }
  auto F = ps.template add<Mat<D>>(solid::field::deformation_gradient);  // the turn is the bodies' motion
  for (Index i = 0; i < ps.size(); ++i) F[i] = Q;
  auto s = make_tl_solid<D, Space, ElasticOnly>(ps, {{ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, 0}},
                                                SolidParams{Real(d)});
  const Real dt = s->stable_dt(Real(0.3));
  for (int n = 0; n < steps; ++n) s->step(dt);
  *force_on_a = s->body_force(0);
  return s->host_copy();
}

// Q = 90 degrees is exact in floating point, so the turned run differs from the plain one only by
// the order of its sums: 1e-9 of the blocks' travel (measured 3e-18 m of 5.5e-4 m). With the T moment
// added unpushed (the code before), the turned run's contact force on a was -323 N/m against -556
// and the positions 4.1e-6 m apart.
TYPED_TEST(ContactObjectivity, ContactOfARotatedBodyIsObjective) {
  Mat<2> I = Mat<2>::Identity(), Q;
  Q << 0, -1, 1, 0;
  Vec<2> fa, fb;
  const int steps = 150;
  const auto a = collide<TypeParam>(I, steps, &fa);
  const auto b = collide<TypeParam>(Q, steps, &fb);
  const auto xa = a.template get<Vec<2>>(geosph::field::position), xb = b.template get<Vec<2>>(geosph::field::position);
  const auto X = a.template get<Vec<2>>(geosph::field::ref_position);
  double diff = 0, travel = 0;
  for (Index i = 0; i < a.size(); ++i) {
    diff = std::max(diff, double((Q * xa[i] - xb[i]).norm()));
    travel = std::max(travel, double((xa[i] - X[i]).norm()));
  }
  std::printf("travel %.4g m, turned against plain %.3g m; contact force on a: %.5g, %.5g N/m (turned back: %.5g, %.5g)\n",
              travel, diff, double(fa[0]), double(fa[1]), double((Q.transpose() * fb)[0]), double((Q.transpose() * fb)[1]));
  EXPECT_LT(fa[0], 0);  // the blocks met: b pushes a back
  EXPECT_LT(diff, 1e-9 * travel);
  EXPECT_LT((Q * fa - fb).norm(), 1e-7 * fa.norm());
}

}  // namespace
