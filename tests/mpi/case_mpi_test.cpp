// Case files on ranks (docs/parallel.md). The coarse Brazilian disc (cases/brazilian/
// disc-2d-coarse.toml, d = 1 mm, 1,960 disc and plate particles; Rankine, damage, contact with the
// plates, tools driven by their velocity programs), its plates closing at 1 m/s instead of 0.1 so
// that the peak comes within 1,050 steps (the comparison is of ranks with one rank, not of the
// physics), read and built by the scene module as the program does; the particle set split over
// the ranks with a halo of 5 d; the scene's stepper and time loop run on each rank's owned
// particles plus ghosts. The plates' load history (every 20 steps) up to the peak must equal the
// one-rank run's.
// Tolerance: round-off, scaled by what the disc with its particles in reverse order gives on one
// rank (the same run, every neighbour sum in another order): 10 times its largest difference in
// the load history before the peak, relative to the peak load, and the same for the peak load.
// Past the peak the crack's path amplifies round-off (a particle damaging one step earlier), so
// only the loading up to the peak is compared.
// The triaxial CI slice (cases/triaxial/slice-2d-ci.toml: 1,250 particles, Mohr–Coulomb at
// 100 kPa ambient pressure, initial stress, contact with yield, fragments detaching, cap and base
// tools) likewise: the cap's load over its first 3,000 steps (eps_a = 1.2%, on the way to the
// peak at 2-4%).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "geosph/core/config/document.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/scene/case_spec.hpp"
#include "geosph/scene/particles.hpp"
#include "geosph/scene/ranks.hpp"
#include "geosph/scene/solid_scene.hpp"
#include "geosph_test/case_driver.hpp"

using namespace geosph;

namespace {

constexpr const char* gid_field = "gid";

scene::CaseSpec disc_spec() {
  const auto file = geosph_test::source_dir / "cases" / "brazilian" / "disc-2d-coarse.toml";
  return scene::read_case(config::Document::load(file, {"bodies[1].velocity=[0.0,-0.5]", "bodies[2].velocity=[0.0,0.5]"}));
}

/// The plates' mean load P = (f_top - f_bottom) / 2 every 20 steps, for `steps` steps of dt.
std::vector<double> load_history(scene::SolidScene<2>& s, Real dt, int steps) {
  const Index top = s.tool("top_plate"), bottom = s.tool("bottom_plate");
  std::vector<double> P;
  for (int n = 1; n <= steps; ++n) {
    s.step(dt);
    if (n % 20) continue;
    P.push_back(0.5 * (double(s.body_force(top)[1]) - double(s.body_force(bottom)[1])));
  }
  return P;
}

/// Largest difference over the samples up to the peak of `ref` (inclusive); the peak's index.
double difference_to_peak(const std::vector<double>& a, const std::vector<double>& ref, std::size_t& peak) {
  peak = std::size_t(std::max_element(ref.begin(), ref.end()) - ref.begin());
  double d = 0;
  for (std::size_t k = 0; k <= peak && k < a.size(); ++k) d = std::max(d, std::abs(a[k] - ref[k]));
  return d;
}

}  // namespace

/// The cap's axial force every 25 steps.
std::vector<double> cap_history(scene::SolidScene<2>& s, Real dt, int steps) {
  const Index cap = s.tool("cap");
  std::vector<double> f;
  for (int n = 1; n <= steps; ++n) {
    s.step(dt);
    if (n % 25 == 0) f.push_back(double(s.body_force(cap)[1]));
  }
  return f;
}

TEST(CaseOnRanks, TriaxialSliceCapLoadEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto file = geosph_test::source_dir / "cases" / "triaxial" / "slice-2d-ci.toml";
  const auto spec = scene::read_case(config::Document::load(file, {}));
  ParticleSet<2> all = scene::generate_particles<2>(spec);
  {
    auto gid = all.add<Index>(gid_field);
    for (Index i = 0; i < all.size(); ++i) gid[i] = i;
  }
  const Real d = Real(2e-3), dt = Real(4e-6);
  const int steps = 3000;
  auto one = scene::make_solid_scene<2>(spec, all, exec::Backend::serial);
  const auto ref = cap_history(one, dt, steps);
  std::vector<Index> reversed(std::size_t(all.size()));
  for (Index i = 0; i < all.size(); ++i) reversed[std::size_t(i)] = all.size() - 1 - i;
  auto rev_set = select_particles(all, reversed);
  auto rev = scene::make_solid_scene<2>(spec, rev_set, exec::Backend::serial);
  const auto f_rev = cap_history(rev, dt, steps);

  std::vector<Index> mine;
  for (Index i = comm.rank(); i < all.size(); i += comm.size()) mine.push_back(i);
  const auto share = select_particles(all, mine);
  const auto xs = share.get<Vec2>(geosph::field::position);
  const auto dec = par::Decomposition<2>::bisect(comm, std::vector<Vec2>(xs.data(), xs.data() + xs.size()));
  const auto owned = par::migrate_to_owners(comm, share, dec);
  par::GhostLayer halo(comm, par::plan_halo(comm, dec, owned, Real(5) * d));
  auto local = par::with_ghosts(comm, owned, halo.plan());
  auto ranks = scene::make_solid_scene<2>(spec, local, exec::Backend::serial);
  ranks.solid.stepper->set_halo(&halo);
  const auto f = cap_history(ranks, dt, steps);

  ASSERT_EQ(f.size(), ref.size());
  double f_max = 0, d_rev = 0, d_ranks = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    f_max = std::max(f_max, std::abs(ref[k]));
    d_rev = std::max(d_rev, std::abs(f_rev[k] - ref[k]));
    d_ranks = std::max(d_ranks, std::abs(f[k] - ref[k]));
  }
  if (comm.rank() == 0)
    std::printf("[ measured ] triaxial slice on %d ranks: %zu samples, largest cap load %.1f N/m; largest difference: ranks %.2e, "
                "reverse order %.2e of it\n", comm.size(), ref.size(), f_max, d_ranks / f_max, d_rev / f_max);
  EXPECT_GT(f_max, 100.0) << "the cap should carry a load";
  EXPECT_LE(d_ranks, 10 * d_rev + 1e-12 * f_max);
}

/// The force of surface load 0 and the kinetic energy every 25 steps.
std::vector<double> load_force_history(scene::SolidScene<2>& s, Real dt, int steps) {
  std::vector<double> f;
  for (int n = 1; n <= steps; ++n) {
    s.step(dt);
    if (n % 25 == 0) {
      f.push_back(double(s.solid.stepper->surface_load_force(0)[1]));
      f.push_back(s.solid.stepper->kinetic_energy());
    }
  }
  return f;
}

// A surface load on ranks: the footing on a slope (cases/loads/footing-on-slope-2d.toml, d = 0.05 m,
// 5,200 particles, Mohr–Coulomb under gravity, a pressure ramped on a strip of the crest; the
// self-weight stage left out to keep it short), 1,000 steps. Only some ranks hold the footing's
// particles, so the number of loads and the load's force are agreed over the ranks. The load's
// force and the kinetic energy every 25 steps against one rank, within 10 times the reordering's
// round-off (of the largest of each).
TEST(CaseOnRanks, FootingSurfaceLoadEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto file = geosph_test::source_dir / "cases" / "loads" / "footing-on-slope-2d.toml";
  const auto spec = scene::read_case(config::Document::load(file, {"solid.stage_iterations=0"}));
  ParticleSet<2> all = scene::generate_particles<2>(spec);
  {
    auto gid = all.add<Index>(gid_field);
    for (Index i = 0; i < all.size(); ++i) gid[i] = i;
  }
  const Real d = Real(0.05);
  const int steps = 1000;
  ParticleSet<2> all1 = all.to_host();
  auto one = scene::make_solid_scene<2>(spec, all1, exec::Backend::serial);
  const Real dt = Real(0.9) * one.solid.stable_dt;
  const auto ref = load_force_history(one, dt, steps);
  std::vector<Index> reversed(std::size_t(all.size()));
  for (Index i = 0; i < all.size(); ++i) reversed[std::size_t(i)] = all.size() - 1 - i;
  auto rev_set = select_particles(all, reversed);
  auto rev = scene::make_solid_scene<2>(spec, rev_set, exec::Backend::serial);
  const auto h_rev = load_force_history(rev, dt, steps);

  std::vector<Index> mine;
  for (Index i = comm.rank(); i < all.size(); i += comm.size()) mine.push_back(i);
  scene::RankedSolidScene<2> ranks(comm, spec, select_particles(all, mine), Real(3) * d, exec::Backend::serial);
  const auto h = load_force_history(ranks.scene(), dt, steps);

  ASSERT_EQ(h.size(), ref.size());
  double f_max = 0, e_max = 0, rf = 0, re = 0, df = 0, de = 0;
  for (std::size_t k = 0; k < ref.size(); k += 2) {
    f_max = std::max(f_max, std::abs(ref[k])), e_max = std::max(e_max, std::abs(ref[k + 1]));
    rf = std::max(rf, std::abs(h_rev[k] - ref[k])), re = std::max(re, std::abs(h_rev[k + 1] - ref[k + 1]));
    df = std::max(df, std::abs(h[k] - ref[k])), de = std::max(de, std::abs(h[k + 1] - ref[k + 1]));
  }
  if (comm.rank() == 0)
    std::printf("[ measured ] footing on %d ranks: %d particles, largest load force %.4g N/m, kinetic energy %.4g J/m; differences: "
                "ranks %.2e / %.2e, reverse order %.2e / %.2e (of the largest)\n",
                comm.size(), int(all.size()), f_max, e_max, df / f_max, de / e_max, rf / f_max, re / e_max);
  EXPECT_GT(f_max, 1e3) << "the footing should load the crest";
  EXPECT_LE(df, 10 * rf + 1e-13 * f_max);
  EXPECT_LE(de, 10 * re + 1e-13 * e_max);
}

TEST(CaseOnRanks, BrazilianDiscLoadHistoryEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto spec = disc_spec();
  ParticleSet<2> all = scene::generate_particles<2>(spec);
  {
    auto gid = all.add<Index>(gid_field);
    for (Index i = 0; i < all.size(); ++i) gid[i] = i;
  }
  const Real d = Real(1e-3);
  auto one = scene::make_solid_scene<2>(spec, all, exec::Backend::serial);
  const Real dt = Real(0.95) * one.solid.stable_dt;
  const int steps = 1400;  // the peak comes at about step 1,050, the disc splits by 1,400
  const auto ref = load_history(one, dt, steps);

  std::vector<Index> reversed(std::size_t(all.size()));
  for (Index i = 0; i < all.size(); ++i) reversed[std::size_t(i)] = all.size() - 1 - i;
  auto rev_set = select_particles(all, reversed);
  auto rev = scene::make_solid_scene<2>(spec, rev_set, exec::Backend::serial);
  const auto P_rev = load_history(rev, dt, steps);

  std::vector<Index> mine;
  for (Index i = comm.rank(); i < all.size(); i += comm.size()) mine.push_back(i);
  const auto share = select_particles(all, mine);
  const auto xs = share.get<Vec2>(geosph::field::position);
  const auto dec = par::Decomposition<2>::bisect(comm, std::vector<Vec2>(xs.data(), xs.data() + xs.size()));
  const auto owned = par::migrate_to_owners(comm, share, dec);
  par::GhostLayer halo(comm, par::plan_halo(comm, dec, owned, Real(5) * d));
  auto local = par::with_ghosts(comm, owned, halo.plan());
  auto ranks = scene::make_solid_scene<2>(spec, local, exec::Backend::serial);
  ranks.solid.stepper->set_halo(&halo);
  const auto P = load_history(ranks, dt, steps);

  std::size_t peak = 0;
  const double d_rev = difference_to_peak(P_rev, ref, peak);
  const double d_ranks = difference_to_peak(P, ref, peak);
  const double peak_load = ref[peak];
  if (comm.rank() == 0)
    std::printf("[ measured ] disc on %d ranks: %zu samples, peak %.1f kN/m at sample %zu (step %zu); largest difference up to it: "
                "ranks %.2e, reverse order %.2e of the peak; peak on ranks %.1f kN/m\n",
                comm.size(), ref.size(), peak_load / 1e3, peak, 20 * (peak + 1), d_ranks / peak_load, d_rev / peak_load,
                P[peak] / 1e3);
  ASSERT_EQ(P.size(), ref.size());
  EXPECT_GT(peak, ref.size() / 4) << "the peak should come well into the loading";
  EXPECT_LT(ref.back(), 0.8 * peak_load) << "the run should go past the peak (the disc splits)";
  EXPECT_LE(d_ranks, 10 * d_rev + 1e-12 * peak_load);
}
