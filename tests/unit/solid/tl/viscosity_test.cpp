// Monaghan's artificial viscosity on the T pairs (tl/detail/passes.hpp viscous_pair_force): it damps a
// vibration, keeps momentum and angular momentum, and leaves rigid motion alone.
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
class ArtificialViscosityTest : public ::testing::Test {};
TYPED_TEST_SUITE(ArtificialViscosityTest, geosph_test::HostSpaces, geosph_test::SpaceNames);

constexpr double d = 0.005;

/// A free 0.2 x 0.05 m elastic bar (40 x 10 particles) in its first axial mode: v_x = v0 sin(pi
/// (x - L/2) / L) (the ends swing in opposition), or the velocity field `v_of` given.
template <class Space, class V>
std::unique_ptr<SolidStepper<2>> bar(Real alpha, Real beta, V v_of) {
  auto ps = generate_bodies<2>({{shapes::Box<2>{vec<2>(0, 0), vec<2>(0.2, 0.05)}, Real(2000), 0, "bar"}}, Real(d));
  auto v = ps.template get<Vec<2>>(geosph::field::velocity);
  const auto x = ps.template get<Vec<2>>(geosph::field::position);
  for (Index i = 0; i < ps.size(); ++i) v[i] = v_of(x[i]);
  SolidParams p{Real(d)};
  p.viscosity_alpha = alpha;
  p.viscosity_beta = beta;
  return make_tl_solid<2, Space, ElasticOnly>(ps, {{ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, 0}}, p);
}

Vec<2> axial_mode(const Vec<2>& x) { return vec<2>(0.1 * std::sin(3.14159265358979 * (x[0] - 0.1) / 0.2), 0); }

/// Total energy (kinetic + strain) is not tracked by the stepper; the kinetic energy's peaks are:
/// the largest kinetic energy over the last of `periods` periods of the axial mode.
template <class Space>
double last_peak_kinetic_energy(SolidStepper<2>& s, int periods) {
  const double c_bar = std::sqrt(1e7 / (1 - 0.09) / 2000);  // plane-strain bar speed E / (1 - nu^2)
  const double period = 2 * 0.2 / c_bar;
  const Real dt = s.stable_dt(Real(0.3));
  const int per = int(period / double(dt));
  double peak = 0;
  for (int n = 0; n < periods * per; ++n) {
    s.step(dt);
    if (n >= (periods - 1) * per) peak = std::max(peak, s.kinetic_energy());
  }
  return peak;
}

// Five periods of the bar's axial mode: without viscosity the kinetic energy's peak stays within
// 3% of the first (the scheme is symplectic; measured 0.998), with alpha = 1 it falls below 0.8 of
// it (measured below).
TYPED_TEST(ArtificialViscosityTest, DampsAVibration) {
  auto plain = bar<TypeParam>(0, 0, axial_mode);
  auto damped = bar<TypeParam>(1, 0, axial_mode);
  const double e0 = plain->kinetic_energy();
  const double e_plain = last_peak_kinetic_energy<TypeParam>(*plain, 5), e_damped = last_peak_kinetic_energy<TypeParam>(*damped, 5);
  std::printf("kinetic energy peak after 5 periods / initial: alpha = 0: %.4f, alpha = 1: %.4f\n", e_plain / e0, e_damped / e0);
  EXPECT_NEAR(e_plain / e0, 1.0, 0.03);
  EXPECT_LT(e_damped / e0, 0.8);
}

// The stored (Hencky) energy completes the balance of the free bar without viscosity or hourglass
// control: kinetic + strain energy stays within 2% of the initial kinetic energy over two periods,
// while the strain energy swings up to the total. The bound is symplectic Euler's: the velocity
// it carries is half a step off the positions, an O(omega dt) error in the sum, omega dt = 1.5%
// here (420 steps a period); measured 1.1%. A strain energy of the wrong form (a missing factor,
// the wrong modulus) breaks the balance by tens of percent.
TYPED_TEST(ArtificialViscosityTest, StrainEnergyCompletesTheEnergyBalance) {
  auto ps = generate_bodies<2>({{shapes::Box<2>{vec<2>(0, 0), vec<2>(0.2, 0.05)}, Real(2000), 0, "bar"}}, Real(d));
  auto v = ps.template get<Vec<2>>(geosph::field::velocity);
  const auto x = ps.template get<Vec<2>>(geosph::field::position);
  for (Index i = 0; i < ps.size(); ++i) v[i] = axial_mode(x[i]);
  SolidParams p{Real(d)};
  p.hourglass = 0;
  auto s = make_tl_solid<2, TypeParam, ElasticOnly>(ps, {{ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, 0}}, p);
  const double e0 = s->kinetic_energy();
  EXPECT_LT(s->strain_energy(), 1e-20 * e0);  // unstrained: zero to the eigen-decomposition's round-off
  const Real dt = s->stable_dt(Real(0.3));
  const double period = 2 * 0.2 / std::sqrt(1e7 / (1 - 0.09) / 2000);
  double worst = 0, se_max = 0;
  for (int n = 0; n < int(2 * period / double(dt)); ++n) {
    s->step(dt);
    const double se = s->strain_energy();
    se_max = std::max(se_max, se);
    worst = std::max(worst, std::abs(s->kinetic_energy() + se - e0) / e0);
  }
  std::printf("energy balance: largest |KE + SE - E0| / E0 = %.3g, largest SE / E0 = %.4f\n", worst, se_max / e0);
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(se_max / e0, 0.9);
}

// Random velocities, strong viscosity (alpha = 2, beta = 2): momentum and angular momentum about the
// origin are kept to round-off (1e-12 of their scale) over 200 steps.
TYPED_TEST(ArtificialViscosityTest, KeepsMomentumAndAngularMomentum) {
  unsigned seed = 7;
  auto rnd = [&]() { seed = seed * 1103515245u + 12345u; return double((seed >> 8) & 0xffff) / 65535.0 - 0.5; };
  auto s = bar<TypeParam>(2, 2, [&](const Vec<2>&) { return vec<2>(0.2 * rnd(), 0.2 * rnd()); });
  auto moments = [&](double& px, double& py, double& L) {
    const auto h = s->host_copy();
    const auto x = h.template get<Vec<2>>(geosph::field::position);
    const auto v = h.template get<Vec<2>>(geosph::field::velocity);
    const auto m = h.template get<Real>(geosph::field::mass);
    px = py = L = 0;
    for (Index i = 0; i < h.size(); ++i) {
      px += double(m[i] * v[i][0]);
      py += double(m[i] * v[i][1]);
      L += double(m[i] * (x[i][0] * v[i][1] - x[i][1] * v[i][0]));
    }
  };
  double px0, py0, L0, px1, py1, L1;
  moments(px0, py0, L0);
  const Real dt = s->stable_dt(Real(0.3));
  for (int n = 0; n < 200; ++n) s->step(dt);
  moments(px1, py1, L1);
  const double scale = 2000 * 0.2 * 0.05 * 0.1;  // mass times a speed
  EXPECT_NEAR(px1, px0, 1e-12 * scale);
  EXPECT_NEAR(py1, py0, 1e-12 * scale);
  EXPECT_NEAR(L1, L0, 1e-12 * scale * 0.2);
}

// A rigid rotation (v = omega x (x - c)) and a translation keep their kinetic energy with viscosity
// on: v_ij . x_ij = 0 for every pair, so no viscous force acts (the rotation's own centrifugal
// stretch is elastic; measured over 100 steps, KE within 1e-6 of its start).
TYPED_TEST(ArtificialViscosityTest, LeavesRigidMotionAlone) {
  auto moving = bar<TypeParam>(1, 1, [](const Vec<2>&) { return vec<2>(0.3, -0.2); });
  auto turning = bar<TypeParam>(1, 1, [](const Vec<2>& x) { return vec<2>(-0.5 * (x[1] - 0.025), 0.5 * (x[0] - 0.1)); });
  const double k_move = moving->kinetic_energy(), k_turn = turning->kinetic_energy();
  const Real dt = moving->stable_dt(Real(0.3));
  for (int n = 0; n < 100; ++n) {
    moving->step(dt);
    turning->step(dt);
  }
  std::printf("KE after / before: translation %.12f, rotation %.9f\n", moving->kinetic_energy() / k_move,
              turning->kinetic_energy() / k_turn);
  EXPECT_NEAR(moving->kinetic_energy() / k_move, 1.0, 1e-12);
  EXPECT_NEAR(turning->kinetic_energy() / k_turn, 1.0, 1e-6);
}

}  // namespace
