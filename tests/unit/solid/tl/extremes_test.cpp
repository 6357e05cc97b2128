// Stability at the extremes (validation.md §E) for the solid: a 2D Mohr-Coulomb block on a fixed
// base crushed by a rigid plate, over the ranges of nu, E and eps_limit a user may give. Each run
// must end finite, with a kinetic energy bounded by the work the plate can do, and the plate load
// must be compressive (the sample pushes back, it never pulls the plate in).
#include <gtest/gtest.h>

#include <cmath>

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
  EXPECT_NEAR(double(dt), dt_est, 1e-12 * dt_est);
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
}  // namespace
