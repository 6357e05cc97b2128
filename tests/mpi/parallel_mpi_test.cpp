// The decomposition module on 1, 2 and 4 ranks (ctest parallel_mpi_n1/_n2/_n4, label `mpi`):
// recursive bisection, migration and ghosts checked against the one set every rank can build
// itself. The scene: a plate with a round hole (2D, 2,228 particles; 3D, a slab of 11,140),
// positions jittered by up to 0.2 d so that no two share a coordinate; every particle carries its
// global id `gid` and fields that are functions of it. Rank r starts with the ids r, r + P, ...
// (scattered over the plate, as after reading a file in chunks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "geosph/core/kernel/summation.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "ranks_support.hpp"

using namespace geosph;

namespace {

using ranks_test::gid_field;
constexpr Real d = Real(0.02);

/// The whole scene, the same on every rank.
template <int D>
ParticleSet<D> global_set() {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Constant(Real(0.1));
  hi[0] = Real(1.2), hi[1] = Real(0.8);
  auto ps = generate_bodies<D>({{shapes::Box<D>{lo, hi}, Real(2000), 0, "plate"}}, d);
  // drop a round hole (centre (0.4, 0.4), radius 0.15) and jitter
  const auto x0 = ps.template get<Vec<D>>(field::position);
  std::vector<Index> keep;
  for (Index i = 0; i < ps.size(); ++i)
    if (std::hypot(double(x0[i][0]) - 0.4, double(x0[i][1]) - 0.4) > 0.15) keep.push_back(i);
  auto out = select_particles(ps, keep);
  ranks_test::jitter(out, 7, 0.2, d);
  ranks_test::number_particles(out);
  auto v = out.template get<Vec<D>>(field::velocity);
  auto m = out.template get<Real>(field::mass);
  auto F = out.template add<Mat<D>>("F");
  for (Index i = 0; i < out.size(); ++i) {
    m[i] *= Real(1 + 0.001 * (i % 7));  // masses differ: sums see each particle once
    for (int k = 0; k < D; ++k) v[i][k] = Real(i * 0.5 + k);
    F[i] = Mat<D>::Identity() * Real(1 + i * 1e-4);
  }
  return out;
}

/// This rank's starting share: ids rank, rank + P, ...
template <int D>
ParticleSet<D> starting_share(const par::Communicator& comm, const ParticleSet<D>& all) {
  return par::strided_share(comm, all);
}

template <int D>
std::vector<Vec<D>> positions(const ParticleSet<D>& ps) {
  const auto x = ps.template get<Vec<D>>(field::position);
  return std::vector<Vec<D>>(x.data(), x.data() + x.size());
}

/// Every rank's gids, gathered on every rank (sorted).
template <int D>
std::vector<Index> all_gids(const par::Communicator& comm, const ParticleSet<D>& ps) {
  const auto g = ps.template get<Index>(gid_field);
  const std::vector<std::int64_t> all = par::all_gather_values(comm, std::vector<std::int64_t>(g.data(), g.data() + ps.size()));
  std::vector<Index> out(all.begin(), all.end());
  std::sort(out.begin(), out.end());
  return out;
}

/// Each particle of `ps` (first `count`) equals the scene's particle of its gid in every field,
/// bit for bit; returns the number that differ.
template <int D>
int differing_particles(const ParticleSet<D>& ps, const ParticleSet<D>& all, Index count) {
  const auto g = ps.template get<Index>(gid_field);
  int bad = 0;
  for (Index i = 0; i < count; ++i) {
    bool same = true;
    for (const auto& f : all.fields()) {
      const std::size_t b = std::size_t(f.components) * (f.type == FieldType::real ? sizeof(Real) : sizeof(Index));
      const char* a = f.type == FieldType::real ? reinterpret_cast<const char*>(ps.raw(f.name).reals.data())
                                                : reinterpret_cast<const char*>(ps.raw(f.name).indices.data());
      const char* e = f.type == FieldType::real ? reinterpret_cast<const char*>(all.raw(f.name).reals.data())
                                                : reinterpret_cast<const char*>(all.raw(f.name).indices.data());
      same = same && std::memcmp(a + std::size_t(i) * b, e + std::size_t(g[i]) * b, b) == 0;
    }
    bad += same ? 0 : 1;
  }
  return bad;
}

template <int D>
void bisection_balances_and_tiles_space() {
  const auto comm = par::Communicator::world();
  const auto all = global_set<D>();
  const auto share = starting_share(comm, all);
  const auto dec = par::Decomposition<D>::bisect(comm, positions(share));
  ASSERT_EQ(dec.ranks(), comm.size());
  std::vector<Index> count(std::size_t(comm.size()), 0);
  const auto x = all.template get<Vec<D>>(field::position);
  int outside = 0, twice = 0;
  for (Index i = 0; i < all.size(); ++i) {
    const int o = dec.owner(x[i]);
    ASSERT_GE(o, 0);
    ASSERT_LT(o, comm.size());
    ++count[std::size_t(o)];
    int holders = 0;
    for (int r = 0; r < comm.size(); ++r) holders += dec.box(r).contains(x[i]) ? 1 : 0;
    outside += dec.box(o).contains(x[i]) ? 0 : 1;
    twice += holders > 1 ? 1 : 0;
  }
  EXPECT_EQ(outside, 0) << "particles outside their owner's box";
  EXPECT_EQ(twice, 0) << "particles inside two boxes";
  // No two particles share a coordinate (jitter), so each cut can split at the exact share; the
  // share of a group is N n_group / P, fractional by at most 1/2 at each of the log2 P levels.
  const int levels = int(std::ceil(std::log2(double(comm.size()))));
  if (comm.rank() == 0) {
    std::printf("[ measured ] %dD: %d particles on %d ranks, owned:", D, int(all.size()), comm.size());
    for (auto c : count) std::printf(" %d", int(c));
    std::printf("\n");
  }
  for (int r = 0; r < comm.size(); ++r)
    EXPECT_LE(std::abs(double(count[std::size_t(r)]) - double(all.size()) / comm.size()), 0.5 * levels + 1e-9)
        << "rank " << r << " owns " << count[std::size_t(r)] << " of " << all.size();
}

template <int D>
void migration_delivers_every_particle_once() {
  const auto comm = par::Communicator::world();
  const auto all = global_set<D>();
  const auto share = starting_share(comm, all);
  const auto dec = par::Decomposition<D>::bisect(comm, positions(share));
  const auto mine = par::migrate_to_owners(comm, share, dec);
  const auto x = mine.template get<Vec<D>>(field::position);
  int foreign = 0;
  for (Index i = 0; i < mine.size(); ++i) foreign += dec.owner(x[i]) == comm.rank() ? 0 : 1;
  EXPECT_EQ(foreign, 0) << "particles on a rank that does not own their position";
  const auto gids = all_gids(comm, mine);
  std::vector<Index> want(std::size_t(all.size()));
  std::iota(want.begin(), want.end(), Index(0));
  EXPECT_EQ(gids, want) << "some particle lost or duplicated";
  EXPECT_EQ(differing_particles(mine, all, mine.size()), 0) << "fields changed in transit";
  EXPECT_EQ(comm.sum(std::int64_t(mine.size())), std::int64_t(all.size()));
}

template <int D>
void crossing_boundaries_at_speed_loses_nothing() {
  // The whole plate turned by 40 degrees about (0.6, 0.4) and moved by (0.3, -0.2): most
  // particles leave their box, many cross several; migrated with the old decomposition, then
  // rebalanced (bisected again from the new positions) and migrated again.
  const auto comm = par::Communicator::world();
  const auto all = global_set<D>();
  auto share = starting_share(comm, all);
  const auto dec = par::Decomposition<D>::bisect(comm, positions(share));
  auto mine = par::migrate_to_owners(comm, share, dec);
  const double mass0 = [&] {
    const auto m = all.template get<Real>(field::mass);
    double s = 0;
    for (Index i = 0; i < all.size(); ++i) s += double(m[i]);
    return s;
  }();
  auto x = mine.template get<Vec<D>>(field::position);
  const double c = std::cos(0.698131700798), s = std::sin(0.698131700798);
  for (Index i = 0; i < mine.size(); ++i) {
    const double a = double(x[i][0]) - 0.6, b = double(x[i][1]) - 0.4;
    x[i][0] = Real(0.6 + c * a - s * b + 0.3), x[i][1] = Real(0.4 + s * a + c * b - 0.2);
  }
  std::int64_t moved = 0;
  for (Index i = 0; i < mine.size(); ++i) moved += dec.owner(x[i]) == comm.rank() ? 0 : 1;
  moved = comm.sum(moved);
  if (comm.size() > 1) {
    EXPECT_GT(moved, std::int64_t(all.size()) / 4) << "the motion should move many particles";
  }
  for (int pass = 0; pass < 2; ++pass) {
    const auto d2 = pass == 0 ? dec : par::Decomposition<D>::bisect(comm, positions(mine));
    mine = par::migrate_to_owners(comm, mine, d2);
    const auto xm = mine.template get<Vec<D>>(field::position);
    int foreign = 0;
    for (Index i = 0; i < mine.size(); ++i) foreign += d2.owner(xm[i]) == comm.rank() ? 0 : 1;
    EXPECT_EQ(foreign, 0) << "pass " << pass;
    std::vector<Index> want(std::size_t(all.size()));
    std::iota(want.begin(), want.end(), Index(0));
    EXPECT_EQ(all_gids(comm, mine), want) << "pass " << pass << ": some particle lost or duplicated";
    const auto m = mine.template get<Real>(field::mass);
    double sm = 0;
    for (Index i = 0; i < mine.size(); ++i) sm += double(m[i]);
    // the same masses summed in another order: round-off, ~N ulp
    EXPECT_NEAR(comm.sum(sm), mass0, 1e-12 * mass0) << "pass " << pass;
    if (pass == 1) {
      const double share_now = double(mine.size()), fair = double(all.size()) / comm.size();
      const int levels = int(std::ceil(std::log2(double(comm.size()))));
      EXPECT_LE(std::abs(share_now - fair), 0.5 * levels + 1e-9) << "rebalanced share of rank " << comm.rank();
    }
  }
}

template <int D>
void ghosts_complete_every_neighbourhood() {
  const auto comm = par::Communicator::world();
  const auto all = global_set<D>();
  const auto share = starting_share(comm, all);
  const auto dec = par::Decomposition<D>::bisect(comm, positions(share));
  const auto mine = par::migrate_to_owners(comm, share, dec);
  const Real radius = default_radius_factor * d;  // the solid's kernel support, 1.99 d
  const auto plan = par::plan_halo(comm, dec, mine, radius);
  auto local = par::with_ghosts(comm, mine, plan);
  ASSERT_EQ(local.size(), plan.owned + plan.ghosts);
  EXPECT_EQ(differing_particles(local, all, local.size()), 0) << "owned or ghost fields differ from the scene";
  if (comm.size() > 1) {
    EXPECT_GT(comm.sum(std::int64_t(plan.ghosts)), 0);
  }

  // Neighbour lists: of the local set (owned + ghosts) and of the whole scene.
  auto neighbours = [&](const ParticleSet<D>& ps, nbr::NeighbourList& list) {
    nbr::CellList<D> cells;
    const auto xv = ps.template get<Vec<D>>(field::position);
    nbr::build_cell_list<D>(exec::Serial{}, xv, radius, cells);
    nbr::build_neighbour_list<D>(exec::Serial{}, xv, radius, nbr::AllPairs{}, cells, list);
  };
  nbr::NeighbourList lloc, lall;
  neighbours(local, lloc);
  neighbours(all, lall);
  const auto gl = local.template get<Index>(gid_field);
  const auto off_l = lloc.offsets_view(), idx_l = lloc.indices_view();
  const auto off_a = lall.offsets_view(), idx_a = lall.indices_view();
  const DensitySummation<D> rho_l{local.template get<Vec<D>>(field::position), local.template get<Real>(field::mass),
                                  CubicSpline<D>(radius)};
  const DensitySummation<D> rho_a{all.template get<Vec<D>>(field::position), all.template get<Real>(field::mass),
                                  CubicSpline<D>(radius)};
  int incomplete = 0;
  double rho_err = 0;
  for (Index i = 0; i < plan.owned; ++i) {
    const Index g = gl[i];
    std::set<Index> have, want;
    for (Index k = off_l[i]; k < off_l[i + 1]; ++k) have.insert(gl[idx_l[k]]);
    for (Index k = off_a[g]; k < off_a[g + 1]; ++k) want.insert(idx_a[k]);
    incomplete += have == want ? 0 : 1;
    const double a = double(rho_l(i, idx_l.data(), off_l[i], off_l[i + 1]));
    const double b = double(rho_a(g, idx_a.data(), off_a[g], off_a[g + 1]));
    rho_err = std::max(rho_err, std::abs(a - b) / b);
  }
  EXPECT_EQ(incomplete, 0) << "owned particles whose neighbourhood lacks a particle of another rank";
  // The same terms summed in another order: a few ulp of the ~20-term sum.
  EXPECT_LE(rho_err, 1e-14) << "kernel-summation density against the one-rank value";

  // Owners change their values; a refresh brings them to the ghosts, and only the named field.
  auto v = local.template get<Vec<D>>(field::velocity);
  auto m = local.template get<Real>(field::mass);
  for (Index i = 0; i < plan.owned; ++i) v[i] = Vec<D>::Constant(Real(-3.0 * gl[i])), m[i] = Real(-1);
  par::refresh_ghosts(comm, local, plan, {field::velocity});
  int stale = 0, touched = 0;
  const auto m_all = all.template get<Real>(field::mass);
  for (Index i = plan.owned; i < local.size(); ++i) {
    stale += v[i] == Vec<D>::Constant(Real(-3.0 * gl[i])) ? 0 : 1;
    touched += m[i] == m_all[gl[i]] ? 0 : 1;
  }
  EXPECT_EQ(stale, 0) << "ghosts without their owner's new velocity";
  EXPECT_EQ(touched, 0) << "a field not named in the refresh changed";

  // The drivers' halo (par::GhostLayer) sends several arrays as one exchange (refresh_many, a
  // rank's message holding its ghosts' elements of each array in turn): every ghost gets its
  // owner's new values of each, from whichever rank owns it.
  par::GhostLayer layer(comm, plan);
  std::vector<Index> tag(std::size_t(local.size()), Index(-1));
  for (Index i = 0; i < plan.owned; ++i) {
    v[i] = Vec<D>::Constant(Real(5.0 * gl[i] + 1));
    tag[std::size_t(i)] = 7 * gl[i] + 3;
  }
  layer.refresh_many({{v.data(), sizeof(Vec<D>)}, {tag.data(), sizeof(Index)}}, exec::MemorySpace::host);
  int wrong = 0;
  for (Index i = plan.owned; i < local.size(); ++i)
    wrong += (v[i] == Vec<D>::Constant(Real(5.0 * gl[i] + 1)) && tag[std::size_t(i)] == 7 * gl[i] + 3) ? 0 : 1;
  EXPECT_EQ(wrong, 0) << "ghosts without their owner's values after one refresh_many";
}

}  // namespace

TEST(ParallelDecomposition, BisectionBalancesAndTilesSpace2D) { bisection_balances_and_tiles_space<2>(); }
TEST(ParallelDecomposition, BisectionBalancesAndTilesSpace3D) { bisection_balances_and_tiles_space<3>(); }
TEST(ParallelMigration, DeliversEveryParticleOnceWithItsFields2D) { migration_delivers_every_particle_once<2>(); }
TEST(ParallelMigration, DeliversEveryParticleOnceWithItsFields3D) { migration_delivers_every_particle_once<3>(); }
TEST(ParallelMigration, ParticlesCrossingBoundariesAtSpeedLoseNothing) { crossing_boundaries_at_speed_loses_nothing<2>(); }
TEST(ParallelHalo, GhostsCompleteEveryNeighbourhoodAndGiveTheOneRankDensity2D) { ghosts_complete_every_neighbourhood<2>(); }
TEST(ParallelHalo, GhostsCompleteEveryNeighbourhoodAndGiveTheOneRankDensity3D) { ghosts_complete_every_neighbourhood<3>(); }

// Bad input on every rank is refused on every rank (before any rank waits in a collective).
TEST(ParallelMigration, ADestinationOutsideTheRanksIsRefused) {
  const auto comm = par::Communicator::world();
  const auto share = starting_share(comm, global_set<2>());
  EXPECT_THROW(par::migrate(comm, share, std::vector<int>(std::size_t(share.size()), comm.size())), std::invalid_argument);
  EXPECT_THROW(par::migrate(comm, share, std::vector<int>(std::size_t(share.size()) + 1, 0)), std::invalid_argument);
}
