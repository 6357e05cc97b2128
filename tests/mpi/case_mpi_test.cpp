// Case files on ranks (docs/parallel.md). The coarse Brazilian disc (cases/brazilian/
// disc-2d-coarse.toml, d = 1 mm, 1,960 disc and plate particles; Rankine, damage, contact with the
// plates, tools driven by their velocity programs), its plates closing at 1 m/s instead of 0.1 so
// that the peak comes within 1,050 steps (the comparison is of ranks with one rank, not of the
// physics), read and built by the scene module as the program does, run on the ranks by
// scene::RankedSolidScene with a halo of 5 d. The plates' load history (every 20 steps) up to the
// peak must equal the one-rank run's.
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
#include <functional>
#include <vector>

#include "geosph/core/config/document.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/scene/case_spec.hpp"
#include "geosph/scene/particles.hpp"
#include "geosph/scene/ranks.hpp"
#include "geosph/scene/solid_scene.hpp"
#include "geosph/scene/water_ranks.hpp"
#include "geosph_test/case_driver.hpp"
#include "ranks_support.hpp"

using namespace geosph;

namespace {

scene::CaseSpec case_spec(const char* folder, const char* file, const std::vector<std::string>& overrides) {
  return scene::read_case(config::Document::load(geosph_test::source_dir / "cases" / folder / file, overrides));
}

/// Samples of a run, taken while stepping `steps` steps of dt.
using History = std::function<std::vector<double>(scene::SolidScene<2>&, Real dt, int steps)>;

/// One history three times: the case on one rank (`ref`), on one rank with its particles in
/// reverse order (`rev`: the round-off scale), and on the ranks (RankedSolidScene, halo `reach`).
/// dt = dt_rule(the one-rank scene's stable dt).
struct Runs {
  std::vector<double> ref, rev, ranks;
};
Runs three_runs(const scene::CaseSpec& spec, int steps, Real reach, const std::function<Real(Real)>& dt_rule, const History& history) {
  const auto comm = par::Communicator::world();
  ParticleSet<2> all = scene::generate_particles<2>(spec);
  ranks_test::number_particles(all);
  Runs r;
  ParticleSet<2> one_set = all.to_host();  // the builders add fields to the set they are given
  auto one = scene::make_solid_scene<2>(spec, one_set, exec::Backend::serial);
  const Real dt = dt_rule(one.solid.stable_dt);
  r.ref = history(one, dt, steps);
  ParticleSet<2> rev_set = ranks_test::reversed_order(all);
  auto rev = scene::make_solid_scene<2>(spec, rev_set, exec::Backend::serial);
  r.rev = history(rev, dt, steps);
  scene::RankedSolidScene<2> ranks(comm, spec, par::strided_share(comm, all), reach, exec::Backend::serial);
  r.ranks = history(ranks.scene(), dt, steps);
  EXPECT_EQ(r.ranks.size(), r.ref.size());
  EXPECT_EQ(r.rev.size(), r.ref.size());
  return r;
}

/// Largest |a - ref| over the samples k = first, first + stride, ... up to `last` (inclusive).
double largest_difference(const std::vector<double>& a, const std::vector<double>& ref, std::size_t first, std::size_t stride,
                          std::size_t last) {
  double d = 0;
  for (std::size_t k = first; k <= last && k < a.size() && k < ref.size(); k += stride) d = std::max(d, std::abs(a[k] - ref[k]));
  return d;
}
double largest_magnitude(const std::vector<double>& ref, std::size_t first, std::size_t stride) {
  double m = 0;
  for (std::size_t k = first; k < ref.size(); k += stride) m = std::max(m, std::abs(ref[k]));
  return m;
}

/// The plates' mean load P = (f_top - f_bottom) / 2 every 20 steps.
std::vector<double> plate_load(scene::SolidScene<2>& s, Real dt, int steps) {
  const Index top = s.tool("top_plate"), bottom = s.tool("bottom_plate");
  std::vector<double> P;
  for (int n = 1; n <= steps; ++n) {
    s.step(dt);
    if (n % 20 == 0) P.push_back(0.5 * (double(s.body_force(top)[1]) - double(s.body_force(bottom)[1])));
  }
  return P;
}

/// The cap's axial force every 25 steps.
std::vector<double> cap_load(scene::SolidScene<2>& s, Real dt, int steps) {
  const Index cap = s.tool("cap");
  std::vector<double> f;
  for (int n = 1; n <= steps; ++n) {
    s.step(dt);
    if (n % 25 == 0) f.push_back(double(s.body_force(cap)[1]));
  }
  return f;
}

/// The force of surface load 0 and the kinetic energy every 25 steps (interleaved).
std::vector<double> footing_load_and_energy(scene::SolidScene<2>& s, Real dt, int steps) {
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

}  // namespace

TEST(CaseOnRanks, BrazilianDiscLoadHistoryEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto spec = case_spec("brazilian", "disc-2d-coarse.toml", {"bodies[1].velocity=[0.0,-0.5]", "bodies[2].velocity=[0.0,0.5]"});
  const int steps = 1400;  // the peak comes at about step 1,050, the disc splits by 1,400
  const auto r = three_runs(spec, steps, Real(5e-3), [](Real bound) { return Real(0.95) * bound; }, plate_load);
  const std::size_t peak = std::size_t(std::max_element(r.ref.begin(), r.ref.end()) - r.ref.begin());
  const double peak_load = r.ref[peak];
  const double d_rev = largest_difference(r.rev, r.ref, 0, 1, peak), d_ranks = largest_difference(r.ranks, r.ref, 0, 1, peak);
  if (comm.rank() == 0)
    std::printf("[ measured ] disc on %d ranks: %zu samples, peak %.1f kN/m at sample %zu (step %zu); largest difference up to it: "
                "ranks %.2e, reverse order %.2e of the peak\n",
                comm.size(), r.ref.size(), peak_load / 1e3, peak, 20 * (peak + 1), d_ranks / peak_load, d_rev / peak_load);
  EXPECT_GT(peak, r.ref.size() / 4) << "the peak should come well into the loading";
  EXPECT_LT(r.ref.back(), 0.8 * peak_load) << "the run should go past the peak (the disc splits)";
  EXPECT_LE(d_ranks, 10 * d_rev + 1e-12 * peak_load);
}

TEST(CaseOnRanks, TriaxialSliceCapLoadEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto spec = case_spec("triaxial", "slice-2d-ci.toml", {});
  const auto r = three_runs(spec, 3000, Real(10e-3), [](Real) { return Real(4e-6); }, cap_load);  // the case's dt; halo 5 d
  const std::size_t last = r.ref.size() - 1;
  const double f_max = largest_magnitude(r.ref, 0, 1);
  const double d_rev = largest_difference(r.rev, r.ref, 0, 1, last), d_ranks = largest_difference(r.ranks, r.ref, 0, 1, last);
  if (comm.rank() == 0)
    std::printf("[ measured ] triaxial slice on %d ranks: %zu samples, largest cap load %.1f N/m; largest difference: ranks %.2e, "
                "reverse order %.2e of it\n", comm.size(), r.ref.size(), f_max, d_ranks / f_max, d_rev / f_max);
  EXPECT_GT(f_max, 100.0) << "the cap should carry a load";
  EXPECT_LE(d_ranks, 10 * d_rev + 1e-12 * f_max);
}

// A surface load on ranks: the footing on a slope (cases/loads/footing-on-slope-2d.toml, d = 0.05 m,
// 5,200 particles, Mohr–Coulomb under gravity, a pressure ramped on a strip of the crest; the
// self-weight stage left out to keep it short), 1,000 steps. Only some ranks hold the footing's
// particles, so the number of loads and the load's force are agreed over the ranks. The load's
// force and the kinetic energy every 25 steps against one rank, within 10 times the reordering's
// round-off (of the largest of each).
TEST(CaseOnRanks, FootingSurfaceLoadEqualsOneRank) {
  const auto comm = par::Communicator::world();
  const auto spec = case_spec("loads", "footing-on-slope-2d.toml", {"solid.stage_iterations=0"});
  const auto r = three_runs(spec, 1000, Real(0.15), [](Real bound) { return Real(0.9) * bound; }, footing_load_and_energy);  // halo 3 d
  const std::size_t last = r.ref.size() - 1;
  const double f_max = largest_magnitude(r.ref, 0, 2), e_max = largest_magnitude(r.ref, 1, 2);
  const double rf = largest_difference(r.rev, r.ref, 0, 2, last), re = largest_difference(r.rev, r.ref, 1, 2, last);
  const double df = largest_difference(r.ranks, r.ref, 0, 2, last), de = largest_difference(r.ranks, r.ref, 1, 2, last);
  if (comm.rank() == 0)
    std::printf("[ measured ] footing on %d ranks: largest load force %.4g N/m, kinetic energy %.4g J/m; differences: "
                "ranks %.2e / %.2e, reverse order %.2e / %.2e (of the largest)\n",
                comm.size(), f_max, e_max, df / f_max, de / e_max, rf / f_max, re / e_max);
  EXPECT_GT(f_max, 1e3) << "the footing should load the crest";
  EXPECT_LE(df, 10 * rf + 1e-13 * f_max);
  EXPECT_LE(de, 10 * re + 1e-13 * e_max);
}

// A wet case's rebalance carries the pore water's state (docs/parallel.md "Wet cases on ranks"):
// Terzaghi's column from its case file (cases/consolidation/terzaghi-column-2d-ci.toml) on the
// ranks by scene::RankedWaterScene, rebalanced by force at steps 300 and 600 (the column hardly
// moves, so the program's motion check would never ask), against the same ranks without a
// rebalance, 900 steps. A rebalance migrates every particle with its whole state and rebuilds the
// solid, the water and the PPE solver (a new AMG hierarchy) from it: the pore pressure must go on
// as if nothing happened, within what the distributed solve's stop leaves (the PPE to 1e-11: about
// 2e-11 p0 between solvers, tests/mpi/water_mpi_test.cpp); mark 1e-9 p0 and 1e-9 of the largest
// displacement. Measured 0.9e-11 to 1.5e-11 p0 on 1, 2 and 4 ranks. A state the rebuild lost fails
// it by far: v_w zeroed at each rebalance moved p by 1.3e-3 p0 and the displacement by 2.6e-3 (the
// fields the step makes afresh, q*, v_old and vw_old, zeroed there changed nothing).
TEST(CaseOnRanks, AWetRebalanceCarriesThePoreWatersState) {
  const auto comm = par::Communicator::world();
  const auto spec = case_spec("consolidation", "terzaghi-column-2d-ci.toml", {});
  ParticleSet<2> all = scene::generate_particles<2>(spec);
  scene::prepare_water_host<2>(spec, all);
  scene::add_global_ids<2>(all);
  const Real reach = Real(2 * spec.demo.spacing + 3 * spec.demo.spacing);  // kernel radius (1.99 d) + 3 d, the program's
  auto run = [&](bool rebalance) {
    scene::RankedWaterScene<2> s(comm, spec, par::strided_share(comm, all), reach, exec::Backend::serial);
    const Real dt = s.water_case().solid.stable_dt;
    for (int n = 0; n < 900; ++n) {
      if (rebalance && (n == 300 || n == 600)) s.rebalance();
      s.step(dt);
    }
    EXPECT_EQ(s.rebalances(), rebalance ? 2 : 0);
    return s.gather_on_root({fluid::field::pressure, geosph::field::position, geosph::field::ref_position});
  };
  const ParticleSet<2> a = run(false), b = run(true);
  if (comm.rank() != 0) return;
  ASSERT_EQ(a.size(), b.size());
  const auto pa = a.get<Real>(fluid::field::pressure), pb = b.get<Real>(fluid::field::pressure);
  const auto xa = a.get<Vec2>(geosph::field::position), xb = b.get<Vec2>(geosph::field::position);
  const auto X = a.get<Vec2>(geosph::field::ref_position);
  double dp = 0, du = 0, p_max = 0, u_max = 0;
  for (Index i = 0; i < a.size(); ++i) {
    dp = std::max(dp, std::abs(double(pa[i] - pb[i])));
    du = std::max(du, double((xa[i] - xb[i]).norm()));
    p_max = std::max(p_max, double(pa[i]));
    u_max = std::max(u_max, double((xa[i] - X[i]).norm()));
  }
  std::printf("[ measured ] Terzaghi column on %d ranks, rebalanced twice against not: p differs by %.2e p0, the displacement by "
              "%.2e of the largest (%.3g m)\n", comm.size(), dp / 1e4, du / u_max, u_max);
  EXPECT_GT(p_max, 0.5e4) << "the column should hold its excess pore pressure at T = 0.09";
  EXPECT_LE(dp, 1e-9 * 1e4);
  EXPECT_LE(du, 1e-9 * u_max);
}
