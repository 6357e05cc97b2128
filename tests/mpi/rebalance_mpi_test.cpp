// Rebalancing on ranks (scene::RankedSolidScene, docs/parallel.md "Cases on ranks"): a case file
// of a block thrown at 3 m/s against a resting one (2D, d = 0.01 m, 2 x 100 particles, elastic,
// no gravity), 900 steps: the thrown block travels 5 cm, 5 spacings, through the boxes (23 rebalances,
// measured). The halo
// reaches only the kernel radius + 1 d, so the run must rebalance (bisect by the current
// positions, migrate, rebuild) whenever the motion has used half its margin; without that it
// would stop at the U-set guard. Every particle's x and v at the end, and the kinetic energy, must
// equal the one-rank run's within 10 times the round-off of the same run with the particles in
// reverse order on one rank, every particle present once, the mass the same.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include <unistd.h>

#include "geosph/core/config/document.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/scene/case_spec.hpp"
#include "geosph/scene/particles.hpp"
#include "geosph/scene/ranks.hpp"
#include "geosph/scene/solid_scene.hpp"
#include "ranks_support.hpp"

using namespace geosph;

namespace {

using ranks_test::gid_field;

const char* kImpact = R"([case]
name = "impact-on-ranks"
dimension = 2
[particles]
spacing = 0.01
[[materials]]
name = "block"
model = "elastic"
E = 1e7
nu = 0.3
[solid]
gravity = [0.0, 0.0]
[[bodies]]
name = "thrown"
density = 1000
material = "block"
velocity = [3.0, 0.0]
shape = { type = "box", min = [0.0, 0.0], max = [0.1, 0.1] }
[[bodies]]
name = "resting"
density = 1000
material = "block"
shape = { type = "box", min = [0.115, 0.02], max = [0.215, 0.12] }
[time]
steps = 900
)";

scene::CaseSpec impact_spec(int rank) {
  const auto file = std::filesystem::temp_directory_path() / ("geosph-impact-" + std::to_string(::getpid()) + "-" + std::to_string(rank) + ".toml");
  std::ofstream(file) << kImpact;
  auto spec = scene::read_case(config::Document::load(file, {}));
  std::filesystem::remove(file);
  return spec;
}

}  // namespace

TEST(RanksRebalance, AThrownBlockCrossingTheBoxesEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto spec = impact_spec(comm.rank());
  ParticleSet<2> all = scene::generate_particles<2>(spec);
  ranks_test::number_particles(all);
  const int steps = 900;

  ParticleSet<2> all_copy = all.to_host();
  auto one = scene::make_solid_scene<2>(spec, all_copy, exec::Backend::serial);
  const Real dt = Real(0.9) * one.solid.stable_dt;
  for (int k = 0; k < steps; ++k) one.step(dt);
  const ParticleSet<2> R = one.solid.stepper->host_copy();
  const double ke_ref = one.solid.stepper->kinetic_energy();

  ParticleSet<2> rev_set = ranks_test::reversed_order(all);
  auto rev = scene::make_solid_scene<2>(spec, rev_set, exec::Backend::serial);
  for (int k = 0; k < steps; ++k) rev.step(dt);
  const ParticleSet<2> Q = rev.solid.stepper->host_copy();

  const Real d = Real(0.01);
  const Real radius = CubicSpline<2>::from_spacing(d).radius();
  scene::RankedSolidScene<2> ranks(comm, spec, par::strided_share(comm, all), radius + d, exec::Backend::serial);
  for (int k = 0; k < steps; ++k) ranks.step(dt);
  const double ke = ranks.stepper().kinetic_energy();
  const ParticleSet<2> H = ranks.owned();

  // Scales and the round-off of reordering.
  const auto xr = R.get<Vec2>(geosph::field::position), vr = R.get<Vec2>(geosph::field::velocity);
  const auto X = R.get<Vec2>(geosph::field::ref_position);
  double u_max = 0, v_max = 0;
  for (Index i = 0; i < R.size(); ++i)
    u_max = std::max(u_max, double((xr[i] - X[i]).norm())), v_max = std::max(v_max, double(vr[i].norm()));
  const auto gq = Q.get<Index>(gid_field);
  const auto xq = Q.get<Vec2>(geosph::field::position), vq = Q.get<Vec2>(geosph::field::velocity);
  double rx = 0, rv = 0;
  for (Index i = 0; i < Q.size(); ++i)
    rx = std::max(rx, double((xq[i] - xr[gq[i]]).norm())), rv = std::max(rv, double((vq[i] - vr[gq[i]]).norm()));

  const auto g = H.get<Index>(gid_field);
  const auto x = H.get<Vec2>(geosph::field::position), v = H.get<Vec2>(geosph::field::velocity);
  const auto m = H.get<Real>(geosph::field::mass);
  double dx = 0, dv = 0, mass = 0;
  for (Index i = 0; i < H.size(); ++i) {
    dx = std::max(dx, double((x[i] - xr[g[i]]).norm()));
    dv = std::max(dv, double((v[i] - vr[g[i]]).norm()));
    mass += double(m[i]);
  }
  dx = comm.max(dx), dv = comm.max(dv), mass = comm.sum(mass);
  double mass_ref = 0;
  {
    const auto mr = R.get<Real>(geosph::field::mass);
    for (Index i = 0; i < R.size(); ++i) mass_ref += double(mr[i]);
  }
  const std::int64_t count = comm.sum(std::int64_t(H.size()));
  if (comm.rank() == 0)
    std::printf("[ measured ] thrown block on %d ranks: %d steps, %d rebalances; largest displacement %.3g m (%.1f d); differences from one "
                "rank: x %.2e, v %.2e (of the largest), kinetic energy %.2e; reverse order: x %.2e, v %.2e\n",
                comm.size(), steps, ranks.rebalances(), u_max, u_max / double(d), dx / u_max, dv / v_max,
                std::abs(ke - ke_ref) / ke_ref, rx / u_max, rv / v_max);
  EXPECT_GT(u_max, 4 * double(d)) << "the block should cross several spacings";
  if (comm.size() > 1) {
    EXPECT_GT(ranks.rebalances(), 2) << "the motion should have needed rebalancing";
  }
  EXPECT_EQ(count, std::int64_t(all.size()));
  EXPECT_NEAR(mass, mass_ref, 1e-12 * mass_ref);
  EXPECT_LE(dx, 10 * rx + 1e-14 * u_max);
  EXPECT_LE(dv, 10 * rv + 1e-14 * v_max);
  EXPECT_LE(std::abs(ke - ke_ref), 1e-11 * ke_ref);

  // The gathered set (the program's output, gather_on_root): after the rebalances, rank 0 holds
  // every particle once, in the order of their global ids, with the owners' values bit for bit
  // (a migration copies); the other ranks hold none.
  const ParticleSet<2> G = ranks.gather_on_root();
  if (comm.rank() == 0) {
    ASSERT_EQ(G.size(), all.size());
    const auto gg = G.get<Index>(gid_field);
    const auto xg = G.get<Vec2>(geosph::field::position);
    double dg = 0;
    for (Index i = 0; i < G.size(); ++i) {
      EXPECT_EQ(gg[i], i) << "the gathered set in global-id order";
      dg = std::max(dg, double((xg[i] - xr[i]).norm()));
    }
    EXPECT_LE(dg, 10 * rx + 1e-14 * u_max) << "the gathered positions are the ranks' own";
  } else {
    EXPECT_EQ(G.size(), 0);
  }
  // each rank's owned particles in the gathered set, bit for bit, found by owned_index
  const std::int64_t n_all = all.size();
  std::vector<double> xs(std::size_t(2 * n_all), 0.0);
  for (Index i = 0; i < H.size(); ++i) {
    EXPECT_EQ(ranks.owned_index(g[i]), i);
    EXPECT_EQ(ranks.global_id(i), g[i]);
    for (int k = 0; k < 2; ++k) xs[std::size_t(2 * g[i] + k)] = double(x[i][k]);
  }
  xs = comm.sum(xs);
  if (comm.rank() == 0) {
    const auto xg = G.get<Vec2>(geosph::field::position);
    for (Index i = 0; i < G.size(); ++i)
      for (int k = 0; k < 2; ++k) EXPECT_EQ(double(xg[i][k]), xs[std::size_t(2 * i + k)]) << "particle " << i;
  }
}
