// linalg on the GPU (label gpu): the device assembly equals the host assembly, and the hypre
// backend in device memory solves like eigen-cg (and like hypre in host memory) to solver
// tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
  const auto P = make_problem<3>(24, 0.15, false);
  DeviceProblem<3> Q;
  auto sys = assemble<3, exec::Cuda>(P, F::morris_lattice_normalised, Q);
  exec::Array<Real> b(exec::MemorySpace::device, P.n, "b"), x(exec::MemorySpace::device, P.n, "x");
  linalg::build_rhs(exec::Cuda{}, sys, exec::View<const Real>(Q.f.view()), b.view());

  linalg::SolverOptions o;
  o.rtol = 1e-11;
  o.memory = linalg::SolverMemory::device;
  auto dev = linalg::make_poisson_solver("hypre", o);
  dev->set_matrix(sys.A);
  const auto r = dev->solve(b, x);
  std::printf("%s\n", r.summary().c_str());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 60);
  EXPECT_EQ(int(r.history.size()), r.iterations + 1);

  linalg::SolverOptions ro;
  ro.rtol = 1e-13;
  ro.max_iterations = 20000;
  auto ref = linalg::make_poisson_solver("eigen-cg", ro);
  ref->set_matrix(sys.A);  // a device matrix: eigen-cg copies it to the host
  exec::Array<Real> xr(exec::MemorySpace::device, P.n, "xr");
  ASSERT_TRUE(ref->solve(b, xr).converged);

  linalg::SolverOptions ho = o;
  ho.memory = linalg::SolverMemory::host;
  auto hst = linalg::make_poisson_solver("hypre", ho);
  hst->set_matrix(sys.A);
  exec::Array<Real> xh(exec::MemorySpace::device, P.n, "xh");
  const auto rh = hst->solve(b, xh);
  std::printf("%s\n", rh.summary().c_str());
  EXPECT_TRUE(rh.converged);

  auto hx = exec::to_host(x), hr = exec::to_host(xr), hh = exec::to_host(xh);
  double d = 0, dh = 0, nr = 0;
  for (Index i = 0; i < P.n; ++i) {
    d += std::pow(hx.host(i) - hr.host(i), 2);
    dh += std::pow(hh.host(i) - hr.host(i), 2);
    nr += std::pow(hr.host(i), 2);
  }
  // |x - x*| / |x*| <= cond(A) |r| / |b|; cond ~ 1e4 at 24^3, residuals 1e-11: <= 1e-7.
  EXPECT_LT(std::sqrt(d / nr), 1e-6);
  EXPECT_LT(std::sqrt(dh / nr), 1e-6);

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
  const auto P = make_problem<3>(24, 0.15, false);
  DeviceProblem<3> Q;
  auto sys = assemble<3, exec::Cuda>(P, F::morris_lattice_normalised, Q);
  exec::Array<Real> b(exec::MemorySpace::device, P.n, "b"), x(exec::MemorySpace::device, P.n, "x");
  linalg::build_rhs(exec::Cuda{}, sys, exec::View<const Real>(Q.f.view()), b.view());

  linalg::SolverOptions o;
  o.rtol = 1e-11;
  o.memory = linalg::SolverMemory::device;
  auto dev = linalg::make_poisson_solver("petsc", o);
  dev->set_matrix(sys.A);
  const auto r = dev->solve(b, x);
  std::printf("%s\n", r.summary().c_str());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 60);

  linalg::SolverOptions ro;
  ro.rtol = 1e-13;
  ro.max_iterations = 20000;
  auto ref = linalg::make_poisson_solver("eigen-cg", ro);
  ref->set_matrix(sys.A);
  exec::Array<Real> xr(exec::MemorySpace::device, P.n, "xr");
  ASSERT_TRUE(ref->solve(b, xr).converged);
  auto hx = exec::to_host(x), hr = exec::to_host(xr);
  double d = 0, nr = 0;
  for (Index i = 0; i < P.n; ++i) {
    d += std::pow(hx.host(i) - hr.host(i), 2);
    nr += std::pow(hr.host(i), 2);
  }
  // As for hypre above: cond ~ 1e4 at 24^3, residual 1e-11 of |b|.
  EXPECT_LT(std::sqrt(d / nr), 1e-6);

  // The same pattern, values doubled: the solution halves (the values were refilled on the device).
  auto h = linalg::copy_to(sys.A, exec::MemorySpace::host);
  for (std::int64_t k = 0; k < h.nnz; ++k) h.values.data()[k] *= 2;
  auto twice = linalg::copy_to(h, exec::MemorySpace::device);
  twice.structure_revision = sys.A.structure_revision;
  dev->set_matrix(twice);
  dev->invalidate_setup();
  exec::Array<Real> x2(exec::MemorySpace::device, P.n, "x2");
  ASSERT_TRUE(dev->solve(b, x2).converged);
  auto h2 = exec::to_host(x2);
  double e = 0;
  for (Index i = 0; i < P.n; ++i) e += std::pow(2 * h2.host(i) - hr.host(i), 2);
  EXPECT_LT(std::sqrt(e / nr), 1e-6);
}
