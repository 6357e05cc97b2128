// Manufactured solutions for the particle Laplacian (docs/linalg.md "Convergence"): the discrete
// solution of div(kappa grad p) = f with mixed Dirichlet/Neumann walls, against the exact p, at
// 2-3 resolutions; the observed order is asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/poisson_solver.hpp"
#include "linalg_problems.hpp"

using namespace geosph;
using namespace geosph_linalg_test;

namespace {

struct Errors {
  double rms = 0, max = 0;
};

template <int D>
Errors solve_error(int n, double jitter, bool frame, linalg::LaplacianForm form) {
  const auto P = make_problem<D>(n, jitter, frame);
  const auto w = CubicSpline<D>::from_spacing(P.d);
  auto Q = upload<D>(exec::Serial{}, P, w.radius());
  auto in = Q.inputs();
  in.kernel = w;
  in.form = form;
  in.spacing = P.d;
  linalg::PoissonSystem sys;
  linalg::assemble_laplacian<D>(exec::Serial{}, in, sys);
  exec::Array<Real> b(exec::MemorySpace::host, P.n), x(exec::MemorySpace::host, P.n);
  linalg::build_rhs(exec::Serial{}, sys, exec::View<const Real>(Q.f.view()), b.view());
  linalg::SolverOptions o;
  o.rtol = 1e-12;  // far below the discretisation error at every resolution used here
  o.max_iterations = 20000;
  auto s = linalg::make_poisson_solver("eigen-cg", o);
  s->set_matrix(sys.A);
  s->solve(b, x);
  Errors e;
  Index m = 0;
  for (Index i = 0; i < P.n; ++i) {
    if (P.kind[std::size_t(i)] == Index(linalg::BoundaryKind::dirichlet)) {
      // Decoupled rows: CG reproduces g to its tolerance (1e-12 relative), far below the errors.
      EXPECT_NEAR(x.host(i), P.g[std::size_t(i)], 1e-9) << "Dirichlet value not reproduced";
      continue;
    }
    const double err = std::abs(x.host(i) - P.exact[std::size_t(i)]);
    e.rms += err * err;
    e.max = std::max(e.max, err);
    ++m;
  }
  e.rms = std::sqrt(e.rms / m);
  return e;
}

template <int D>
std::vector<Errors> table(const std::vector<int>& ns, double jitter, bool frame, linalg::LaplacianForm form) {
  std::vector<Errors> v;
  for (int n : ns) v.push_back(solve_error<D>(n, jitter, frame, form));
  std::printf("%dD %-26s jitter %.2f %-6s:", D, linalg::to_string(form), jitter, frame ? "frame" : "mixed");
  for (std::size_t k = 0; k < v.size(); ++k) {
    std::printf("  n=%d rms %.3e max %.3e", ns[k], v[k].rms, v[k].max);
    if (k) std::printf(" (order %.2f)", std::log(v[k - 1].rms / v[k].rms) / std::log(double(ns[k]) / ns[k - 1]));
  }
  std::printf("\n");
  return v;
}

double order(const std::vector<Errors>& e, const std::vector<int>& ns, std::size_t k) {
  return std::log(e[k - 1].rms / e[k].rms) / std::log(double(ns[k]) / ns[k - 1]);
}

}  // namespace

using F = linalg::LaplacianForm;
const std::vector<int> kN2 = {16, 32, 64}, kN3 = {8, 16, 24};

// Lattice, every wall Dirichlet: the lattice-normalised form is second order (seen 1.95/1.97 in
// 2D, 1.82/1.90 in 3D, the 3D sizes still approach the asymptote); 1.75 leaves room for that.
TEST(LinalgConvergence, LatticeDirichletFrameIsSecondOrder) {
  const auto e2 = table<2>(kN2, 0.0, true, F::morris_lattice_normalised);
  EXPECT_GT(order(e2, kN2, 1), 1.75);
  EXPECT_GT(order(e2, kN2, 2), 1.75);
  const auto e3 = table<3>(kN3, 0.0, true, F::morris_lattice_normalised);
  EXPECT_GT(order(e3, kN3, 2), 1.75);
  EXPECT_LT(e2.back().rms, 5e-5);  // seen 2.5e-5
}

// The plain Morris form at h_inf = 1.99 d approximates c * Laplacian with c != 1 (its lattice sum
// is not the continuous integral): the error stops falling. This is why the normalised form is
// the default. Seen: 2D rms 2.6e-4, 5.3e-4, 6.1e-4 (grows), normalised 2.5e-5 at n = 64.
TEST(LinalgConvergence, PlainMorrisIsInconsistentAtTheDefaultRadius) {
  const auto e = table<2>(kN2, 0.0, true, F::morris);
  EXPECT_LT(order(e, kN2, 2), 0.5);
  EXPECT_GT(e.back().rms, 1e-4);
}

// Lattice with natural Neumann walls (all but the top): first order, because the wall layer's
// truncated support drops part of the tangential flux (docs/linalg.md). Seen 1.16/1.08 (2D) and
// 1.22/1.14 (3D); 0.9 is the bound.
TEST(LinalgConvergence, LatticeNeumannWallsAreFirstOrder) {
  const auto e2 = table<2>(kN2, 0.0, false, F::morris_lattice_normalised);
  EXPECT_GT(order(e2, kN2, 1), 0.9);
  EXPECT_GT(order(e2, kN2, 2), 0.9);
  const auto e3 = table<3>(kN3, 0.0, false, F::morris_lattice_normalised);
  EXPECT_GT(order(e3, kN3, 2), 0.9);
}

// Jittered by 15% of d, Dirichlet frame: the SPH Laplacian is not consistent on disordered
// particles, the solution still converges, slowly. The locally normalised form does better (seen
// orders 0.70/0.74 in 2D, 0.96/0.85 in 3D; the lattice-normalised 0.59/0.54 and 0.84/0.72).
// Bound 0.5 on each step of the local form; its error is below the lattice form's at the finest set.
TEST(LinalgConvergence, JitteredDirichletFrameConvergesSlowly) {
  const auto l2 = table<2>(kN2, 0.15, true, F::morris_local_normalised);
  EXPECT_GT(order(l2, kN2, 1), 0.5);
  EXPECT_GT(order(l2, kN2, 2), 0.5);
  const auto g2 = table<2>(kN2, 0.15, true, F::morris_lattice_normalised);
  EXPECT_LT(l2.back().rms, g2.back().rms);
  const auto l3 = table<3>(kN3, 0.15, true, F::morris_local_normalised);
  EXPECT_GT(order(l3, kN3, 1), 0.5);
  EXPECT_GT(order(l3, kN3, 2), 0.5);
}

// Jittered with Neumann walls: in 2D no form converges at these sizes (rms ~2.5e-2 flat for the
// lattice form, order ~0.3 for the local one); recorded for docs/linalg.md, and bounded so that a
// regression shows: the local form stays below 2e-2 at n = 64 (seen 1.24e-2).
TEST(LinalgConvergence, JitteredNeumannWallsAreRecorded) {
  const auto l2 = table<2>(kN2, 0.15, false, F::morris_local_normalised);
  EXPECT_LT(l2.back().rms, 2e-2);
  EXPECT_LT(l2.back().rms, l2.front().rms);
}
