// Contact through the collision stress (V4) and the small-system extremes: two elastic blocks
// collide and separate with momentum conserved and no tension; a fully damaged body pushes but
// never pulls; a single particle and a pair run without NaN.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
const Elastic rubberish = Elastic::from_E_nu(Real(1e7), Real(0.3));

template <int D>
shapes::Box<D> box(double x0, double x1, double side) {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Constant(Real(side));
  lo[0] = Real(x0);
  hi[0] = Real(x1);
  return {lo, hi};
}

template <int D>
struct Sums {
  Eigen::Matrix<double, D, 1> momentum = Eigen::Matrix<double, D, 1>::Zero();
  double scale = 0, mean_v0 = 0, mean_v1 = 0, max_tension = 0;
};

template <int D>
Sums<D> sums(SolidStepper<D>& s) {
  auto& ps = s.particles();
  auto m = ps.template get<Real>(geosph::field::mass);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  auto body = ps.template get<Index>(geosph::field::body);
  auto tc = ps.template get<Mat<D>>(solid::field::collision_stress);
  Sums<D> out;
  double m0 = 0, m1 = 0;
  for (Index i = 0; i < ps.size(); ++i) {
    out.momentum += (m[i] * v[i]).template cast<double>();
    out.scale += m[i] * v[i].norm();
    (body[i] == 0 ? out.mean_v0 : out.mean_v1) += m[i] * v[i][0];
    (body[i] == 0 ? m0 : m1) += m[i];
    Eigen::SelfAdjointEigenSolver<Mat<D>> es(tc[i]);
    out.max_tension = std::max(out.max_tension, double(es.eigenvalues().maxCoeff()));
  }
  out.mean_v0 /= m0;
  out.mean_v1 /= m1;
  return out;
}

template <int D>
void check_two_blocks_collide_and_separate() {
  const double d = 0.01, v0 = 2.0;
  // Two blocks 3 d apart (centre to centre across the gap), moving towards each other.
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.1, 0.06), Real(1000), 0, "left"},
                                {box<D>(0.12, 0.22, 0.06), Real(1000), 1, "right"}},
                               Real(d));
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  auto body = ps.template get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) v[i][0] = Real(body[i] == 0 ? v0 : -v0);
  SolidParams p{Real(d)};
  auto s = make_tl_solid<D, exec::OpenMP>(ps, ElasticOnly{rubberish}, p);
  ASSERT_TRUE(s->has_contact());
  const Real dt = s->stable_dt(Real(0.3));
  const auto start = sums<D>(*s);
  double max_tension = 0, max_drift = 0;
  // The blocks meet after ~(0.01 m / 4 m/s); the elastic collision lasts ~2 L / c. Run well past.
  for (int k = 0; k < 1500; ++k) {
    s->step(dt);
    const auto now = sums<D>(*s);
    max_tension = std::max(max_tension, now.max_tension);
    max_drift = std::max(max_drift, (now.momentum - start.momentum).norm());
  }
  const auto end = sums<D>(*s);
  // Momentum: pair forces equal and opposite, so only round-off (1e-12 of sum m|v|).
  EXPECT_LT(max_drift, 1e-12 * start.scale);
  // The collision stress never pulls.
  EXPECT_LE(max_tension, 1e-12 * double(rubberish.E()));
  // The blocks bounced: each moves away from the other, so they separated and did not stick.
  EXPECT_LT(end.mean_v0, -0.3 * v0) << "left block still moving right: stuck or passed through";
  EXPECT_GT(end.mean_v1, 0.3 * v0);
  EXPECT_GT(s->ul_builds(), 1);
}

template <int D>
void check_fully_damaged_block_pushes_never_pulls() {
  // A block whose every particle is detached (eps_p >= eps_limit) and that is stretched apart:
  // with no internal stress and compression-only contact, nothing pulls it back together.
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.08, 0.08), Real(2000), 0, "rubble"}}, Real(0.01));
  auto e = ps.template add<Real>(solid::field::plastic_strain);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) {
    e[i] = Real(1);  // >= eps_limit
    v[i] = Real(0.5) * (X[i] - Vec<D>::Constant(Real(0.04)));  // radial expansion
  }
  SolidParams p{Real(0.01)};
  p.eps_limit = Real(0.1);
  auto s = make_tl_solid<D, exec::Serial>(ps, MohrCoulomb::make(rubberish, Real(1e4), Real(0.5), Real(0)), p);
  const Real dt = s->stable_dt(Real(0.3));
  const auto before = s->host_copy();
  for (int k = 0; k < 200; ++k) s->step(dt);
  const auto after = s->host_copy();
  auto v0 = before.template get<Vec<D>>(geosph::field::velocity);
  auto v1 = after.template get<Vec<D>>(geosph::field::velocity);
  auto dmg = after.template get<Real>(solid::field::damage);
  for (Index i = 0; i < after.size(); ++i) {
    ASSERT_EQ(dmg[i], 1.0);
    // Expanding rubble feels no force: velocities unchanged to round-off.
    ASSERT_LT((v1[i] - v0[i]).norm(), 1e-12) << i;
  }
}

template <int D>
void check_tiny_systems_stay_finite(int n) {
  // One particle or two in contact range: the correction falls back to L = I, nothing is NaN.
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.01 * n, 0.01), Real(1000), 0, "tiny"}}, Real(0.01));
  ASSERT_EQ(ps.size(), n);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  v[0][0] = Real(1);
  SolidParams p{Real(0.01)};
  p.eps_limit = Real(1e-3);
  auto s = make_tl_solid<D, exec::Serial>(ps, MohrCoulomb::make(rubberish, Real(1e3), Real(0.5), Real(0)), p);
  const Real dt = s->stable_dt(Real(0.3));
  for (int k = 0; k < 100; ++k) s->step(dt);
  const auto h = s->host_copy();
  for (const auto& f : h.fields()) {
    if (f.type != FieldType::real) continue;
    const auto& a = h.raw(f.name).reals;
    for (Index k = 0; k < a.size(); ++k) ASSERT_TRUE(std::isfinite(a.host(k))) << f.name;
  }
  EXPECT_EQ(s->uncorrected_count(), n);
}
}  // namespace

TEST(Contact, TwoBlocksCollideAndSeparate2D) { check_two_blocks_collide_and_separate<2>(); }
TEST(Contact, TwoBlocksCollideAndSeparate3D) { check_two_blocks_collide_and_separate<3>(); }
TEST(Contact, FullyDamagedBlockNeverPulls2D) { check_fully_damaged_block_pushes_never_pulls<2>(); }
TEST(Contact, FullyDamagedBlockNeverPulls3D) { check_fully_damaged_block_pushes_never_pulls<3>(); }
TEST(Contact, SingleParticleAndPairStayFinite) {
  check_tiny_systems_stay_finite<2>(1);
  check_tiny_systems_stay_finite<2>(2);
  check_tiny_systems_stay_finite<3>(1);
  check_tiny_systems_stay_finite<3>(2);
}
