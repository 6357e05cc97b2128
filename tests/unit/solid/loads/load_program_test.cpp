// Loads and tools driven by programs of time (solid/loads/load_program.hpp, the surface pressure
// pass of tl/detail/passes.hpp): the surface pressure is the ambient pressure's term, a column loaded on
// its top carries the load as the elastic solution says, a tool follows its velocity table, and a
// force-driven plate obeys Newton's law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph/core/math/tensor.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/loads/load_program.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"
#include "geosph_test/backends.hpp"
#include "geosph_test/vec.hpp"

using namespace geosph;
using namespace geosph::solid;
using geosph_test::vec;

namespace {

template <class Space>
class SolidLoads : public ::testing::Test {};
TYPED_TEST_SUITE(SolidLoads, geosph_test::HostSpaces, geosph_test::SpaceNames);

template <int D>
shapes::Box<D> box(const Vec<D>& lo, const Vec<D>& hi) {
  return {lo, hi};
}

/// The time loop of the solid with a load program (the coupled stepper without seepage: what
/// `geosph run` steps a dry case with).
template <int D, class Space>
std::unique_ptr<coupling::CoupledStepper<D>> loop_with(SolidStepper<D>& s, const LoadProgram<D>& loads) {
  auto loop = coupling::make_coupled_stepper<D, Space>(s, nullptr);
  loop->set_loads(loads);
  return loop;
}

// A body under its surface pressure everywhere is a body in a medium at that pressure: with the
// load region the whole body, the surface load is the ambient pressure's term of the internal
// force (P relative to -p_a I) and the two runs agree to round-off. The pressure compresses the
// block by about p / K, so agreement to 1e-9 of that is not an accident of a load that does nothing.
TYPED_TEST(SolidLoads, SurfacePressureOnTheWholeBodyIsTheAmbientPressure) {
  constexpr int D = 2;
  const double d = 0.01, p = 2e5;
  const Elastic el = Elastic::from_E_nu(Real(1e7), Real(0.3));
  auto ps = generate_bodies<D>({{box<D>(vec<D>(0, 0), vec<D>(0.1, 0.06)), Real(2000), 0, "block"}}, Real(d));
  auto ambient = make_tl_solid<D, TypeParam, ElasticOnly>(ps, {{ElasticOnly{el}, 0, Real(p)}}, SolidParams{Real(d)});
  auto loaded_ps = ps.copy_to(exec::MemorySpace::host);
  auto load = loaded_ps.template add<Index>(solid::field::surface_load);
  for (Index i = 0; i < loaded_ps.size(); ++i) load[i] = 0;
  auto loaded = make_tl_solid<D, TypeParam, ElasticOnly>(loaded_ps, {{ElasticOnly{el}, 0}}, SolidParams{Real(d)});
  ASSERT_EQ(loaded->surface_loads(), 1);
  LoadProgram<D> program;
  program.pressures.push_back(TimeTable::constant(Real(p)));
  auto loop = loop_with<D, TypeParam>(*loaded, program);
  const Real dt = ambient->stable_dt(Real(0.3));
  for (int n = 0; n < 300; ++n) {
    ambient->step(dt);
    loop->step(dt);
  }
  const auto a = ambient->host_copy(), b = loaded->host_copy();
  const auto xa = a.template get<Vec<D>>(geosph::field::position), xb = b.template get<Vec<D>>(geosph::field::position);
  const auto X = a.template get<Vec<D>>(geosph::field::ref_position);
  double diff = 0, moved = 0;
  for (Index i = 0; i < a.size(); ++i) {
    diff = std::max(diff, double((xa[i] - xb[i]).norm()));
    moved = std::max(moved, double((xa[i] - X[i]).norm()));
  }
  std::printf("largest displacement %.4g m, largest difference %.3g m\n", moved, diff);
  // The block was squeezed: its ends move by about (p / K) times its half length (0.05 m), 1.2e-3 m
  // at first; a tenth of that rules out a load that did nothing.
  EXPECT_GT(moved, 0.1 * p / double(el.K) * 0.05);
  EXPECT_LT(diff, 1e-9 * moved);
}

// A column on a fixed base between lateral rollers, loaded on its top by a pressure ramped over
// five periods of its first mode and then held: a constrained (oedometric) column, whose exact
// static state is sigma_yy = -q throughout and a top settlement q H / M (M = K + 4G/3, small
// strain: q / M = 1.5e-3 here; H is the length between the held base row and the top
// particle). The ramp leaves the column ringing at under 1% of the static
// state; the average over the last two periods is compared. Measured: settlement 0.8% and stress
// 0.7% from the exact values (the ringing's residue, the finite strain, the load spread over the
// top rows), the load's resultant -q W to 1e-5. Tolerances: 1.5% for the settlement and the
// stress, 0.5% for the resultant (a load on the wrong rows, or of the wrong size, is off by far more).
TYPED_TEST(SolidLoads, ColumnLoadedOnItsTopCarriesThePressure) {
  constexpr int D = 2;
  const double d = 0.005, W = 0.1, H = 0.2, rho = 2000, q = 2e4;
  const Elastic el = Elastic::from_E_nu(Real(1e7), Real(0.3));
  const double M = double(el.p_modulus());
  auto ps = generate_bodies<D>({{box<D>(vec<D>(0, 0), vec<D>(W, H)), Real(rho), 0, "column"}}, Real(d));
  auto fixed = ps.template add<Index>(solid::field::fixed);
  auto load = ps.template add<Index>(solid::field::surface_load);
  const auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  Index top = -1, mid = -1;
  for (Index i = 0; i < ps.size(); ++i) {
    if (X[i][0] < d || X[i][0] > W - d) fixed[i] |= 1;  // lateral rollers
    if (X[i][1] < d) fixed[i] |= 3;                     // fixed base
    load[i] = X[i][1] > H - 2.5 * d ? 0 : -1;             // the top three rows hold the loaded face
    if (top < 0 || (X[i] - vec<D>(W / 2, H)).norm() < (X[top] - vec<D>(W / 2, H)).norm()) top = i;
    if (mid < 0 || (X[i] - vec<D>(W / 2, H / 2)).norm() < (X[mid] - vec<D>(W / 2, H / 2)).norm()) mid = i;
  }
  auto s = make_tl_solid<D, TypeParam, ElasticOnly>(ps, {{ElasticOnly{el}, 0}}, SolidParams{Real(d)});
  const double c = std::sqrt(M / rho), period = 4 * H / c;
  LoadProgram<D> program;
  program.pressures.push_back(TimeTable::from({0.0, 5 * period}, {0.0, q}, true));
  auto loop = loop_with<D, TypeParam>(*s, program);
  const Real dt = s->stable_dt(Real(0.3));
  const int ramp = int(5 * period / double(dt)) + 1, hold = int(2 * period / double(dt));
  for (int n = 0; n < ramp; ++n) loop->step(dt);
  double u_top = 0, s_mid = 0, f_load = 0;
  for (int n = 0; n < hold; ++n) {
    loop->step(dt);
    const auto h = s->host_copy();
    const auto x = h.template get<Vec<D>>(geosph::field::position);
    const auto tau = h.template get<Mat<D>>(solid::field::kirchhoff_stress);
    const auto F = h.template get<Mat<D>>(solid::field::deformation_gradient);
    u_top += double(x[top][1] - X[top][1]);
    s_mid += double(tau[mid](1, 1)) / double(math::det<D>(Mat<D>(F[mid])));
    f_load += double(s->surface_load_force(0)[1]);
  }
  u_top /= hold;
  s_mid /= hold;
  f_load /= hold;
  // The base row (at y = d/2) is held; the top particle is at H - d/2: the strained length is H - d.
  const double u_exact = -q * (double(X[top][1]) - d / 2) / M;
  std::printf("top settlement %.5g m (q (H - d) / M = %.5g), sigma_yy at mid-height %.5g Pa (-q = %.5g), load resultant %.7g N/m (-q W = %.5g)\n",
              u_top, u_exact, s_mid, -q, f_load, -q * W);
  EXPECT_NEAR(u_top, u_exact, 0.015 * std::abs(u_exact));
  EXPECT_NEAR(s_mid, -q, 0.015 * q);
  EXPECT_NEAR(f_load, -q * W, 0.005 * q * W);
}

/// A sample and a tool far apart (no contact between them): the tool's motion is its program's.
template <int D>
ParticleSet<D> sample_and_tool(double d) {
  auto ps = generate_bodies<D>({{box<D>(vec<D>(0, 0), vec<D>(0.04, 0.04)), Real(2000), 0, "sample"},
                                {box<D>(vec<D>(0.5, 0), vec<D>(0.54, 0.02)), Real(7800), 1, "tool"}},
                               Real(d));
  auto kin = ps.template add<Index>(solid::field::kinematic);
  auto body = ps.template get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) kin[i] = body[i] == 1 ? Index(tool) : Index(deformable);
  return ps;
}

// A velocity ramp 0 -> v1 over [0, T1], then v1: with the table's corners on step boundaries the
// midpoint velocity of each step integrates it exactly, so the travel is v1 (t - T1/2) to
// round-off (1e-9 relative).
TYPED_TEST(SolidLoads, ToolFollowsItsVelocityTable) {
  constexpr int D = 2;
  const double d = 0.01;
  auto s = make_tl_solid<D, TypeParam, ElasticOnly>(sample_and_tool<D>(d), {{ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, 0}},
                                                    SolidParams{Real(d)});
  const Real dt = Real(1e-5);
  const double T1 = 200 * double(dt), v1 = -0.05;
  LoadProgram<D> program;
  ToolProgram<D> tp;
  tp.body = 1;
  tp.velocity[0] = TimeTable::constant(0);
  tp.velocity[1] = TimeTable::from({0.0, T1}, {0.0, v1}, true);
  program.tools.push_back(tp);
  auto loop = loop_with<D, TypeParam>(*s, program);
  for (int n = 0; n < 500; ++n) loop->step(dt);
  const double t = 500 * double(dt), expect = v1 * (t - T1 / 2);
  const Vec<D> u = s->body_displacement(1);
  std::printf("tool travel %.9g m, expected %.9g m\n", double(u[1]), expect);
  EXPECT_NEAR(double(u[1]), expect, 1e-9 * std::abs(expect));
  EXPECT_EQ(double(u[0]), 0.0);
}

// A force-driven tool without contact under gravity and an applied force F: symplectic Euler
// gives v_n = n a dt and x_n = a dt^2 n (n + 1) / 2 with a = g + F / M, exactly.
TYPED_TEST(SolidLoads, ForceDrivenToolObeysNewtonsLaw) {
  constexpr int D = 2;
  const double d = 0.01;
  auto s = make_tl_solid<D, TypeParam, ElasticOnly>(sample_and_tool<D>(d), {{ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, 0}},
                                                    SolidParams{Real(d)});
  const double M = s->body_mass(1), g = -9.81, F = 3 * 9.81 * M;  // net upwards: a = 2 g_abs
  LoadProgram<D> program;
  program.gravity = vec<D>(0, g);
  ToolProgram<D> tp;
  tp.body = 1;
  tp.force_driven = 2;  // y follows the forces, x prescribed (0)
  tp.velocity[0] = TimeTable::constant(0);
  tp.force[1] = TimeTable::constant(Real(F));
  program.tools.push_back(tp);
  auto loop = loop_with<D, TypeParam>(*s, program);
  const Real dt = Real(1e-4);
  const int n = 300;
  for (int k = 0; k < n; ++k) loop->step(dt);
  const double a = g + F / M, expect = a * double(dt) * double(dt) * n * (n + 1) / 2;
  const Vec<D> u = s->body_displacement(1);
  std::printf("plate rise %.9g m, expected %.9g m\n", double(u[1]), expect);
  EXPECT_NEAR(double(u[1]), expect, 1e-9 * std::abs(expect));
  EXPECT_NEAR(double(s->body_momentum(1)[1]), M * a * n * double(dt), 1e-9 * M * std::abs(a) * n * double(dt));
}

}  // namespace
