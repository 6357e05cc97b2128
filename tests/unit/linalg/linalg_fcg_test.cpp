// linalg::flexible_cg (linalg/include/geosph/linalg/flexible_cg.hpp), matrix-free, on the host
// spaces (the device instantiation runs inside the pore water's exact projection,
// FluidGpu.ExactProjectionMatchesHost). The problem: the 1D Poisson equation -u'' = f on n points
// with u fixed at both ends (the fixed rows), a tridiagonal SPD operator whose exact solution the
// Thomas algorithm gives independently. Checks: (1) with no preconditioner FCG is CG and reaches
// the direct solution to the tolerance; (2) a fixed preconditioner (Jacobi sweeps) cuts the
// iterations, and with a variable one (a different number of sweeps each call) FCG converges to
// the direct solution in fewer iterations than plain PCG's beta allows; (3) the fixed rows keep their values; (4) the warm start from the solution stops at
// once; (5) a negative definite operator is reported as a breakdown, with nothing divided by zero;
// (6) Serial and OpenMP give the same iterates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/linalg/flexible_cg.hpp"

using namespace geosph;

namespace {

constexpr Index n = 101;  // points 0 .. n-1; 0 and n-1 fixed

// y = A x with A the 1D Laplacian 2 x_i - x_{i-1} - x_{i+1} on the interior rows (the fixed values
// enter through b), 0 on the fixed rows; sign -1 makes it negative definite.
template <class Space>
void apply_laplacian(Space s, exec::View<const Index> fixed, exec::View<const Real> x, exec::View<Real> y, Real sign = 1) {
  exec::for_each(s, n, [=](Index i) {
    if (fixed[i]) {
      y[i] = 0;
      return;
    }
    const Real left = fixed[i - 1] ? Real(0) : x[i - 1], right = fixed[i + 1] ? Real(0) : x[i + 1];
    y[i] = sign * (2 * x[i] - left - right);
  });
}

// The direct solution of the interior system by the Thomas algorithm.
std::vector<double> thomas(const std::vector<double>& b) {
  const std::size_t m = b.size();
  std::vector<double> c(m), d(m), u(m);
  c[0] = -0.5, d[0] = b[0] / 2;
  for (std::size_t i = 1; i < m; ++i) {
    const double den = 2 + c[i - 1];
    c[i] = -1 / den;
    d[i] = (b[i] + d[i - 1]) / den;
  }
  u[m - 1] = d[m - 1];
  for (std::size_t i = m - 1; i-- > 0;) u[i] = d[i] - c[i] * u[i + 1];
  return u;
}

struct Problem {
  exec::Array<Index> fixed{exec::MemorySpace::host, n, "fixed"};
  exec::Array<Real> b{exec::MemorySpace::host, n, "b"};
  exec::Array<Real> x{exec::MemorySpace::host, n, "x"};
  std::vector<double> exact;  // interior
  Problem() {
    auto f = fixed.view();
    auto bv = b.view();
    auto xv = x.view();
    std::vector<double> bi;
    const Real left = 1.5, right = -0.5;  // fixed values
    for (Index i = 0; i < n; ++i) {
      f[i] = i == 0 || i == n - 1;
      const double s = std::sin(3.0 * double(i) / double(n - 1)) + 0.2;
      bv[i] = f[i] ? Real(0) : Real(s + (i == 1 ? left : 0) + (i == n - 2 ? right : 0));
      xv[i] = i == 0 ? left : i == n - 1 ? right : Real(0);
      if (!f[i]) bi.push_back(double(bv[i]));
    }
    exact = thomas(bi);
  }
  double error() const {
    double e = 0;
    for (Index i = 1; i < n - 1; ++i) e = std::max(e, std::abs(double(x.view()[i]) - exact[std::size_t(i - 1)]));
    return e;
  }
};

template <class Space>
linalg::FcgReport solve(Problem& pb, int sweeps_min, int sweeps_max, linalg::FcgWork& w, double rtol = 1e-12,
                        Real sign = 1) {
  const exec::View<const Index> fixed(pb.fixed.view());
  int call = 0;
  exec::Array<Real> tmp(exec::MemorySpace::host, n, "jacobi");
  auto precondition = [&](exec::View<const Real> r, exec::View<Real> z) {
    // identity (sweeps 0) or k damped-Jacobi sweeps on A z = r from z = 0, k cycling between the
    // bounds: a different operator at each call.
    const int span = sweeps_max - sweeps_min + 1;
    const int k = sweeps_min + (call++ % span);
    exec::for_each(Space{}, n, [=](Index i) { z[i] = fixed[i] ? Real(0) : (k == 0 ? r[i] : Real(0)); });
    auto t = tmp.view();
    for (int s = 0; s < k; ++s) {
      apply_laplacian(Space{}, fixed, exec::View<const Real>(z), t);
      exec::for_each(Space{}, n, [=](Index i) {
        if (!fixed[i]) z[i] += Real(2.0 / 3.0) * (r[i] - t[i]) / 2;
      });
    }
  };
  return linalg::flexible_cg(
      Space{}, n, fixed, exec::View<const Real>(pb.b.view()), pb.x.view(),
      [&](exec::View<const Real> d, exec::View<Real> y) { apply_laplacian(Space{}, fixed, d, y, sign); }, precondition,
      rtol, 0.0, 10 * int(n), w);
}

}  // namespace

TEST(LinalgFcg, WithoutPreconditionerItIsCgAndReachesTheDirectSolution) {
  Problem pb;
  linalg::FcgWork w;
  const auto rep = solve<exec::Serial>(pb, 0, 0, w);
  EXPECT_TRUE(rep.converged);
  EXPECT_FALSE(rep.breakdown);
  // CG on the 99 interior unknowns: at most 99 iterations in exact arithmetic (the operator has
  // 99 distinct eigenvalues); a few more in floating point.
  EXPECT_LE(rep.iterations, 110);
  EXPECT_LE(rep.residual, 1e-12 * rep.b_norm);
  // the error against the direct solution: at most |r| / lambda_min, with |r| <= 1e-12 |b| (|b| about
  // 8) and lambda_min = 4 sin^2(pi / (2 (n - 1))) = 9.9e-4: 8e-9; the mark 1e-7 leaves round-off room.
  EXPECT_LT(pb.error(), 1e-7) << pb.error();
  EXPECT_EQ(pb.x.view()[0], Real(1.5));
  EXPECT_EQ(pb.x.view()[n - 1], Real(-0.5));
  std::printf("[ measured ] identity: %d iterations, error %.2e against Thomas\n", rep.iterations, pb.error());
}

// Plain PCG (Fletcher-Reeves beta = z_new . r_new / z . r) with the same variable preconditioner,
// on host vectors: the reference that FCG's beta must beat when the preconditioner changes.
int plain_pcg_iterations(int sweeps_min, int sweeps_max) {
  Problem pb;
  const auto f = pb.fixed.view();
  std::vector<double> x(n, 0.0), r(n), z(n), d(n), q(n), t(n);
  auto A = [&](const std::vector<double>& u, std::vector<double>& y) {
    for (Index i = 0; i < n; ++i)
      y[i] = f[i] ? 0.0 : 2 * u[i] - (f[i - 1] ? 0.0 : u[i - 1]) - (f[i + 1] ? 0.0 : u[i + 1]);
  };
  int call = 0;
  auto M = [&]() {
    const int k = sweeps_min + (call++ % (sweeps_max - sweeps_min + 1));
    std::fill(z.begin(), z.end(), 0.0);
    for (int s = 0; s < k; ++s) {
      A(z, t);
      for (Index i = 0; i < n; ++i)
        if (!f[i]) z[i] += (2.0 / 3.0) * (r[i] - t[i]) / 2;
    }
  };
  auto dot = [](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
    return s;
  };
  for (Index i = 0; i < n; ++i) r[i] = double(pb.b.view()[i]);
  const double tol = 1e-12 * std::sqrt(dot(r, r));
  M();
  d = z;
  double zr = dot(z, r);
  int it = 0;
  while (std::sqrt(dot(r, r)) > tol && it < 100 * int(n)) {
    A(d, q);
    const double alpha = zr / dot(d, q);
    for (Index i = 0; i < n; ++i) x[i] += alpha * d[i], r[i] -= alpha * q[i];
    ++it;
    M();
    const double zr_new = dot(z, r);
    for (Index i = 0; i < n; ++i) d[i] = z[i] + zr_new / zr * d[i];
    zr = zr_new;
  }
  return it;
}

TEST(LinalgFcg, APreconditionerCutsTheIterationsAndAVariableOneStillConverges) {
  Problem plain, fixed4, variable;
  linalg::FcgWork w;
  const auto a = solve<exec::Serial>(plain, 0, 0, w);
  const auto b = solve<exec::Serial>(fixed4, 4, 4, w);     // 4 Jacobi sweeps every call: PCG
  const auto c = solve<exec::Serial>(variable, 1, 4, w);   // 1, 2, 3, 4, 1, ... sweeps: a variable one
  for (const auto* r : {&b, &c}) {
    EXPECT_TRUE(r->converged);
    EXPECT_FALSE(r->breakdown);
  }
  // 4 damped-Jacobi sweeps scale the smooth modes by about 4/3 and the rough ones by 1/3: the
  // condition number falls about 4 times, so PCG needs about half CG's iterations.
  EXPECT_LT(b.iterations, 0.7 * a.iterations);
  // With a preconditioner that changes at every call, FCG's beta keeps the directions usable
  // where plain PCG's does not: fewer iterations than PCG with the same sequence of
  // preconditioners (a numpy transcription of both gave 572 against 1250).
  const int pcg = plain_pcg_iterations(1, 4);
  EXPECT_LT(c.iterations, pcg);
  for (const auto* pb : {&fixed4, &variable}) {
    EXPECT_LT(pb->error(), 1e-7) << pb->error();
    EXPECT_EQ(pb->x.view()[0], Real(1.5));
    EXPECT_EQ(pb->x.view()[n - 1], Real(-0.5));
  }
  std::printf("[ measured ] iterations: none %d, 4 Jacobi sweeps %d, 1-4 sweeps (variable) %d against plain PCG's %d; "
              "errors %.2e %.2e\n", a.iterations, b.iterations, c.iterations, pcg, fixed4.error(), variable.error());
}

TEST(LinalgFcg, AWarmStartAtTheSolutionStopsAtOnce) {
  Problem pb;
  linalg::FcgWork w;
  ASSERT_TRUE(solve<exec::Serial>(pb, 1, 4, w, 1e-12).converged);
  const auto again = solve<exec::Serial>(pb, 1, 4, w, 1e-10);
  EXPECT_TRUE(again.converged);
  EXPECT_EQ(again.iterations, 0);
}

TEST(LinalgFcg, ANegativeDefiniteOperatorIsABreakdownNotADivision) {
  Problem pb;
  linalg::FcgWork w;
  const auto rep = solve<exec::Serial>(pb, 0, 0, w, 1e-12, Real(-1));  // -A: (d, A d) < 0
  EXPECT_TRUE(rep.breakdown);
  EXPECT_FALSE(rep.converged);
  EXPECT_EQ(rep.iterations, 0);
  for (Index i = 0; i < n; ++i) EXPECT_TRUE(std::isfinite(double(pb.x.view()[i]))) << i;
}

TEST(LinalgFcg, OpenMPGivesTheSerialIterates) {
  Problem a, b;
  linalg::FcgWork wa, wb;
  // the fixed 4-sweep preconditioner (52 iterations): the variable one's 572 would amplify the
  // reordered sums' round-off into the count
  const auto ra = solve<exec::Serial>(a, 4, 4, wa);
  const auto rb = solve<exec::OpenMP>(b, 4, 4, wb);
  EXPECT_NEAR(ra.iterations, rb.iterations, 1);
  // the dot products are summed in another order: round-off, not bitwise
  for (Index i = 0; i < n; ++i) EXPECT_NEAR(double(a.x.view()[i]), double(b.x.view()[i]), 1e-9) << i;
}

// FcgDots (the exact projection on MPI ranks): dot products over the first rows only, combined
// by a sum hook. The problem carried with 7 rows beyond its n (as a rank's ghost rows) that the
// operator, the right side and the preconditioner fill with 1e30, and a hook that doubles every
// sum (two identical ranks): alpha and beta are ratios of sums, so the iterates must be the plain
// solve's exactly (doubling is exact in floating point), and the rows beyond must not reach them.
TEST(LinalgFcg, DotsOverTheFirstRowsWithASumHookGiveThePlainIterates) {
  Problem plain;
  linalg::FcgWork w0;
  const auto ref = solve<exec::Serial>(plain, 0, 0, w0);
  ASSERT_TRUE(ref.converged);

  constexpr Index extra = 7, m = n + extra;
  Problem pb;
  exec::Array<Index> fixed(exec::MemorySpace::host, m, "fixed");
  exec::Array<Real> b(exec::MemorySpace::host, m, "b"), x(exec::MemorySpace::host, m, "x");
  for (Index i = 0; i < m; ++i) {
    fixed.view()[i] = i < n ? pb.fixed.view()[i] : 0;  // the rows beyond are not fixed: only the dots skip them
    b.view()[i] = i < n ? pb.b.view()[i] : Real(1e30);
    x.view()[i] = i < n ? pb.x.view()[i] : Real(1e30);
  }
  const exec::View<const Index> f(fixed.view());
  int sums = 0;
  linalg::FcgDots dots;
  dots.rows = n;
  dots.context = &sums;
  dots.sum = [](double v, void* c) {
    ++*static_cast<int*>(c);
    return 2 * v;
  };
  linalg::FcgWork w;
  const auto rep = linalg::flexible_cg(
      exec::Serial{}, m, f, exec::View<const Real>(b.view()), x.view(),
      [&](exec::View<const Real> d, exec::View<Real> y) {
        apply_laplacian(exec::Serial{}, exec::View<const Index>{f.data(), n}, exec::View<const Real>{d.data(), n},
                        exec::View<Real>{y.data(), n});
        for (Index i = n; i < m; ++i) y[i] = Real(1e30);
      },
      [&](exec::View<const Real> r, exec::View<Real> z) {
        for (Index i = 0; i < m; ++i) z[i] = i < n ? (f[i] ? Real(0) : r[i]) : Real(1e30);
      },
      1e-12, 0.0, 10 * int(n), w, dots);
  EXPECT_TRUE(rep.converged);
  EXPECT_EQ(rep.iterations, ref.iterations);
  EXPECT_GT(sums, 2 * rep.iterations) << "the hook combines every dot product";
  EXPECT_NEAR(rep.b_norm, std::sqrt(2.0) * ref.b_norm, 1e-12 * ref.b_norm);
  double diff = 0;
  for (Index i = 0; i < n; ++i) diff = std::max(diff, std::abs(double(x.view()[i] - plain.x.view()[i])));
  EXPECT_EQ(diff, 0.0);
}
