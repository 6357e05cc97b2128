// The TL solid on ranks against one rank (docs/parallel.md): a cantilever plate, 1.0 m x 0.2 m
// at d = 0.02 m (500 particles, jittered), clamped over its first three columns, falling under gravity from
// rest, 1,500 steps (a quarter of its first bending period: the tip moves ~1 mm, the clamp yields
// in the Mohr–Coulomb variant). Every rank runs the whole plate on one rank as the reference; then
// the plate is bisected over the ranks, each rank steps its owned particles plus the ghosts within
// the kernel's support (GhostLayer), and every owned particle's x, v and Kirchhoff stress must
// equal the reference's, as must the kinetic energy and stable_dt over the ranks.
// Tolerances: round-off. The passes are the same; only the order in which a particle's neighbour
// terms are summed differs (the local set's cell order). The scale of that is measured in the same
// test: the plate with its particles in reverse order on one rank differs from the reference by
// 0.8e-12 to 1.5e-12 (x), 1.2e-10 to 1.5e-10 (v) and 1.2e-10 to 3e-10 (tau) of the largest values
// after 1,500 steps; the ranks must stay within 10 times that (measured 0.5 to 1.8 times), the
// kinetic energy within 1e-11 (measured 6e-14 to 1.4e-12). With P L left stale in the ghosts the
// differences are 5e-4 (x) to 2e-2 (tau).
// Contact: two blocks driven into each other across the cut between the ranks, with a wide halo
// and with a tight one (where stale contact fields show), and the stop when the motion outgrows
// the halo.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/constitutive/mohr_coulomb.hpp"
#include "geosph/solid/tl/tl_solid.hpp"
#include "ranks_support.hpp"

using namespace geosph;

namespace {

constexpr Real d = Real(0.02);
using ranks_test::gid_field;

/// Positions jittered by up to 0.15 d (ranks_support.hpp, jitter: a stale ghost field shows).
ParticleSet<2> plate() {
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0), Vec2(1, Real(0.2))}, Real(1000), 0, "plate"}}, d);
  auto fixed = ps.add<Index>(solid::field::fixed);
  ranks_test::number_particles(ps);
  ranks_test::jitter(ps, 11, 0.15, d);
  const auto X = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) fixed[i] = X[i](0) < 3 * d ? 3 : 0;
  return ps;
}

solid::SolidParams params() {
  solid::SolidParams p;
  p.spacing = d;
  p.gravity = Vec3(0, Real(-9.81), 0);
  return p;
}

/// Two blocks 0.2 m square, their facing particle columns 1.5 d apart (inside the kernel's
/// support: in contact from the start), the left one moving right at 1 m/s into the other, no
/// gravity: contact between bodies, across the cut that bisection puts between them.
ParticleSet<2> blocks(double speed = 1) {
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0), Vec2(Real(0.2), Real(0.2))}, Real(1000), 0, "left"},
                                {shapes::Box<2>{Vec2(Real(0.2 + 0.5 * d), 0), Vec2(Real(0.4 + 0.5 * d), Real(0.2))}, Real(1000), 1, "right"}},
                               d);
  ps.add<Index>(solid::field::fixed);
  ranks_test::number_particles(ps);
  ranks_test::jitter(ps, 13, 0.1, d);
  auto v = ps.get<Vec2>(geosph::field::velocity);
  const auto body = ps.get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) v[i] = body[i] == 0 ? Vec2(Real(speed), 0) : Vec2(0, 0);
  return ps;
}

/// A 3D cantilever block, 0.4 m x 0.1 m x 0.1 m at d = 0.02 m (500 particles, jittered by 0.15 d),
/// clamped over its first three layers, under gravity.
ParticleSet<3> block3d() {
  auto ps = generate_bodies<3>({{shapes::Box<3>{Vec3(0, 0, 0), Vec3(Real(0.4), Real(0.1), Real(0.1))}, Real(1000), 0, "block"}}, d);
  auto fixed = ps.add<Index>(solid::field::fixed);
  ranks_test::number_particles(ps);
  ranks_test::jitter(ps, 17, 0.15, d);
  const auto X = ps.get<Vec3>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) fixed[i] = X[i](0) < 3 * d ? 7 : 0;
  return ps;
}

solid::SolidParams no_gravity() {
  solid::SolidParams p = params();
  p.gravity = Vec3(0, 0, 0);
  return p;
}

/// `all` stepped `steps` times on one rank (every rank computes it) and on the ranks with a halo
/// reaching `reach` beyond each box.
template <int D, class Model>
void ranks_equal_one_rank(const ParticleSet<D>& all, const Model& model, const solid::SolidParams& sp, int steps, Real reach,
                          const char* label, bool openmp_on_ranks = false) {
  const auto comm = par::Communicator::world();
  const auto params = [&] { return sp; };

  std::unique_ptr<solid::SolidStepper<D>> ref = solid::make_tl_solid<D, exec::Serial>(all, model, params());
  const Real dt = ref->stable_dt(Real(0.3));
  for (int k = 0; k < steps; ++k) ref->step(dt);
  const ParticleSet<D> R = ref->host_copy();
  const double ke_ref = ref->kinetic_energy();

  // The round-off scale: the same plate with its particles in reverse order on one rank (every
  // neighbour sum in another order, nothing else changed).
  std::unique_ptr<solid::SolidStepper<D>> rev = solid::make_tl_solid<D, exec::Serial>(ranks_test::reversed_order(all), model, params());
  for (int k = 0; k < steps; ++k) rev->step(dt);
  const ParticleSet<D> Q = rev->host_copy();

  par::RankPart<D> part = par::split_over_ranks(comm, par::strided_share(comm, all), reach);
  const par::GhostLayer& halo = *part.halo;
  const ParticleSet<D>& local = part.local;
  std::unique_ptr<solid::SolidStepper<D>> solid = openmp_on_ranks ? solid::make_tl_solid<D, exec::OpenMP>(local, model, params())
                                                                   : solid::make_tl_solid<D, exec::Serial>(local, model, params());
  solid->set_halo(part.halo.get());
  EXPECT_EQ(solid->stable_dt(Real(0.3)), dt) << "stable_dt over the ranks";
  for (int k = 0; k < steps; ++k) solid->step(dt);
  const double ke = solid->kinetic_energy();

  const ParticleSet<D> H = solid->host_copy();
  const auto gid = H.template get<Index>(gid_field);
  const auto x = H.template get<Vec<D>>(geosph::field::position), xr = R.template get<Vec<D>>(geosph::field::position);
  const auto v = H.template get<Vec<D>>(geosph::field::velocity), vr = R.template get<Vec<D>>(geosph::field::velocity);
  const auto tau = H.template get<Mat<D>>(solid::field::kirchhoff_stress), taur = R.template get<Mat<D>>(solid::field::kirchhoff_stress);
  const auto X = R.template get<Vec<D>>(geosph::field::ref_position);
  const auto eps = R.template get<Real>(solid::field::plastic_strain);
  double u_max = 0, v_max = 0, tau_max = 0, eps_max = 0;
  for (Index i = 0; i < R.size(); ++i) {
    u_max = std::max(u_max, double((xr[i] - X[i]).norm()));
    v_max = std::max(v_max, double(vr[i].norm()));
    tau_max = std::max(tau_max, double(taur[i].cwiseAbs().maxCoeff()));
    eps_max = std::max(eps_max, double(eps[i]));
  }
  double rx = 0, rv = 0, rtau = 0;
  {
    const auto gq = Q.template get<Index>(gid_field);
    const auto xq = Q.template get<Vec<D>>(geosph::field::position), vq = Q.template get<Vec<D>>(geosph::field::velocity);
    const auto tq = Q.template get<Mat<D>>(solid::field::kirchhoff_stress);
    for (Index i = 0; i < Q.size(); ++i) {
      const Index g = gq[i];
      rx = std::max(rx, double((xq[i] - xr[g]).norm()));
      rv = std::max(rv, double((vq[i] - vr[g]).norm()));
      rtau = std::max(rtau, double((tq[i] - taur[g]).cwiseAbs().maxCoeff()));
    }
  }
  double dx = 0, dv = 0, dtau = 0;
  for (Index i = 0; i < halo.owned(); ++i) {
    const Index g = gid[i];
    dx = std::max(dx, double((x[i] - xr[g]).norm()));
    dv = std::max(dv, double((v[i] - vr[g]).norm()));
    dtau = std::max(dtau, double((tau[i] - taur[g]).cwiseAbs().maxCoeff()));
  }
  dx = comm.max(dx), dv = comm.max(dv), dtau = comm.max(dtau);
  if (comm.rank() == 0)
    std::printf("[ measured ] %s on %d ranks: %d steps; largest displacement %.3g m, speed %.3g m/s, |tau| %.3g Pa, eps_p %.3g; "
                "differences from one rank: x %.2e, v %.2e, tau %.2e (relative), kinetic energy %.2e; one rank in reverse order: x %.2e, v %.2e, tau %.2e\n",
                label, comm.size(), steps, u_max, v_max, tau_max, eps_max, dx / u_max, dv / v_max, dtau / tau_max,
                std::abs(ke - ke_ref) / ke_ref, rx / u_max, rv / v_max, rtau / tau_max);
  EXPECT_GT(u_max, 1e-4) << "the scene should move";
  // Round-off: no more than 10 times what the reordering gives, the energy to 1e-11.
  EXPECT_LE(dx, 10 * rx + 1e-14 * u_max);
  EXPECT_LE(dv, 10 * rv + 1e-14 * v_max);
  EXPECT_LE(dtau, 10 * rtau + 1e-14 * tau_max);
  EXPECT_LE(std::abs(ke - ke_ref), 1e-11 * ke_ref);
}

template <class Model>
void ranks_equal_one_rank(const Model& model, const char* label) {
  ranks_equal_one_rank(plate(), model, params(), 1500, CubicSpline<2>::from_spacing(d).radius(), label);
}

}  // namespace

TEST(SolidOnRanks, ElasticCantileverEqualsOneRank) {
  ranks_equal_one_rank(solid::ElasticOnly{solid::Elastic::from_E_nu(Real(1e8), Real(0.3))}, "elastic");
}

// Mohr–Coulomb with little cohesion: the clamp's corners yield, so the return mapping's state
// (B_e, eps_p) must follow its owners across the ranks too.
TEST(SolidOnRanks, MohrCoulombCantileverEqualsOneRank) {
  const Real phi = Real(30 * 3.14159265358979 / 180);
  ranks_equal_one_rank(solid::MohrCoulomb::make(solid::Elastic::from_E_nu(Real(1e8), Real(0.3)), Real(2e3), phi, Real(0)),
                       "Mohr-Coulomb");
}

// The ranks on the OpenMP space (threads within each rank; the suite runs one thread a rank).
TEST(SolidOnRanks, CollidingBlocksOnOpenMPEqualOneRank) {
  ranks_equal_one_rank(blocks(), solid::ElasticOnly{solid::Elastic::from_E_nu(Real(1e7), Real(0.3))}, no_gravity(), 600, Real(5) * d,
                       "colliding blocks, OpenMP ranks", true);
}

// 3D: the cantilever block, Mohr–Coulomb, 600 steps.
TEST(SolidOnRanks, MohrCoulombBlock3DEqualsOneRank) {
  const Real phi = Real(30 * 3.14159265358979 / 180);
  ranks_equal_one_rank(block3d(), solid::MohrCoulomb::make(solid::Elastic::from_E_nu(Real(1e8), Real(0.3)), Real(2e3), phi, Real(0)),
                       params(), 600, CubicSpline<3>::from_spacing(d).radius(), "Mohr-Coulomb block 3D");
}

// Contact across the ranks: the blocks meet at the cut between them; 600 steps (the left block
// runs ~1.5 d into the right one's reach, the impact wave crosses both). A halo of the kernel
// radius plus twice the largest displacement (here 5 d) covers every contact pair.
TEST(SolidOnRanks, CollidingBlocksEqualOneRank) {
  ranks_equal_one_rank(blocks(), solid::ElasticOnly{solid::Elastic::from_E_nu(Real(1e7), Real(0.3))}, no_gravity(), 600, Real(5) * d,
                       "colliding blocks");
}

// A halo just wider than the kernel (radius + 0.2 d) and a slow impact (0.1 m/s, 300 steps: the
// largest displacement stays below 0.1 d): the ghosts nearest the cut then have U sets cut by the
// halo, so what the force pass reads of them (collision stress, contact correction) must come
// from their owners.
TEST(SolidOnRanks, SlowImpactWithATightHaloEqualsOneRank) {
  ranks_equal_one_rank(blocks(0.1), solid::ElasticOnly{solid::Elastic::from_E_nu(Real(1e7), Real(0.3))}, no_gravity(), 300,
                       CubicSpline<2>::from_spacing(d).radius() + Real(0.2) * d, "slow impact, tight halo");
}

// With a halo of the kernel's radius alone the same run outgrows it and stops, on every rank,
// naming the reason (rebalance first: scene::RankedSolidScene).
TEST(SolidOnRanks, ContactPastTheHalosReachStops) {
  const auto comm = par::Communicator::world();
  auto part = par::split_over_ranks(comm, par::strided_share(comm, blocks()), CubicSpline<2>::from_spacing(d).radius());
  auto solid = solid::make_tl_solid<2, exec::Serial>(part.local, solid::ElasticOnly{solid::Elastic::from_E_nu(Real(1e7), Real(0.3))},
                                                     no_gravity());
  solid->set_halo(part.halo.get());
  const Real dt = solid->stable_dt(Real(0.3));
  std::string message;
  int steps = 0;
  try {
    for (; steps < 600; ++steps) solid->step(dt);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("since the halo was planned"), std::string::npos) << "after " << steps << " steps: " << message;
  EXPECT_EQ(comm.max(double(steps)), comm.min(double(steps))) << "the ranks stopped at different steps";
}

// A set whose particles have moved from X by more than the halo's margin cannot be given ranks:
// its T rows (reference neighbours) would be cut at the boxes. Refused on every rank.
TEST(SolidOnRanks, AHaloThatCannotHoldTheReferenceNeighboursIsRefused) {
  const auto comm = par::Communicator::world();
  auto all = plate();
  auto x = all.get<Vec2>(geosph::field::position);
  for (Index i = 0; i < all.size(); ++i) x[i](1) += Real(0.5) * d * Real(i % 2);  // every other particle moved by d / 2
  const Real radius = CubicSpline<2>::from_spacing(d).radius();
  const auto model = solid::ElasticOnly{solid::Elastic::from_E_nu(Real(1e8), Real(0.3))};
  auto tight = par::split_over_ranks(comm, par::strided_share(comm, all), radius + Real(0.5) * d);  // needs radius + d
  auto solid = solid::make_tl_solid<2, exec::Serial>(tight.local, model, params());
  EXPECT_THROW(solid->set_halo(tight.halo.get()), std::invalid_argument);
  auto wide = par::split_over_ranks(comm, par::strided_share(comm, all), radius + Real(1.1) * d);
  auto solid2 = solid::make_tl_solid<2, exec::Serial>(wide.local, model, params());
  EXPECT_NO_THROW(solid2->set_halo(wide.halo.get()));
}
