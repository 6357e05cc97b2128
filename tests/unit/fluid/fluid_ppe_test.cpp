// The PPE through linalg's PoissonSolver (docs/fluid.md "PPE"): every backend of this build gives
// the same pressure on the V6 column (and the hydrostatic one), hierarchy reuse and cold starts
// change the iterations, not the answer, and the options strings are validated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph_test/backends.hpp"
#include "geosph_test/soil_column.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/fluid/ppe.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

struct ColumnRun {
  std::vector<double> p;
  double p_error = 0;  // max |p - rho_w g (H - d/2 - y)| / (rho_w g H), from the surface row
  int setups = 0, iterations = 0;
  std::string backend;
};

ColumnRun run_column(const fluid::PpeOptions& o, int steps) {
  using Space = exec::Serial;
  Spec s;
  s.initial_stress = 1;
  s.H = 0.2;
  s.d = 0.01;
  auto ps = make_particles<2>(s);
  auto solid = make_solid<2, Space>(ps, s);
  auto wp = water_params<2>(s, 1e-5);
  wp.ppe = o;
  auto water = fluid::make_pore_water<2, Space>(solid->particles(), wp);
  coupling::UwpSeepage<2> seep(*water);
  auto cs = coupling::make_coupled_stepper<2, Space>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  ColumnRun r;
  for (int n = 0; n < steps; ++n) {
    cs->step(dt);
    r.setups += seep.last_ppe().setup_done ? 1 : 0;
    r.iterations += seep.last_ppe().iterations;
    EXPECT_TRUE(seep.last_ppe().converged);
  }
  r.backend = seep.last_ppe().backend;
  auto h = solid->host_copy();
  auto p = h.get<Real>(fluid::field::pressure);
  auto x = h.get<Vec2>(geosph::field::position);
  auto wet = h.get<Index>(fluid::field::wet);
  const double scale = s.rho_w * s.g * s.H;
  for (Index i = 0; i < h.size(); ++i) {
    r.p.push_back(p[i]);
    if (!wet[i]) {
      EXPECT_EQ(p[i], 0) << "a dry support particle is not in the PPE";
      continue;
    }
    r.p_error = std::max(r.p_error, std::abs(p[i] - s.rho_w * s.g * (s.H - s.d / 2 - x[i][1])) / scale);
  }
  return r;
}

double max_diff(const ColumnRun& a, const ColumnRun& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.p.size(); ++i) m = std::max(m, std::abs(a.p[i] - b.p[i]));
  return m / (1000 * 9.81 * 0.2);
}

}  // namespace

// Tolerances: the solves stop at |r| <= 1e-10 |b|; the column's condition number (~(H/d)^2 =
// 400) bounds the error of p by ~4e-8 of its scale per step, so backends agree to 1e-6 of
// rho_w g H after 100 steps. The hydrostatic check is V6's 2% (measured ~1e-5 from the surface row).
TEST(FluidPpe, EveryBackendGivesTheSameHydrostaticColumn) {
  fluid::PpeOptions ref_o;
  ref_o.solver = "eigen-cg";
  const ColumnRun ref = run_column(ref_o, 100);
  EXPECT_LT(ref.p_error, 0.02);
  for (const std::string b : {"petsc", "hypre"}) {
    if (!linalg::poisson_solver_available(b)) {
      std::printf("[ measured ] %s not in this build\n", b.c_str());
      continue;
    }
    fluid::PpeOptions o;
    o.solver = b;
    const ColumnRun r = run_column(o, 100);
    EXPECT_EQ(r.backend, b);
    EXPECT_LT(r.p_error, 0.02) << b;
    EXPECT_LT(max_diff(r, ref), 1e-6) << b;
    std::printf("[ measured ] %s: p error %.1e of rho_w g H (surface row), against eigen-cg %.1e, %d PCG iterations in 100 steps\n",
                b.c_str(), r.p_error, max_diff(r, ref), r.iterations);
  }
  EXPECT_EQ(fluid::default_ppe_solver(false), linalg::poisson_solver_available("petsc") ? "petsc"
                                             : linalg::poisson_solver_available("hypre") ? "hypre" : "eigen-cg");
}

// A GPU run's PPE is never solved on a host core without saying so (issue 19): with no CUDA-built
// hypre the device default is refused with a message naming the missing piece and the script;
// a host solver named explicitly is still taken, and its memory is reported as host.
TEST(FluidPpe, DeviceDefaultWithoutCudaHypreIsRefusedNotAHostSolve) {
  fluid::PpeOptions o;  // solver = default
  if (linalg::hypre_has_device()) {
    EXPECT_EQ(fluid::ppe_backend(o, true), "hypre");
    EXPECT_EQ(fluid::ppe_memory("hypre", true), "device");
  } else {
    try {
      (void)fluid::ppe_backend(o, true);
      ADD_FAILURE() << "the device default fell back to a host solver";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("no hypre in device memory"), std::string::npos) << m;
      EXPECT_NE(m.find("scripts/build-hypre-cuda.sh"), std::string::npos) << m;
      EXPECT_NE(m.find("water.ppe.solver = \"eigen-cg\""), std::string::npos) << m;
    }
  }
  o.solver = "eigen-cg";
  EXPECT_EQ(fluid::ppe_backend(o, true), "eigen-cg");
  EXPECT_EQ(fluid::ppe_memory("eigen-cg", true), "host");
  EXPECT_EQ(fluid::ppe_memory(fluid::default_ppe_solver(false), false), "host");
}

// The solver options a run builds its PPE solver from carry the memory ppe_memory names: a petsc
// solver left at `automatic` solves on the host, so a GPU run with a CUDA PETSc must ask for device
// memory (twenty-fifth session: such a run handed host vectors to the device hypre and stopped at
// its first step), and a host run must ask for the host, whatever the build holds.
TEST(FluidPpe, SolverOptionsCarryTheMemoryTheRunUses) {
  fluid::PpeOptions o;
  for (const char* b : {"petsc", "hypre", "eigen-cg"}) {
    EXPECT_EQ(fluid::ppe_solver_options(o, b, false).memory, linalg::SolverMemory::host) << b;
    const bool dev = fluid::ppe_memory(b, true) == "device";
    EXPECT_EQ(fluid::ppe_solver_options(o, b, true).memory, dev ? linalg::SolverMemory::device : linalg::SolverMemory::host)
        << b;
  }
  EXPECT_EQ(fluid::ppe_memory("petsc", true), linalg::petsc_has_device() ? "device" : "host");
  EXPECT_EQ(fluid::ppe_memory("hypre", true), linalg::hypre_has_device() ? "device" : "host");
}

TEST(FluidPpe, HierarchyReuseAndColdStartChangeIterationsNotTheAnswer) {
  const std::string b = fluid::default_ppe_solver(false);
  if (b == "eigen-cg") GTEST_SKIP() << "no AMG backend in this build";
  fluid::PpeOptions every;
  every.solver = b;
  const ColumnRun r1 = run_column(every, 20);
  EXPECT_EQ(r1.setups, 20);
  fluid::PpeOptions reuse = every;
  reuse.setup_interval = 5;
  const ColumnRun r5 = run_column(reuse, 20);
  EXPECT_EQ(r5.setups, 4);  // steps 1, 6, 11, 16
  fluid::PpeOptions cold = every;
  cold.warm_start = false;
  const ColumnRun rc = run_column(cold, 20);
  EXPECT_LT(max_diff(r5, r1), 1e-6);
  EXPECT_LT(max_diff(rc, r1), 1e-6);
  EXPECT_GT(rc.iterations, r1.iterations);  // from 0 a solve needs more iterations than from the last p
  std::printf("[ measured ] %s, 20 steps: iterations %d (setup every step), %d (every 5), %d (cold start)\n", b.c_str(),
              r1.iterations, r5.iterations, rc.iterations);
}

// A wet block whose water touches no Dirichlet row (here: free-surface detection off, the zone on
// the other block only; in a failing slope, a lump of particles that each pass the surface test)
// makes the Laplacian singular: its pressure is fixed only up to a constant. The PPE must find the
// block's rows and hold them at p = 0, leaving the grounded block's solve as it is: hydrostatic
// from the zone row within V6's 2% (the same bound as the column above), and to 1e-9 of rho_w g H
// the pressure of the same block without the floating one beside it (the blocks share no pair,
// so the solves are independent up to the solver's tolerance on the joint residual).
template <class Space>
class FluidPpeFloating : public ::testing::Test {};
TYPED_TEST_SUITE(FluidPpeFloating, geosph_test::HostSpaces, geosph_test::SpaceNames);

TYPED_TEST(FluidPpeFloating, AWetBlockWithoutADirichletRowIsHeldAtZero) {
  const auto both = run_split_column<TypeParam>(true, 20);
  const auto alone = run_split_column<TypeParam>(false, 20);
  EXPECT_TRUE(both.converged);
  EXPECT_EQ(both.right, 80);  // 4 columns of 20 rows
  EXPECT_EQ(both.floating, both.right);  // every wet row right of the strip, none left of it
  EXPECT_EQ(alone.floating, 0);
  const double H = 0.2, d = 0.01, scale = 1000 * 9.81 * H;
  int left = 0;
  for (std::size_t i = 0; i < both.p.size(); ++i) {
    if (!both.wet[i]) continue;
    if (both.x[i] > 10 * d) {
      EXPECT_EQ(both.p[i], 0) << "floating row " << i;
      continue;
    }
    ++left;
    EXPECT_LT(std::abs(both.p[i] - 1000 * 9.81 * (H - d / 2 - both.y[i])), 0.02 * scale) << "row " << i;
    EXPECT_NEAR(both.p[i], alone.p[i], 1e-9 * scale) << "row " << i;
  }
  EXPECT_GT(left, 50);
}

TEST(FluidPpe, OptionsStringsAreValidated) {
  fluid::PpeOptions o;
  o.options = "-amg_strong_threshold 0.5 -amg_coarsen_type 8";
  const auto s = fluid::ppe_solver_options(o, "hypre");
  EXPECT_EQ(s.amg_strong_threshold, 0.5);
  EXPECT_EQ(s.amg_coarsen_type, 8);
  o.options = "-amg_max_levels 4 -amg_agg_num_levels 1 -amg_coarse_relax_type 18 -amg_max_coarse_size 200";
  const auto shape = fluid::ppe_solver_options(o, "hypre");
  EXPECT_EQ(shape.amg_max_levels, 4);
  EXPECT_EQ(shape.amg_agg_num_levels, 1);
  EXPECT_EQ(shape.amg_coarse_relax_type, 18);
  EXPECT_EQ(shape.amg_max_coarse_size, 200);
  o.options = "-amg_strong 0.5";
  EXPECT_THROW(fluid::ppe_solver_options(o, "hypre"), std::invalid_argument);
  o.options = "-amg_pmax";
  EXPECT_THROW(fluid::ppe_solver_options(o, "hypre"), std::invalid_argument);
  o.options = "-amg_pmax four";
  EXPECT_THROW(fluid::ppe_solver_options(o, "hypre"), std::invalid_argument);
  o.options = "-ksp_rtol 1e-9";
  EXPECT_EQ(fluid::ppe_solver_options(o, "petsc").petsc_options, "-ksp_rtol 1e-9");
  EXPECT_THROW(fluid::ppe_solver_options(o, "eigen-cg"), std::invalid_argument);
  o.options.clear();
  o.solver = "superlu";
  EXPECT_THROW(fluid::ppe_backend(o, false), std::invalid_argument);
  o.setup_interval = 0;
  EXPECT_THROW(fluid::ppe_solver_options(o, "petsc"), std::invalid_argument);
}

// check_ppe_solver (issue 26: `check` and `run` agree): a configuration the backend refuses only
// when it first solves is bad input before anything runs; a good one passes.
TEST(FluidPpe, TheSolversConfigurationIsTriedBeforeTheRun) {
  fluid::PpeOptions o;
  o.solver = "eigen-cg";
  EXPECT_NO_THROW(fluid::check_ppe_solver(o, false));
  if (!linalg::poisson_solver_available("petsc")) GTEST_SKIP() << "no PETSc in this build";
  o.solver = "petsc";
  o.options = "-ksp_type cg -pc_type jacobi";
  EXPECT_NO_THROW(fluid::check_ppe_solver(o, false));
  o.options = "-ksp_type bogus";
  try {
    fluid::check_ppe_solver(o, false);
    ADD_FAILURE() << "an unknown KSP type passed";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("water.ppe: the PPE solver 'petsc' refuses its configuration"), std::string::npos) << m;
    EXPECT_NE(m.find("bogus"), std::string::npos) << m;
  }
}
