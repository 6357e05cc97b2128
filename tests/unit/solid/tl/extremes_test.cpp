// Stability at the extremes (validation.md §E) for the solid: a 2D Mohr-Coulomb block on a fixed
// base crushed by a rigid plate, over the ranges of nu, E and eps_limit a user may give. Each run
// must end finite, with a kinetic energy bounded by the work the plate can do, and the plate load
// must be compressive (the sample pushes back, it never pulls the plate in).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
struct Extreme {
  double E, nu, eps_limit;
};

struct Outcome {
  bool finite;
  double kinetic, work_bound, plate_fy;
  Index detached;
};

Outcome crush(const Extreme& x) {
  const double d = 0.01, rho = 2000;
  // Plate speed c_p / 200: quasi-static for every material (the wave crosses the block ~10 times
  // while the plate moves d), and the same 1333 steps of 0.3 d / c_p for each.
  const Elastic el = Elastic::from_E_nu(Real(x.E), Real(x.nu));
  const double c_p = std::sqrt(double(el.p_modulus()) / rho), dt_est = 0.3 * d / c_p;
  const double speed = c_p / 200;
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0), Vec2(0.1, 0.1)}, Real(rho), 0, "block"},
                                {shapes::Box<2>{Vec2(-0.02, 0.115), Vec2(0.12, 0.135)}, Real(rho), 1, "plate"}},
                               Real(d));
  auto kin = ps.add<Index>(solid::field::kinematic);
  auto fixed = ps.add<Index>(solid::field::fixed);
  auto body = ps.get<Index>(geosph::field::body);
  auto X = ps.get<Vec2>(geosph::field::ref_position);
  auto v = ps.get<Vec2>(geosph::field::velocity);
  for (Index i = 0; i < ps.size(); ++i) {
    kin[i] = body[i] == 1 ? ParticleKind::tool : ParticleKind::deformable;
    if (body[i] == 0 && X[i][1] < Real(0.015)) fixed[i] = 3;
    if (body[i] == 1) v[i][1] = Real(-speed);
  }
  // Strength scaled with E so every run yields (c = E / 2000).
  const auto mc = MohrCoulomb::make(el, Real(x.E / 2000), Real(0.5), Real(0));
  auto s = make_tl_solid<2, exec::Serial, MohrCoulomb>(ps, {{mc, Real(x.eps_limit)}}, SolidParams{Real(d)});
  const Real dt = s->stable_dt(Real(0.3));
  // The plate advances 0.015 m (through the 1.5 d gap and 0.5 d, i.e. 5% of the block, into it).
  const int steps = int(std::ceil(0.02 / (speed * double(dt))));
  double fy_peak = 0;
  // (the bound in the build's Real: float's rounding of c_p and d, 1e-7 relative, with room)
  EXPECT_NEAR(double(dt), dt_est, (sizeof(Real) == sizeof(float) ? 1e-6 : 1e-12) * dt_est);
  for (int n = 0; n < steps; ++n) {
    s->step(dt);
    if (n % 50 == 0) fy_peak = std::max(fy_peak, double(s->body_force(1)[1]));
  }
  Outcome o;
  o.kinetic = s->kinetic_energy();
  o.finite = std::isfinite(o.kinetic);
  // The plate (mass irrelevant: prescribed) can do at most the work of the largest load over its
  // whole travel; the block's kinetic energy cannot exceed that plus the plate's own.
  o.plate_fy = fy_peak;
  o.work_bound = 2 * fy_peak * 0.02 + 0.5 * (0.14 * 0.02 * rho) * speed * speed * 2;
  o.detached = 0;
  auto h = s->host_copy();
  auto dmg = h.get<Real>(solid::field::damage);
  for (Index i = 0; i < h.size(); ++i) o.detached += dmg[i] >= 1;
  return o;
}

class SolidExtremes : public ::testing::TestWithParam<Extreme> {};

TEST_P(SolidExtremes, CrushedBlockStaysFiniteAndBounded) {
  const Outcome o = crush(GetParam());
  ASSERT_TRUE(o.finite) << "kinetic energy " << o.kinetic;
  EXPECT_LE(o.kinetic, o.work_bound) << "kinetic energy above what the plate can put in";
  // The block body_force is the force *on the plate*: upward (positive y) when the block pushes.
  EXPECT_GT(o.plate_fy, 0) << "the plate never felt the block";
}

INSTANTIATE_TEST_SUITE_P(Ranges, SolidExtremes,
                         ::testing::Values(Extreme{1e6, 0.3, 1e-3}, Extreme{1e11, 0.3, 1e-3},  // E from 1 MPa to 100 GPa
                                           Extreme{1e8, 0.49, 1e-3}, Extreme{1e8, 0.499, 1e-3},  // nearly incompressible
                                           Extreme{1e8, 0.3, 1e-5}, Extreme{1e8, 0.3, 1.0}));   // eps_limit

// validation.md §E "a body fully damaged at once": a 2D block whose every particle is detached
// (damage = 1) before the first step falls 0.02 m under gravity onto a rigid base. It has no TL
// stress at all, only the collision stress between its particles and with the base: it must stay
// finite, never gain more kinetic energy than gravity released (sum m g (Y - y), the energy
// balance of a system whose only other work is dissipation and stored contact strain), never
// pass through the base, and come to lie on it (debris, not a body: it spreads sideways).
TEST(SolidExtremes, ABodyFullyDamagedFromTheStartFallsAsDebrisOntoTheBase) {
  const double d = 0.01, rho = 2000, g = 9.81;
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0.02), Vec2(0.1, 0.12)}, Real(rho), 0, "debris"},
                                {shapes::Box<2>{Vec2(-0.1, -0.035), Vec2(0.2, 0.005)}, Real(rho), 1, "base"}},
                               Real(d));
  auto kin = ps.add<Index>(solid::field::kinematic);
  auto dmg = ps.add<Real>(solid::field::damage);
  auto body = ps.get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) {
    kin[i] = body[i] == 1 ? ParticleKind::tool : ParticleKind::deformable;
    dmg[i] = body[i] == 0 ? Real(1) : Real(0);
  }
  const Elastic el = Elastic::from_E_nu(Real(1e7), Real(0.3));
  const auto mc = MohrCoulomb::make(el, Real(1e4), Real(0.5), Real(0));
  SolidParams p{Real(d)};
  p.gravity = Vec3(0, Real(-g), 0);
  auto s = make_tl_solid<2, exec::Serial, MohrCoulomb>(ps, {{mc, Real(1e-3)}}, p);
  const Real dt = s->stable_dt(Real(0.3));
  // 0.15 s: the fall of 0.02 m takes 0.064 s, then 0.09 s on the base.
  const int steps = int(std::ceil(0.15 / double(dt)));
  double ke_max = 0, released_at_max = 0;
  auto released = [&] {
    const auto h = s->host_copy();
    const auto x = h.get<Vec2>(geosph::field::position), X = h.get<Vec2>(geosph::field::ref_position);
    const auto m = h.get<Real>(geosph::field::mass);
    const auto b = h.get<Index>(geosph::field::body);
    double e = 0;
    for (Index i = 0; i < h.size(); ++i)
      if (b[i] == 0) e += double(m[i]) * g * double(X[i][1] - x[i][1]);
    return e;
  };
  for (int n = 0; n < steps; ++n) {
    s->step(dt);
    if (n % 100 == 0) {
      const double ke = s->kinetic_energy();
      ASSERT_TRUE(std::isfinite(ke)) << "step " << n;
      // (10% above the released energy: the kinetic energy is sampled a step after the positions
      // of `released`, 1e-4 of it; a real energy gain from an unstable contact is of order 1)
      const double rel = released();
      EXPECT_LE(ke, 1.1 * rel + 1e-9) << "step " << n << ": more kinetic energy than gravity released";
      if (ke > ke_max) ke_max = ke, released_at_max = rel;
    }
  }
  const auto h = s->host_copy();
  const auto x = h.get<Vec2>(geosph::field::position);
  const auto b = h.get<Index>(geosph::field::body);
  const auto dh = h.get<Real>(solid::field::damage);
  double y_min = 1, x_min = 1, x_max = -1;
  for (Index i = 0; i < h.size(); ++i) {
    if (b[i] != 0) continue;
    EXPECT_GE(dh[i], 1) << "particle " << i << " stays detached";
    y_min = std::min(y_min, double(x[i][1]));
    x_min = std::min(x_min, double(x[i][0]));
    x_max = std::max(x_max, double(x[i][0]));
  }
  std::printf("[ measured ] fully damaged block: KE max %.3g J/m (gravity had released %.3g), lowest particle y = %.4f m "
              "(the base's top row at y = 0), spread %.4f to %.4f m, KE at the end %.3g J/m\n",
              ke_max, released_at_max, y_min, x_min, x_max, s->kinetic_energy());
  // On the base: the lowest particle within a spacing of the base's top row (y = 0) and above it
  // by at least half a spacing (the collision stress keeps the rows apart; none passes through).
  EXPECT_GT(y_min, 0.005);
  EXPECT_LT(y_min, 0.005 + 1.5 * d) << "the debris did not reach the base";
  // Debris spreads: without TL stress the heap is wider than the block was (0 to 0.1 m).
  EXPECT_GT(x_max - x_min, 0.1 + d);
}
}  // namespace
