// PoissonSolver backends: petsc, hypre (CPU) and eigen-cg agree to solver tolerance; warm start,
// hierarchy reuse, the PETSc options database, and failures (no convergence, NaN, indefinite,
// singular) reported with iterations and residual history.
#include <map>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/poisson_solver.hpp"
#include "linalg_problems.hpp"
#ifdef GEOSPH_TEST_HYPRE_ERRORS
#include <HYPRE_parcsr_ls.h>
#include <HYPRE_utilities.h>
#endif

using namespace geosph;
using namespace geosph_linalg_test;

namespace {

struct Fixture {
  ParticleProblem<3> P;
  DeviceProblem<3> Q;
  linalg::PoissonSystem sys;
  exec::Array<Real> b;
  explicit Fixture(int n = 12, double jitter = 0.15) : P(make_problem<3>(n, jitter, false)) {
    const auto w = CubicSpline<3>::from_spacing(P.d);
    Q = upload<3>(exec::Serial{}, P, w.radius());
    assemble();
    b = exec::Array<Real>(exec::MemorySpace::host, P.n, "b");
    linalg::build_rhs(exec::Serial{}, sys, exec::View<const Real>(Q.f.view()), b.view());
  }
  void assemble() {
    auto in = Q.inputs();
    in.kernel = CubicSpline<3>::from_spacing(P.d);
    in.spacing = P.d;
    linalg::assemble_laplacian<3>(exec::Serial{}, in, sys);
  }
  exec::Array<Real> zeros() const { return exec::Array<Real>(exec::MemorySpace::host, P.n, "x"); }
};

double rel_diff(const exec::Array<Real>& a, const exec::Array<Real>& b) {
  double d = 0, n = 0;
  for (Index i = 0; i < a.size(); ++i) {
    d += std::pow(a.host(i) - b.host(i), 2);
    n += std::pow(b.host(i), 2);
  }
  return std::sqrt(d / n);
}

std::vector<std::string> backends() { return linalg::available_poisson_solvers(); }

linalg::SolverOptions tight() {
  linalg::SolverOptions o;
  o.rtol = 1e-11;
  return o;
}

}  // namespace

TEST(LinalgSolver, BackendsInThisBuild) {
  const auto v = backends();
  EXPECT_TRUE(linalg::poisson_solver_available("eigen-cg"));
  EXPECT_THROW(linalg::make_poisson_solver("nope"), std::invalid_argument);
  linalg::SolverOptions bad;
  bad.setup_interval = 0;
  EXPECT_THROW(linalg::make_poisson_solver("eigen-cg", bad), std::invalid_argument);
}

TEST(LinalgSolver, BackendsAgreeToSolverTolerance) {
  Fixture f;
  // Reference: Eigen's CG far below the backends' tolerance.
  linalg::SolverOptions ref_o;
  ref_o.rtol = 1e-13;
  ref_o.max_iterations = 10000;
  auto ref = linalg::make_poisson_solver("eigen-cg", ref_o);
  ref->set_matrix(f.sys.A);
  auto xr = f.zeros();
  ASSERT_TRUE(ref->solve(f.b, xr).converged);
  for (const auto& name : backends()) {
    SCOPED_TRACE(name);
    auto s = linalg::make_poisson_solver(name, tight());
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    const auto r = s->solve(f.b, x);
    std::printf("%s\n", r.summary().c_str());
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.backend, name);
    EXPECT_TRUE(r.setup_done);
    EXPECT_GT(r.iterations, 0);
    EXPECT_LE(r.final_residual, 1e-11 * r.rhs_norm * 1.01);
    if (name != "eigen-cg") {
      EXPECT_EQ(int(r.history.size()), r.iterations + 1);
      EXPECT_LT(r.iterations, 40) << "AMG-preconditioned CG on 1728 unknowns";
    }
    // |x - x*| / |x*| <= cond(A) |r| / |b|; cond(A) ~ 1e3 here, so 1e-11 residuals give <= 1e-8.
    EXPECT_LT(rel_diff(x, xr), 1e-7);
    // Warm start from the solution: nothing left to do.
    const auto r2 = s->solve(f.b, x);
    EXPECT_TRUE(r2.converged);
    EXPECT_LE(r2.iterations, 1);
    EXPECT_FALSE(r2.setup_done);
  }
}

// Review 2026-12-20 item 9: with a hierarchy reused, the hypre and PETSc backends must apply the
// same preconditioner: BoomerAMG of the set-up matrix, all levels (PETSc's PCHYPRE keeps the matrix
// it converted at set-up; the hypre backend once gave BoomerAMGSolve the new matrix, so its finest
// level smoothed with the new values and the set-up's l1 weights). A symmetric scaling
// D A D (D = 1 + 0.4 sin, SPD kept, factors 0.6 to 1.4) changes the matrix far more than a step
// does, so that two different preconditioners show in the PCG residual history at once. The two
// backends' PCG loops differ (ours against PETSc's KSPCG) only in round-off, so with one
// preconditioner their histories agree to 1e-7 relative over the first iterations (measured: to
// round-off). Before the mend they parted by 10% at the first iteration (1.76 against 1.94 of
// |r0|; 38 against 39 iterations), and by 2e-3 with only PETSc's C/F-ordered sweeps left different.
TEST(LinalgSolver, HypreAndPetscReuseTheSameHierarchy) {
  const auto names = backends();
  if (std::find(names.begin(), names.end(), "hypre") == names.end() ||
      std::find(names.begin(), names.end(), "petsc") == names.end())
    GTEST_SKIP() << "needs both the hypre and the PETSc backend";
  Fixture f(10);
  linalg::CsrMatrix A1 = linalg::copy_to(f.sys.A, exec::MemorySpace::host);
  std::vector<double> s(std::size_t(f.P.n));
  for (Index i = 0; i < f.P.n; ++i) s[std::size_t(i)] = 1 + 0.4 * std::sin(0.7 * double(i));
  for (Index i = 0; i < A1.rows.local; ++i)
    for (Index k = A1.offsets.host(i); k < A1.offsets.host(i + 1); ++k)
      A1.values.host(k) *= Real(s[std::size_t(i)] * s[std::size_t(A1.cols.host(k))]);
  A1.revision += 1;
  std::map<std::string, std::vector<double>> history;
  std::map<std::string, int> iterations;
  for (const std::string name : {"hypre", "petsc"}) {
    linalg::SolverOptions o = tight();
    o.rtol = 1e-10;
    o.setup_interval = 1000;  // set up once, on the first matrix
    o.record_history = true;
    auto sol = linalg::make_poisson_solver(name, o);
    sol->set_matrix(f.sys.A);
    auto x = f.zeros();
    ASSERT_TRUE(sol->solve(f.b, x).converged) << name;
    sol->set_matrix(A1);
    auto x1 = f.zeros();
    const auto r = sol->solve(f.b, x1);
    ASSERT_TRUE(r.converged) << name;
    ASSERT_FALSE(r.setup_done) << name << ": the hierarchy was rebuilt";
    history[name] = r.history;
    iterations[name] = r.iterations;
  }
  EXPECT_EQ(iterations["hypre"], iterations["petsc"]);
  const auto& h = history["hypre"];
  const auto& p = history["petsc"];
  ASSERT_GE(h.size(), 4u);
  ASSERT_GE(p.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_NEAR(h[k] / h[0], p[k] / p[0], 1e-7 * (h[k] / h[0])) << "iteration " << k << ": " << h[k] << " vs " << p[k];
}

TEST(LinalgSolver, HierarchyReuseOverSlowlyChangingMatrices) {
  for (const auto& name : backends()) {
    if (name == "eigen-cg") continue;
    SCOPED_TRACE(name);
    Fixture f(10);
    linalg::SolverOptions o = tight();
    o.rtol = 1e-9;
    o.setup_interval = 4;
    auto s = linalg::make_poisson_solver(name, o);
    auto fresh = linalg::make_poisson_solver(name, tight());
    auto x = f.zeros();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    int setups = 0, reused_its = 0, fresh_its = 0;
    for (int step = 0; step < 8; ++step) {
      if (step) {  // move particles by 1% of d: values change, the pattern does not
        for (Index i = 0; i < f.P.n; ++i)
          for (int k = 0; k < 3; ++k) f.Q.x.host(i)[k] += Real(u(rng) * f.P.d);
        f.assemble();
      }
      s->set_matrix(f.sys.A);
      const auto r = s->solve(f.b, x);
      EXPECT_TRUE(r.converged);
      setups += r.setup_done;
      reused_its += r.iterations;
      fresh->set_matrix(f.sys.A);
      auto x2 = f.zeros();
      fresh_its += fresh->solve(f.b, x2).iterations;
    }
    EXPECT_EQ(setups, 2);  // steps 0 and 4
    // Reusing the hierarchy (and warm starts) must not cost more than twice the fresh iterations.
    EXPECT_LE(reused_its, 2 * fresh_its);
  }
}

// The hypre backend's hierarchy shape (SolverOptions amg_max_levels, amg_agg_num_levels,
// amg_coarse_relax_type, amg_max_coarse_size) reaches hypre: a two-level hierarchy with l1-Jacobi
// on its (large) coarse level converges to the same tolerance in more iterations than the full
// one (1728 unknowns; measured 8 and 23 here), and aggressive coarsening on the first level still
// converges. An option that did not reach hypre would leave the counts equal.
TEST(LinalgSolver, HypreHierarchyShapeOptions) {
  if (!linalg::poisson_solver_available("hypre")) GTEST_SKIP() << "no hypre in this build";
  Fixture f;
  auto solve = [&](auto set) {
    linalg::SolverOptions o = tight();
    set(o);
    auto s = linalg::make_poisson_solver("hypre", o);
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    const auto r = s->solve(f.b, x);
    EXPECT_TRUE(r.converged) << r.reason;
    return r.iterations;
  };
  const int full = solve([](linalg::SolverOptions&) {});
  const int two_levels = solve([](linalg::SolverOptions& o) {
    o.amg_max_levels = 2;
    o.amg_coarse_relax_type = 18;
  });
  EXPECT_GT(two_levels, full) << "full " << full << ", two levels " << two_levels;
  const int aggressive = solve([](linalg::SolverOptions& o) { o.amg_agg_num_levels = 1; });
  EXPECT_GT(aggressive, 0);
  const int coarse_100 = solve([](linalg::SolverOptions& o) {
    o.amg_max_coarse_size = 100;
    o.amg_coarse_relax_type = 18;
  });
  EXPECT_GT(coarse_100, 0);
}

TEST(LinalgSolver, PetscOptionsDatabase) {
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no PETSc in this build";
  Fixture f;
  auto iterations = [&](const std::string& opts) {
    linalg::SolverOptions o = tight();
    o.petsc_options = opts;
    auto s = linalg::make_poisson_solver("petsc", o);
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    return s->solve(f.b, x).iterations;
  };
  const int tight_its = iterations("");
  const int loose_its = iterations("-ksp_rtol 1e-3");
  EXPECT_LT(loose_its, tight_its);
  // A different AMG setting through the database still converges.
  EXPECT_GT(iterations("-pc_hypre_boomeramg_coarsen_type Falgout -pc_hypre_boomeramg_strong_threshold 0.5"), 0);
  // Too few iterations: a reported failure with the history.
  try {
    iterations("-ksp_max_it 2");
    ADD_FAILURE() << "no exception";
  } catch (const linalg::SolveError& e) {
    EXPECT_FALSE(e.report().converged);
    EXPECT_EQ(e.report().iterations, 2);
    EXPECT_EQ(e.report().history.size(), 3u);
    EXPECT_NE(std::string(e.what()).find("DIVERGED_ITS"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("residual history"), std::string::npos) << e.what();
  }
  // A bad value: a clear error naming the option string.
  try {
    iterations("-ksp_rtol abc");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("petsc"), std::string::npos) << e.what();
  }
  // The solver's options stay private: a later solver does not see "-ksp_max_it 2".
  EXPECT_EQ(iterations(""), tight_its);
}

TEST(LinalgSolver, NotConvergedIsReportedWithHistory) {
  Fixture f;
  for (const auto& name : backends()) {
    SCOPED_TRACE(name);
    linalg::SolverOptions o = tight();
    o.max_iterations = 2;
    auto s = linalg::make_poisson_solver(name, o);
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    EXPECT_THROW(s->solve(f.b, x), linalg::SolveError);
    o.throw_on_failure = false;
    auto q = linalg::make_poisson_solver(name, o);
    q->set_matrix(f.sys.A);
    auto x2 = f.zeros();
    const auto r = q->solve(f.b, x2);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, 2);
    EXPECT_FALSE(r.reason.empty());
    if (name != "eigen-cg") { EXPECT_EQ(r.history.size(), 3u); }
  }
}

TEST(LinalgSolver, NanInTheRightHandSideIsReported) {
  Fixture f(6);
  for (const auto& name : backends()) {
    SCOPED_TRACE(name);
    auto s = linalg::make_poisson_solver(name, tight());
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    f.b.host(7) = Real(NAN);
    try {
      s->solve(f.b, x);
      ADD_FAILURE() << "no exception";
    } catch (const linalg::SolveError& e) {
      EXPECT_FALSE(e.report().converged);
      EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
    }
    f.b.host(7) = 0;
  }
}

TEST(LinalgSolver, NegatedMatrixIsReportedNotPositiveDefinite) {
  Fixture f(6);
  for (Index k = 0; k < Index(f.sys.A.nnz); ++k) f.sys.A.values.host(k) *= -1;
  for (const auto& name : backends()) {
    SCOPED_TRACE(name);
    auto s = linalg::make_poisson_solver(name, tight());
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    try {
      s->solve(f.b, x);
      ADD_FAILURE() << "no exception";
    } catch (const linalg::SolveError& e) {
      EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos) << e.what();
    }
  }
}

TEST(LinalgSolver, IndefiniteWithPositiveDiagonalIsReported) {
  // A - s I with s half the smallest diagonal: the diagonal stays positive, but the smallest
  // eigenvalues (O(d^2) of the diagonal) turn negative. Eigen's CG has no such check: skipped.
  Fixture f(6);
  double dmin = 1e300;
  for (Index i = 0; i < f.P.n; ++i)
    for (Index k = f.sys.A.offsets.host(i); k < f.sys.A.offsets.host(i + 1); ++k)
      if (f.sys.A.cols.host(k) == i) dmin = std::min(dmin, double(f.sys.A.values.host(k)));
  for (Index i = 0; i < f.P.n; ++i)
    for (Index k = f.sys.A.offsets.host(i); k < f.sys.A.offsets.host(i + 1); ++k)
      if (f.sys.A.cols.host(k) == i) f.sys.A.values.host(k) -= Real(0.5 * dmin);
  for (const auto& name : backends()) {
    if (name == "eigen-cg") continue;
    SCOPED_TRACE(name);
    linalg::SolverOptions o = tight();
    o.max_iterations = 200;
    o.throw_on_failure = false;
    auto s = linalg::make_poisson_solver(name, o);
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    const auto r = s->solve(f.b, x);
    EXPECT_FALSE(r.converged) << r.summary();
    EXPECT_FALSE(r.history.empty());
  }
}

TEST(LinalgSolver, PureNeumannWithAnInconsistentRightHandSideFails) {
  Fixture f(6);
  for (auto& k : f.P.kind) k = Index(linalg::BoundaryKind::neumann);
  f.Q.kind = to_array(f.P.kind, exec::MemorySpace::host);
  f.assemble();
  for (Index i = 0; i < f.P.n; ++i) f.b.host(i) = 1;  // not orthogonal to the null space (constants)
  for (const auto& name : backends()) {
    SCOPED_TRACE(name);
    linalg::SolverOptions o = tight();
    o.max_iterations = 300;
    o.throw_on_failure = false;
    auto s = linalg::make_poisson_solver(name, o);
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    linalg::SolveReport r;
    try {
      r = s->solve(f.b, x);
    } catch (const std::runtime_error& e) {  // a backend error on the singular coarse grid is fine too
      SUCCEED() << e.what();
      continue;
    }
    EXPECT_FALSE(r.converged) << r.summary();
  }
}

TEST(LinalgSolver, HypreDeviceMemoryNeedsACudaHypre) {
  if (!linalg::poisson_solver_available("hypre")) GTEST_SKIP() << "no hypre in this build";
  if (linalg::hypre_has_device()) GTEST_SKIP() << "CUDA-built hypre: tested in tests/gpu";
  linalg::SolverOptions o;
  o.memory = linalg::SolverMemory::device;
  EXPECT_THROW(linalg::make_poisson_solver("hypre", o), std::invalid_argument);
}

#ifdef GEOSPH_TEST_HYPRE_ERRORS
// hypre's error flag is process-wide and sticky: once set (by any failed hypre call), every later
// hypre call returns it until HYPRE_ClearAllErrors. Before this was handled, one diverging
// explicit-drag column of CouplingV7.ImplicitDragStableWhereExplicitDiverges (a BoomerAMG failure
// inside PETSc's PCHYPRE) made every later PCHYPRE in the process fail at HYPRE_BoomerAMGCreate.
// Here the flag is set the simplest way (an argument error) and both hypre-based backends must
// still set up and solve, twice (after set-up and with the hierarchy reused).
TEST(LinalgSolver, AStaleHypreErrorDoesNotFailLaterSolves) {
  Fixture f(6);
  for (const auto& name : backends()) {
    if (name == "eigen-cg") continue;
    SCOPED_TRACE(name);
    EXPECT_NE(HYPRE_BoomerAMGSetMaxIter(nullptr, 1), 0);
    ASSERT_NE(HYPRE_GetError(), 0) << "the flag did not stick: this test would show nothing";
    auto s = linalg::make_poisson_solver(name, tight());
    s->set_matrix(f.sys.A);
    auto x = f.zeros();
    EXPECT_TRUE(s->solve(f.b, x).converged);
    EXPECT_NE(HYPRE_BoomerAMGSetMaxIter(nullptr, 1), 0);
    auto y = f.zeros();
    EXPECT_TRUE(s->solve(f.b, y).converged);
  }
}
#endif
