// The particle Poisson system on ranks (docs/parallel.md "The PPE on ranks"): -lap p = 1 on a
// jittered 1.2 m x 0.8 m plate of 2,400 particles (d = 0.02 m), p = 0 on the particles of the
// outer frame (within d of the edge), the lattice-normalised Morris operator as the pore water
// uses it. Each rank assembles its owned particles plus the ghosts within the kernel's support,
// keeps its owned rows with their columns in the global numbering (linalg::owned_rows), and the
// petsc (MPIAIJ, CG + BoomerAMG) and hypre (ParCSR, PCG + BoomerAMG) backends solve across the
// ranks. The reference is the whole plate assembled on one rank and solved by eigen-cg (Eigen's
// CG, serial, an independent solver) on every rank.
// Tolerance: both solves stop at |r| <= 1e-12 |b|; the error that leaves is at most cond(A) times
// that, cond(A) ~ (side / d)^2 ~ 4e3 here, so 1e-8 of max |p| bounds it with room (measured 8e-14 on
// 1, 2 and 4 ranks, 9 to 11 iterations).
// A matrix with the ghost columns dropped (what an assembly without the halo would give) is off by
// order one (measured 0.95 and 0.99 of max |p| on 2 and 4 ranks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/particles/generate.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/linalg/csr.hpp"
#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/poisson_solver.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "ranks_support.hpp"

using namespace geosph;

namespace {

constexpr Real d = Real(0.02);
constexpr Real W = Real(1.2), H = Real(0.8);
using ranks_test::gid_field;
constexpr const char* kind_field = "kind";

ParticleSet<2> plate() {
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0), Vec2(W, H)}, Real(1000), 0, "plate"}}, d);
  const auto x = ps.get<Vec2>(geosph::field::position);
  auto kind = ps.add<Index>(kind_field);
  for (Index i = 0; i < ps.size(); ++i) {
    const bool frame = x[i](0) < d || x[i](0) > W - d || x[i](1) < d || x[i](1) > H - d;  // on the lattice, before the jitter
    kind[i] = Index(frame ? linalg::BoundaryKind::dirichlet : linalg::BoundaryKind::interior);
  }
  ranks_test::number_particles(ps);
  ranks_test::jitter(ps, 5, 0.15, d);
  return ps;
}

/// The system over a set: A (square over the set's particles), b for f = -1 (-lap p = 1).
struct Assembled {
  linalg::PoissonSystem sys;
  exec::Array<Real> b;
};
Assembled assemble(const ParticleSet<2>& ps) {
  const Index n = ps.size();
  const auto x = ps.get<Vec2>(geosph::field::position);
  const Real radius = CubicSpline<2>::from_spacing(d).radius();
  nbr::CellList<2> cells;
  nbr::NeighbourList list;
  nbr::build_cell_list<2>(exec::Serial{}, x, radius, cells);
  nbr::build_neighbour_list<2>(exec::Serial{}, x, radius, nbr::AllPairs{}, cells, list);
  exec::Array<Real> kappa(exec::MemorySpace::host, n, "kappa"), g(exec::MemorySpace::host, n, "g"),
      f(exec::MemorySpace::host, n, "f");
  for (Index i = 0; i < n; ++i) kappa.host(i) = 1, g.host(i) = 0, f.host(i) = -1;
  linalg::LaplacianInputs<2> in;
  in.x = x;
  in.volume = ps.get<Real>(geosph::field::ref_volume);
  in.kappa = kappa.view();
  in.kind = ps.get<Index>(kind_field);
  in.dirichlet_value = g.view();
  in.neighbours = &list;
  in.kernel = CubicSpline<2>::from_spacing(d);
  in.spacing = d;
  Assembled a;
  linalg::assemble_laplacian<2>(exec::Serial{}, in, a.sys);
  a.b = exec::Array<Real>(exec::MemorySpace::host, n, "b");
  linalg::build_rhs(exec::Serial{}, a.sys, exec::View<const Real>(f.view()), a.b.view());
  return a;
}

void ranks_solve_the_one_rank_system(const std::string& backend, bool drop_ghost_columns) {
  const auto comm = par::Communicator::world();
  const auto all = plate();
  linalg::SolverOptions opts;
  opts.rtol = 1e-12;
  opts.max_iterations = 2000;

  // The reference: the whole plate, eigen-cg, on this process alone.
  auto ref = assemble(all);
  exec::Array<Real> p_ref(exec::MemorySpace::host, all.size(), "p ref");
  auto serial = linalg::make_poisson_solver("eigen-cg", opts);
  serial->set_matrix(ref.sys.A);
  serial->solve(ref.b, p_ref);
  double p_max = 0;
  for (Index i = 0; i < all.size(); ++i) p_max = std::max(p_max, std::abs(double(p_ref.host(i))));

  // On ranks.
  par::RankPart<2> ranks = par::split_over_ranks(comm, par::strided_share(comm, all), CubicSpline<2>::from_spacing(d).radius());
  par::GhostLayer& layer = *ranks.halo;
  const ParticleSet<2>& local = ranks.local;
  const auto numbering = par::number_globally(comm, layer);
  auto loc = assemble(local);
  std::vector<linalg::GlobalIndex> global(numbering.of_local.begin(), numbering.of_local.end());
  const linalg::RowPartition part{linalg::GlobalIndex(numbering.first), layer.owned(), linalg::GlobalIndex(numbering.total),
                                  comm.rank(), comm.size()};
  auto A = linalg::owned_rows(loc.sys.A, layer.owned(), global, part);
  if (drop_ghost_columns) {  // the mutation: rows without their ghost columns (diagonal kept)
    for (Index i = 0; i < A.rows.local; ++i)
      for (Index k = A.offsets.host(i); k < A.offsets.host(i + 1); ++k)
        if (A.cols.host(k) < part.first || A.cols.host(k) > part.last()) A.values.host(k) = 0;
  }
  exec::Array<Real> b(exec::MemorySpace::host, layer.owned(), "b"), p(exec::MemorySpace::host, layer.owned(), "p");
  for (Index i = 0; i < layer.owned(); ++i) b.host(i) = loc.b.host(i);
  auto solver = linalg::make_poisson_solver(backend, opts);
  solver->set_matrix(A);
  const auto report = solver->solve(b, p);

  // The ranks' p against the reference, by gid; the row numbers are another numbering than
  // the reference's, so the comparison goes through gid.
  const auto gid = local.get<Index>(gid_field);
  double err = 0;
  for (Index i = 0; i < layer.owned(); ++i) err = std::max(err, std::abs(double(p.host(i) - p_ref.host(gid[i]))));
  err = comm.max(err);
  if (comm.rank() == 0)
    std::printf("[ measured ] %s on %d ranks%s: %d unknowns, %d iterations, |r|/|b| %.2e; max |p - p_ref| / max |p| = %.2e (max p %.4g)\n",
                backend.c_str(), comm.size(), drop_ghost_columns ? " (ghost columns dropped)" : "", int(numbering.total),
                report.iterations, report.relative_residual(), err / p_max, p_max);
  EXPECT_EQ(numbering.total, std::int64_t(all.size()));
  if (drop_ghost_columns) {
    if (comm.size() > 1) {
      EXPECT_GT(err, 1e-3 * p_max) << "without the ghost columns the ranks' system is another one";
    }
  } else {
    EXPECT_LE(err, 1e-8 * p_max);
  }
}

}  // namespace

TEST(PpeOnRanks, PetscSolvesTheOneRankSystem) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  ranks_solve_the_one_rank_system("petsc", false);
}
TEST(PpeOnRanks, HypreSolvesTheOneRankSystem) {
  if (!linalg::poisson_solver_available("hypre")) GTEST_SKIP() << "no hypre backend in this build";
  ranks_solve_the_one_rank_system("hypre", false);
}
TEST(PpeOnRanks, WithoutTheGhostColumnsTheSolutionDiffers) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no petsc backend in this build";
  ranks_solve_the_one_rank_system("petsc", true);
}

// eigen-cg is a one-rank solver: a split matrix is refused, on every rank alike.
TEST(PpeOnRanks, EigenCgRefusesASplitMatrix) {
  const auto comm = par::Communicator::world();
  if (comm.size() == 1) GTEST_SKIP() << "one rank: nothing is split";
  auto a = assemble(plate());
  a.sys.A.rows.ranks = comm.size();
  auto solver = linalg::make_poisson_solver("eigen-cg");
  EXPECT_THROW(solver->set_matrix(a.sys.A), std::invalid_argument);
}
