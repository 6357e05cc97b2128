// linalg on the GPU (label gpu): the device assembly equals the host assembly, and the hypre
// backend in device memory solves like eigen-cg (and like hypre in host memory) to solver
// tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "../unit/linalg/linalg_problems.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/poisson_solver.hpp"

using namespace geosph;
using namespace geosph_linalg_test;
using F = linalg::LaplacianForm;

namespace {

class LinalgGpu : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  }
};

template <int D, class Space>
linalg::PoissonSystem assemble(const ParticleProblem<D>& P, F form, DeviceProblem<D>& Q) {
  const auto w = CubicSpline<D>::from_spacing(P.d);
  Q = upload<D>(Space{}, P, w.radius());
  auto in = Q.inputs();
  in.kernel = w;
  in.form = form;
  in.spacing = P.d;
  linalg::PoissonSystem sys;
  linalg::assemble_laplacian<D>(Space{}, in, sys);
  return sys;
}

template <int D>
void check_device_assembly(int n, F form) {
  SCOPED_TRACE(std::string(linalg::to_string(form)) + " " + std::to_string(D) + "D");
  const auto P = make_problem<D>(n, 0.15, false);
  DeviceProblem<D> qd, qh;
  auto dev = assemble<D, exec::Cuda>(P, form, qd);
  auto host = assemble<D, exec::Serial>(P, form, qh);
  ASSERT_EQ(dev.A.space(), exec::MemorySpace::device);
  const auto d = linalg::copy_to(dev.A, exec::MemorySpace::host);
  linalg::validate(d);
  ASSERT_EQ(d.nnz, host.A.nnz);
  double maxrel = 0;
  for (Index i = 0; i <= P.n; ++i) ASSERT_EQ(d.offsets.host(i), host.A.offsets.host(i));
  for (Index i = 0; i < P.n; ++i) {
    double row = 0;  // the row's scale: its largest entry
    for (Index k = host.A.offsets.host(i); k < host.A.offsets.host(i + 1); ++k)
      row = std::max(row, std::abs(double(host.A.values.host(k))));
    for (Index k = host.A.offsets.host(i); k < host.A.offsets.host(i + 1); ++k) {
      ASSERT_EQ(d.cols.host(k), host.A.cols.host(k));
      const double a = d.values.host(k), b = host.A.values.host(k);
      maxrel = std::max(maxrel, std::abs(a - b) / std::max(1e-300, row));
    }
  }
  // Same terms in the same order; only FMA contraction in device code changes the last bits. Measured
  // per entry against the row's largest entry, not against the entry itself: a pair near the kernel
  // edge has a weight ~ (2 - q)^2 whose (2 - q) loses digits by cancellation, so its own relative
  // difference grows like eps / (2 - q) (1.8e-11 / 2.1e-11 on an H100, 2D / 3D, for the jittered
  // lattice here) while its absolute difference stays at rounding level. 1e-12 of the row's scale
  // is still a few thousand ulps.
  EXPECT_LT(maxrel, 1e-12);
  auto lift = exec::to_host(dev.lift);
  for (Index i = 0; i < P.n; ++i) EXPECT_NEAR(lift.host(i), host.lift.host(i), 1e-12 * std::abs(host.lift.host(i)) + 1e-300);
}

// The 24^3 jittered system both device solver tests solve: matrix and right-hand side on the GPU.
struct DeviceSystem {
  ParticleProblem<3> P = make_problem<3>(24, 0.15, false);
  DeviceProblem<3> Q;
  linalg::PoissonSystem sys;
  exec::Array<Real> b;
  DeviceSystem() {
    sys = assemble<3, exec::Cuda>(P, F::morris_lattice_normalised, Q);
    b = exec::Array<Real>(exec::MemorySpace::device, P.n, "b");
    linalg::build_rhs(exec::Cuda{}, sys, exec::View<const Real>(Q.f.view()), b.view());
  }
  /// eigen-cg's solution to 1e-13 (the reference), in device memory.
  exec::Array<Real> reference() const {
    linalg::SolverOptions ro;
    ro.rtol = 1e-13;
    ro.max_iterations = 20000;
    auto ref = linalg::make_poisson_solver("eigen-cg", ro);
    ref->set_matrix(sys.A);  // a device matrix: eigen-cg copies it to the host
    exec::Array<Real> xr(exec::MemorySpace::device, P.n, "xr");
    EXPECT_TRUE(ref->solve(b, xr).converged);
    return xr;
  }
};

/// The options of both device tests: rtol 1e-11, device memory.
linalg::SolverOptions device_options() {
  linalg::SolverOptions o;
  o.rtol = 1e-11;
  o.memory = linalg::SolverMemory::device;
  return o;
}

/// Solves S with solver `name` in device memory into x (converged, fewer than 60 iterations);
/// returns the solver for what the test does next.
std::unique_ptr<linalg::PoissonSolver> solve_on_device(const std::string& name, DeviceSystem& S, exec::Array<Real>& x) {
  auto s = linalg::make_poisson_solver(name, device_options());
  s->set_matrix(S.sys.A);
  const auto r = s->solve(S.b, x);
  std::printf("%s\n", r.summary().c_str());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 60);
  EXPECT_EQ(int(r.history.size()), r.iterations + 1);
  return s;
}

/// |x - y| / |y| of two device vectors, scaled by `factor` on x.
double relative_difference(exec::Array<Real>& x, exec::Array<Real>& y, double factor = 1) {
  auto hx = exec::to_host(x), hy = exec::to_host(y);
  double d = 0, n = 0;
  for (Index i = 0; i < hx.size(); ++i) {
    d += std::pow(factor * hx.host(i) - hy.host(i), 2);
    n += std::pow(hy.host(i), 2);
  }
  return std::sqrt(d / n);
}

}  // namespace

TEST_F(LinalgGpu, DeviceAssemblyEqualsHostAssembly) {
  for (auto f : {F::morris, F::morris_lattice_normalised, F::morris_local_normalised}) {
    check_device_assembly<2>(100, f);
    check_device_assembly<3>(24, f);
  }
}

TEST_F(LinalgGpu, HypreDeviceSolveMatchesEigenCG) {
  if (!linalg::poisson_solver_available("hypre") || !linalg::hypre_has_device())
    GTEST_SKIP() << "no CUDA-built hypre in this build (GEOSPH_HYPRE_CUDA_ROOT)";
  DeviceSystem S;
  const auto& P = S.P;
  const auto& sys = S.sys;
  auto& b = S.b;
  const linalg::SolverOptions o = device_options();
  exec::Array<Real> x(exec::MemorySpace::device, P.n, "x");
  solve_on_device("hypre", S, x);
  exec::Array<Real> xr = S.reference();

  linalg::SolverOptions ho = o;
  ho.memory = linalg::SolverMemory::host;
  auto hst = linalg::make_poisson_solver("hypre", ho);
  hst->set_matrix(sys.A);
  exec::Array<Real> xh(exec::MemorySpace::device, P.n, "xh");
  const auto rh = hst->solve(b, xh);
  std::printf("%s\n", rh.summary().c_str());
  EXPECT_TRUE(rh.converged);

  // |x - x*| / |x*| <= cond(A) |r| / |b|; cond ~ 1e4 at 24^3, residuals 1e-11: <= 1e-7.
  EXPECT_LT(relative_difference(x, xr), 1e-6);
  EXPECT_LT(relative_difference(xh, xr), 1e-6);

  // Warm start and hierarchy reuse on the device: a second matrix, no new setup.
  linalg::SolverOptions reuse = o;
  reuse.setup_interval = 3;
  auto s = linalg::make_poisson_solver("hypre", reuse);
  s->set_matrix(sys.A);
  EXPECT_TRUE(s->solve(b, x).converged);
  s->set_matrix(sys.A);
  const auto r2 = s->solve(b, x);
  EXPECT_FALSE(r2.setup_done);
  EXPECT_LE(r2.iterations, 1);

  // NaN is reported on the device path as well.
  auto hb = exec::to_host(b);
  hb.host(3) = Real(NAN);
  exec::deep_copy(b, hb);
  EXPECT_THROW(s->solve(b, x), linalg::SolveError);
}

// The petsc backend in device memory (a CUDA-built PETSc: scripts/build-petsc-cuda.sh,
// -DGEOSPH_PETSC_CUDA_ROOT): MATAIJCUSPARSE filled from the device CSR, VECCUDA vectors, PCHYPRE's
// BoomerAMG in device memory. The same system as above: the solution equals eigen-cg's to the
// bound the solver tolerance gives; a second matrix of the same pattern refills the values only
// (MatSetValuesCOO), and a changed matrix changes the solution as it must.
TEST_F(LinalgGpu, PetscDeviceSolveMatchesEigenCG) {
  if (!linalg::poisson_solver_available("petsc") || !linalg::petsc_has_device())
    GTEST_SKIP() << "no CUDA-built PETSc in this build (GEOSPH_PETSC_CUDA_ROOT)";
  DeviceSystem S;
  exec::Array<Real> x(exec::MemorySpace::device, S.P.n, "x");
  auto dev = solve_on_device("petsc", S, x);
  exec::Array<Real> xr = S.reference();
  // As for hypre above: cond ~ 1e4 at 24^3, residual 1e-11 of |b|.
  EXPECT_LT(relative_difference(x, xr), 1e-6);

  // The same pattern, values doubled: the solution halves (the values were refilled on the device).
  auto h = linalg::copy_to(S.sys.A, exec::MemorySpace::host);
  for (std::int64_t k = 0; k < h.nnz; ++k) h.values.data()[k] *= 2;
  auto twice = linalg::copy_to(h, exec::MemorySpace::device);
  twice.structure_revision = S.sys.A.structure_revision;
  dev->set_matrix(twice);
  dev->invalidate_setup();
  exec::Array<Real> x2(exec::MemorySpace::device, S.P.n, "x2");
  ASSERT_TRUE(dev->solve(S.b, x2).converged);
  EXPECT_LT(relative_difference(x2, xr, 2), 1e-6);
}
