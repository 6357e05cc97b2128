// The pore water on ranks (docs/parallel.md, "The water on ranks"): V7's Terzaghi column
// (tests/support/geosph_test/terzaghi.hpp v7_spec: 1 m high, d = 0.02 m, E = 10 MPa, nu = 0.3,
// n0 = 0.3, 10 kPa on the top row, drained top, impermeable base, k = 1e-3 m/s) coupled to its TL
// solid, stepped to T = 0.1 on 1, 2 and 4 ranks. Bisection cuts the column across its height, so
// the PPE's rows are split between the ranks and its matrix couples them (petsc's MPIAIJ). Every
// rank also runs the whole column on one rank (eigen-cg) as the reference, and the column in reverse
// particle order (every neighbour sum, the assembly and the solver's dot products in another order)
// as the round-off scale: every owned particle's p and displacement must lie within 10 times that
// of the reference's, and the profile's L2 against Terzaghi's series within V7's 5%.
// The ranks' PPE: petsc's CG with Jacobi (the reference's iteration, so only the sums' order
// differs), then BoomerAMG by petsc and by hypre (the default preconditioner: other iterates),
// all solved to |r| <= max(1e-11 |b|, 1e-15) (1e-10 |b| by default): a looser stop would leave a
// difference set by where each solver stops, not by round-off. Measured on 1, 2 and 4 ranks:
// p within 0.8e-11 to 1.6e-11 p0 and u within 1.3e-12 to 2.5e-12 of the largest of one rank's,
// the reverse order 1.07e-11 and 1.7e-12.
// The positions are jittered by up to 0.05 d: on the regular lattice the kernel's support (1.99 d)
// reaches only the first ghost row, whose neighbourhood is complete, and a stale ghost field would go
// unseen (ranks_support.hpp); 0.05 d keeps every interior particle well inside the free-surface test
// (shift 0.1 d).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/linalg/poisson_solver.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph_test/soil_column.hpp"
#include "geosph_test/terzaghi.hpp"
#include "ranks_support.hpp"

using namespace geosph;

namespace {

using ranks_test::gid_field;
constexpr double k_w = 1e-3;       // V7's first permeability
constexpr double traction = -1e4;  // 10 kPa on the top row
constexpr double ppe_rtol = 1e-11;
constexpr double ppe_atol = 1e-15;  // the true residual's round-off floor here is 4e-17 (|b| 2e-5 to 4e-4)

soil_column::Spec spec() { return terzaghi::v7_spec(0.02); }

/// V7's column (soil_column::make_loaded_column's particles and load), numbered and jittered.
ParticleSet<2> column() {
  const auto s = spec();
  auto ps = soil_column::make_particles<2>(s);
  ranks_test::number_particles(ps);
  ranks_test::jitter(ps, 23, 0.05, s.d);
  auto f = ps.add<Vec2>(solid::field::external_force);
  const auto X = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i)
    if (X[i][1] > s.H - s.d) f[i] = Vec2(0, Real(traction * s.d));
  return ps;
}

/// Solid, water, the u–w–p seepage and the coupled stepper on a set (the whole column, or one
/// rank's owned particles and ghosts).
struct Coupled {
  std::unique_ptr<solid::SolidStepper<2>> solid;
  std::unique_ptr<fluid::PoreWater<2>> water;
  std::unique_ptr<coupling::UwpSeepage<2>> seep;
  std::unique_ptr<coupling::CoupledStepper<2>> cs;
};
Coupled make_run(const ParticleSet<2>& ps, const std::string& solver, const std::string& options = "",
             void (*adjust)(fluid::WaterParams<2>&) = nullptr, const soil_column::Spec& s = spec(), double k = k_w,
             int setup_interval = 1) {
  Coupled r;
  r.solid = soil_column::make_solid<2, exec::Serial>(ps, s);
  auto wp = soil_column::water_params<2>(s, k);
  wp.ppe.solver = solver;
  wp.ppe.options = options;
  wp.ppe.rtol = ppe_rtol;
  wp.ppe.atol = ppe_atol;
  wp.ppe.max_iterations = 5000;
  wp.ppe.setup_interval = setup_interval;
  if (adjust) adjust(wp);
  r.water = fluid::make_pore_water<2, exec::Serial>(r.solid->particles(), wp);
  r.seep = std::make_unique<coupling::UwpSeepage<2>>(*r.water);
  r.cs = coupling::make_coupled_stepper<2, exec::Serial>(*r.solid, r.seep.get());
  return r;
}

double cv() {
  const auto s = spec();
  const double M = s.E * (1 - s.nu) / ((1 + s.nu) * (1 - 2 * s.nu));
  return k_w * M / (s.rho_w * s.g);
}
double drainage_length() { return spec().H - spec().d / 2; }  // drained at the surface row

/// The wet particles' (p - p_series)^2 and p_series^2 summed over `count` particles of `h`.
void series_sums(const ParticleSet<2>& h, Index count, double t, double& e2, double& r2) {
  const auto p = h.get<Real>(fluid::field::pressure);
  const auto X = h.get<Vec2>(geosph::field::ref_position);
  const auto wet = h.get<Index>(fluid::field::wet);
  const double Hd = drainage_length(), T = cv() * t / (Hd * Hd);
  for (Index i = 0; i < count; ++i) {
    if (!wet[i]) continue;
    const double ref = std::abs(traction) * terzaghi::series(std::max(Hd - double(X[i][1]), 0.0), Hd, T);
    e2 += (p[i] - ref) * (p[i] - ref);
    r2 += ref * ref;
  }
}

struct Differences {
  double p = 0, u = 0;  // max |p - p_ref|, max |u - u_ref| over the particles compared
};
/// `count` particles of `h` (by gid) against the reference R.
Differences differences(const ParticleSet<2>& h, Index count, const ParticleSet<2>& R) {
  const auto gid = h.get<Index>(gid_field);
  const auto p = h.get<Real>(fluid::field::pressure), pr = R.get<Real>(fluid::field::pressure);
  const auto x = h.get<Vec2>(geosph::field::position), xr = R.get<Vec2>(geosph::field::position);
  const auto X = h.get<Vec2>(geosph::field::ref_position), Xr = R.get<Vec2>(geosph::field::ref_position);
  Differences d;
  for (Index i = 0; i < count; ++i) {
    const Index g = gid[i];
    d.p = std::max(d.p, std::abs(double(p[i] - pr[g])));
    d.u = std::max(d.u, double(((x[i] - X[i]) - (xr[g] - Xr[g])).norm()));
  }
  return d;
}

/// The column with its loaded top row sealed: impermeable faces instead of the drained surface
/// row, so the column is undrained (p stays near the load instead of following the series).
ParticleSet<2> sealed_top_column() {
  ParticleSet<2> ps = column();
  auto sealed = ps.get<Index>(fluid::field::sealed);
  const auto X = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) sealed[i] = X[i][1] > spec().H - spec().d ? 1 : 0;
  return ps;
}

/// The ranks' PPE by `backend` with `options`, its AMG hierarchy rebuilt every `setup_interval`
/// matrices (where there is one); with `sealed`, the sealed-top column (no series to compare).
void column_on_ranks_equals_one_rank(const std::string& backend, const std::string& options, int setup_interval = 1,
                                     bool sealed = false, void (*adjust)(fluid::WaterParams<2>&) = nullptr) {
  const auto comm = par::Communicator::world();
  const ParticleSet<2> all = sealed ? sealed_top_column() : column();
  const double Hd = drainage_length();
  const double t_end = 0.1 * Hd * Hd / cv();  // T = 0.1

  // The reference: the whole column on this process alone (eigen-cg: one rank's solver).
  Coupled ref = make_run(all, "eigen-cg", "", adjust);
  const Real dt = ref.solid->stable_dt(Real(0.3));
  const int steps = int(std::ceil(t_end / double(dt) - 0.5));
  for (int n = 0; n < steps; ++n) ref.cs->step(dt);
  const ParticleSet<2> R = ref.solid->host_copy();
  double u_max = 0;
  {
    const auto x = R.get<Vec2>(geosph::field::position), X = R.get<Vec2>(geosph::field::ref_position);
    for (Index i = 0; i < R.size(); ++i) u_max = std::max(u_max, double((x[i] - X[i]).norm()));
  }
  // The round-off scale: the column in reverse order on one rank.
  Differences rev;
  {
    Coupled q = make_run(ranks_test::reversed_order(all), "eigen-cg", "", adjust);
    for (int n = 0; n < steps; ++n) q.cs->step(dt);
    const ParticleSet<2> Q = q.solid->host_copy();
    rev = differences(Q, Q.size(), R);
  }

  // On the ranks: a halo of the kernel's support and half a spacing (the water's U list needs
  // the support plus twice the motion since the halo was planned; the column settles < 1 mm).
  const Real radius = CubicSpline<2>::from_spacing(Real(spec().d)).radius();
  par::RankPart<2> part = par::split_over_ranks(comm, par::strided_share(comm, all), radius + Real(0.5 * spec().d));
  Coupled run = make_run(part.local, backend, options, adjust, spec(), k_w, setup_interval);
  run.cs->set_halo(part.halo.get());
  EXPECT_EQ(run.solid->stable_dt(Real(0.3)), dt) << "stable_dt over the ranks";
  int unknowns = 0, iterations = 0;
  bool converged = true;
  for (int n = 0; n < steps; ++n) {
    run.cs->step(dt);
    const auto rep = run.seep->last_ppe();
    converged = converged && rep.converged;
    unknowns = rep.unknowns;
    iterations += rep.iterations;
  }
  const ParticleSet<2> H = run.solid->host_copy();
  const Index owned = part.halo->owned();
  Differences dif = differences(H, owned, R);
  dif.p = comm.max(dif.p);
  dif.u = comm.max(dif.u);
  double e2 = 0, r2 = 0, e2_ref = 0, r2_ref = 0;
  series_sums(H, owned, run.cs->time(), e2, r2);
  series_sums(R, R.size(), ref.cs->time(), e2_ref, r2_ref);
  const double l2 = std::sqrt(comm.sum(e2) / comm.sum(r2)), l2_ref = std::sqrt(e2_ref / r2_ref);
  const double p0 = std::abs(traction);
  if (comm.rank() == 0)
    std::printf("[ measured ] V7 column (k = %g, T = 0.1, %d steps) on %d ranks, %s: %d PPE unknowns, %.1f iterations a step; "
                "largest displacement %.3g m; differences from one rank: p %.2e p0, u %.2e (of the largest); one rank in reverse "
                "order: p %.2e p0, u %.2e; L2 against the series %.4f (one rank %.4f)\n",
                k_w, steps, comm.size(), backend.c_str(), unknowns, double(iterations) / steps, u_max, dif.p / p0, dif.u / u_max,
                rev.p / p0, rev.u / u_max, l2, l2_ref);
  EXPECT_TRUE(converged);
  EXPECT_EQ(part.halo->sum(double(owned)), double(all.size()));
  EXPECT_LE(dif.p, 10 * rev.p + 1e-14 * p0);
  EXPECT_LE(dif.u, 10 * rev.u + 1e-14 * u_max);
  if (sealed) {
    // undrained: the top row carries the load's pore pressure (drained it holds p = 0)
    const auto p = H.get<Real>(fluid::field::pressure);
    const auto X = H.get<Vec2>(geosph::field::ref_position);
    double top_min = 1e300;
    for (Index i = 0; i < owned; ++i)
      if (X[i][1] > spec().H - spec().d) top_min = std::min(top_min, double(p[i]));
    top_min = comm.min(top_min);
    if (comm.rank() == 0) std::printf("[ measured ] sealed top row: least p %.4g p0\n", top_min / p0);
    EXPECT_GT(top_min, 0.5 * p0);
  } else {
    EXPECT_GT(u_max, 1e-4) << "the column should settle";
    EXPECT_LT(l2, 0.05) << "V7's mark";
  }
}

}  // namespace

TEST(WaterOnRanks, TerzaghiColumnEqualsOneRankPetsc) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  column_on_ranks_equals_one_rank("petsc", "-pc_type jacobi");
}

// The PPE's default preconditioner on ranks: BoomerAMG over the split matrix (petsc's PCHYPRE, and
// hypre's own ParCSR), the hierarchy rebuilt every 100 matrices (every step's set-up on 4 ranks
// sharing 2 cores took 167 s for both). Its iterates are not the one-rank Jacobi-CG's, but at
// |r| <= 1e-11 |b| (7 iterations a step) where it stops is below the reordering's differences
// (measured 1.2e-11 to 2e-11 p0 against 1.07e-11): the same marks hold.
TEST(WaterOnRanks, TerzaghiColumnWithAmgOnRanks) {
  if (linalg::poisson_solver_available("petsc")) column_on_ranks_equals_one_rank("petsc", "", 100);
  if (linalg::poisson_solver_available("hypre")) column_on_ranks_equals_one_rank("hypre", "", 100);
}

namespace {

// The floating-lump search on ranks (pin_floating_components; docs/fluid.md "PPE"): the column of
// FluidPpeFloating split by a dry strip (soil_column::run_split_column's set-up: 14 d wide, the
// strip 4 d < x < 10 d, a p = 0 zone on the left block's top row only, no free-surface test), so
// the right block's 80 wet rows touch no Dirichlet row and must be held at p = 0. Bisection cuts
// the column across its height first, so the right block lies on two ranks of four and its label
// (a global row number) has to cross the cut.
soil_column::Spec split_spec() {
  soil_column::Spec s;
  s.initial_stress = 1;
  s.H = 0.2;
  s.d = 0.01;
  s.width_cells = 14;
  return s;
}
ParticleSet<2> split_column() {
  const auto s = split_spec();
  auto ps = soil_column::make_particles<2>(s);
  soil_column::split_by_dry_strip<2>(ps, 4 * s.d, 10 * s.d);
  auto fixed = ps.get<Index>(solid::field::fixed);
  const auto wet = ps.get<Index>(fluid::field::wet);
  for (Index i = 0; i < ps.size(); ++i)
    if (!wet[i]) fixed[i] |= 2;
  ranks_test::number_particles(ps);
  return ps;
}
void split_water(fluid::WaterParams<2>& wp) {
  wp.detect_surface = false;
  wp.zones = {soil_column::left_top_row_zone(split_spec(), 4 * split_spec().d)};
}

}  // namespace

TEST(WaterOnRanks, AFloatingBlockIsFoundAcrossRanks) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  const auto comm = par::Communicator::world();
  const auto s = split_spec();
  const ParticleSet<2> all = split_column();
  const int steps = 20;
  Coupled ref = make_run(all, "eigen-cg", "", split_water, s, 1e-5);
  const Real dt = ref.solid->stable_dt(Real(0.3));
  for (int n = 0; n < steps; ++n) ref.cs->step(dt);
  const ParticleSet<2> R = ref.solid->host_copy();
  Coupled q = make_run(ranks_test::reversed_order(all), "eigen-cg", "", split_water, s, 1e-5);
  for (int n = 0; n < steps; ++n) q.cs->step(dt);
  const ParticleSet<2> Q = q.solid->host_copy();
  const Differences rev = differences(Q, Q.size(), R);

  const Real radius = CubicSpline<2>::from_spacing(Real(s.d)).radius();
  par::RankPart<2> part = par::split_over_ranks(comm, par::strided_share(comm, all), radius + Real(0.5 * s.d));
  Coupled run = make_run(part.local, "petsc", "-pc_type jacobi", split_water, s, 1e-5);
  run.cs->set_halo(part.halo.get());
  for (int n = 0; n < steps; ++n) run.cs->step(dt);
  const ParticleSet<2> H = run.solid->host_copy();
  const Index owned = part.halo->owned();
  Differences dif = differences(H, owned, R);
  dif.p = comm.max(dif.p);
  const auto p = H.get<Real>(fluid::field::pressure);
  const auto X = H.get<Vec2>(geosph::field::ref_position);
  const auto wet = H.get<Index>(fluid::field::wet);
  double right_nonzero = 0, right_here = 0;
  for (Index i = 0; i < owned; ++i)
    if (wet[i] && X[i][0] > 10 * s.d) {
      right_here += 1;
      if (p[i] != 0) right_nonzero += 1;
    }
  right_nonzero = comm.sum(right_nonzero);
  const double ranks_holding_right = comm.sum(right_here > 0 ? 1.0 : 0.0);
  const double scale = s.rho_w * s.g * s.H;
  if (comm.rank() == 0)
    std::printf("[ measured ] split column on %d ranks: %d rows held floating (one rank %d), the right block on %g ranks; "
                "p differs from one rank by %.2e of rho_w g H (reverse order %.2e)\n",
                comm.size(), int(run.seep->last_ppe().floating), int(ref.seep->last_ppe().floating), ranks_holding_right,
                dif.p / scale, rev.p / scale);
  EXPECT_EQ(ref.seep->last_ppe().floating, 80);
  EXPECT_EQ(run.seep->last_ppe().floating, ref.seep->last_ppe().floating);
  EXPECT_EQ(right_nonzero, 0) << "every row of the floating block held at p = 0";
  if (comm.size() == 4) {
    EXPECT_EQ(ranks_holding_right, 2) << "the block should lie on two ranks";
  }
  EXPECT_LE(dif.p, 10 * rev.p + 1e-14 * scale);
}

// What the water does not do on ranks is refused on every rank alike, naming it.
TEST(WaterOnRanks, WhatIsNotBuiltOnRanksIsRefused) {
  const auto comm = par::Communicator::world();
  const Real radius = CubicSpline<2>::from_spacing(Real(spec().d)).radius();
  par::RankPart<2> part = par::split_over_ranks(comm, par::strided_share(comm, column()), radius + Real(0.5 * spec().d));
  auto refused = [&](const std::string& solver, void (*adjust)(fluid::WaterParams<2>&), const std::string& names) {
    Coupled run = make_run(part.local, solver, "", adjust);
    try {
      run.cs->set_halo(part.halo.get());
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  if (linalg::poisson_solver_available("petsc")) {
  }
  if (comm.size() > 1) {
    EXPECT_TRUE(refused("eigen-cg", nullptr, "eigen-cg"));
  }
}

// Impermeable faces on ranks: the sealed top row lies on the ranks that hold the top, but every
// rank takes the face passes' solves (agreed in set_halo); p and u equal one rank's as the drained
// column's do.
TEST(WaterOnRanks, SealedTopColumnEqualsOneRank) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  column_on_ranks_equals_one_rank("petsc", "", 1, true);
}

// The exact projection on ranks: the flexible CG's dots over the owned rows and the ranks, the
// operator's ghosts refreshed, the preconditioner the distributed AMG-PCG; p and u equal one
// rank's as the approximate path's do.
TEST(WaterOnRanks, ExactProjectionColumnEqualsOneRank) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  column_on_ranks_equals_one_rank("petsc", "", 1, false, [](fluid::WaterParams<2>& w) { w.projection = fluid::Projection::exact; });
}

// A halo of the kernel's radius alone leaves the U list no room for motion: once a particle has
// moved, the step stops on every rank alike, naming the reason.
TEST(WaterOnRanks, MotionPastTheHalosReachStops) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  const auto comm = par::Communicator::world();
  const Real radius = CubicSpline<2>::from_spacing(Real(spec().d)).radius();
  par::RankPart<2> part = par::split_over_ranks(comm, par::strided_share(comm, column()), radius);
  Coupled run = make_run(part.local, "petsc");
  run.cs->set_halo(part.halo.get());
  const Real dt = run.solid->stable_dt(Real(0.3));
  bool stopped = false;
  try {
    for (int n = 0; n < 3; ++n) run.cs->step(dt);
  } catch (const std::runtime_error& e) {
    stopped = std::string(e.what()).find("the pore water needs the kernel radius") != std::string::npos;
  }
  EXPECT_TRUE(stopped);
  EXPECT_EQ(comm.sum(stopped ? 1.0 : 0.0), double(comm.size())) << "every rank stops";
}
