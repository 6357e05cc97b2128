#pragma once
// Flexible conjugate gradients (Notay 2000, truncation 1) for a symmetric positive (semi-)definite
// operator given as a function, with a variable preconditioner (an inexact inner solve, whose
// result may differ from call to call; plain CG's beta would lose conjugacy with it). The
// operator, the preconditioner and the vectors are the caller's; every vector operation here is an
// exec::for_each / exec::reduce_sum on the caller's Space, so a device caller solves on the device
// with one host result per dot product: four an iteration, (d, A d), |r|, (z, r) and (z, r_old).
//
//   FcgWork w;                                        // kept between solves: no allocation then
//   FcgReport rep = flexible_cg(Space{}, n, fixed, b, x, apply, precondition, rtol, atol, max_it, w);
//     apply(d, q):        q = A d, 0 on the fixed rows
//     precondition(r, z): z ~ M^-1 r, 0 on the fixed rows (r and z are views of w.r and w.z, so
//                         an inner solver that takes arrays may use those)
//
// Rows with fixed[i] != 0 are not unknowns: x keeps its value there and r, z, d are 0 there.
// Used by the pore water's exact projection (fluid/src/water_impl.hpp; docs/fluid.md, "Exact
// projection"), whose operator is G^T V K G + beta A_L, matrix-free, preconditioned by an AMG-PCG
// solve of A_L to a loose tolerance.
#include <algorithm>
#include <cmath>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/types.hpp"

namespace geosph::linalg {

struct FcgReport {
  int iterations = 0;
  double b_norm = 0;
  double residual = 0;     // ||b - A x||_2 at the end
  bool converged = false;  // residual <= max(rtol b_norm, atol)
  bool breakdown = false;  // (d, A d) <= 0 or (z, r) <= 0: stopped instead of dividing
};

/// The work vectors (length n, in the solve's memory space); resized when n or the space changes.
struct FcgWork {
  exec::Array<Real> r, r_old, z, d, q, t;
  void resize(exec::MemorySpace mem, Index n) {
    if (t.size() == n && t.space() == mem) return;
    for (auto* a : {&r, &r_old, &z, &d, &q, &t}) *a = exec::Array<Real>(mem, n, "flexible CG vector");
  }
  std::size_t bytes() const { return 6 * exec::bytes_of(t); }
};

// The vector operations, each a function of the space alone: nvcc does not allow an extended
// __host__ __device__ lambda inside a function template instantiated with the caller's (local)
// lambda types, so flexible_cg itself holds no device lambda.
namespace detail {
template <class Space>
Real fcg_dot(Space s, Index n, exec::View<const Real> a, exec::View<const Real> b, exec::View<Real> t) {
  exec::for_each(s, n, [=] GEOSPH_HD(Index i) { t[i] = a[i] * b[i]; });
  return exec::reduce_sum(s, exec::View<const Real>(t));
}
/// r = b - q off the fixed rows, 0 on them.
template <class Space>
void fcg_residual(Space s, Index n, exec::View<const Index> fixed, exec::View<const Real> b, exec::View<const Real> q,
                  exec::View<Real> r) {
  exec::for_each(s, n, [=] GEOSPH_HD(Index i) { r[i] = fixed[i] ? Real(0) : b[i] - q[i]; });
}
/// x += alpha d, r_old = r, r -= alpha q off the fixed rows.
template <class Space>
void fcg_update(Space s, Index n, exec::View<const Index> fixed, Real alpha, exec::View<const Real> d,
                exec::View<const Real> q, exec::View<Real> x, exec::View<Real> r, exec::View<Real> r_old) {
  exec::for_each(s, n, [=] GEOSPH_HD(Index i) {
    if (fixed[i]) return;
    x[i] += alpha * d[i];
    r_old[i] = r[i];
    r[i] -= alpha * q[i];
  });
}
/// d = z (not z + 0 d: a fresh d may hold anything, NaN included).
template <class Space>
void fcg_copy(Space s, Index n, exec::View<const Real> z, exec::View<Real> d) {
  exec::for_each(s, n, [=] GEOSPH_HD(Index i) { d[i] = z[i]; });
}
/// d = z + beta d.
template <class Space>
void fcg_direction(Space s, Index n, Real beta, exec::View<const Real> z, exec::View<Real> d) {
  exec::for_each(s, n, [=] GEOSPH_HD(Index i) { d[i] = z[i] + beta * d[i]; });
}
}  // namespace detail

/// The dot products' reach: the first `rows` rows of the vectors, their sums combined by `sum`
/// (on MPI ranks the owned rows and the sum over the ranks; the ghost rows the vectors carry are
/// then the apply's to refresh where it reads them). One process: every row, the sum as it is.
struct FcgDots {
  Index rows = -1;                        // -1: all n
  double (*sum)(double, void*) = nullptr;  // nullptr: the local sum
  void* context = nullptr;
};
namespace detail {
template <class Space>
Real fcg_dot(Space s, const FcgDots& g, Index n, exec::View<const Real> a, exec::View<const Real> b, exec::View<Real> t) {
  if (g.rows < 0 && !g.sum) return fcg_dot(s, n, a, b, t);
  const Index m = g.rows < 0 ? n : g.rows;
  // (the product vector cut to the first m rows: reduce_sum runs over the whole view it is given)
  const double local = m > 0 ? double(fcg_dot(s, m, a, b, exec::View<Real>{t.data(), m})) : 0.0;
  return Real(g.sum ? g.sum(local, g.context) : local);
}
}  // namespace detail

/// Solves A x = b on the rows with fixed[i] == 0, from the x given (the warm start), to
/// ||b - A x|| <= max(rtol ||b||, atol) or max_iterations. Never throws: the report says how it ended.
/// `dots`: where the dot products run (FcgDots; one process by default).
template <class Space, class Apply, class Precondition>
FcgReport flexible_cg(Space s, Index n, exec::View<const Index> fixed, exec::View<const Real> b, exec::View<Real> x,
                      Apply&& apply, Precondition&& precondition, double rtol, double atol, int max_iterations,
                      FcgWork& w, const FcgDots& dots = {}) {
  w.resize(Space::memory, n);
  auto r = w.r.view(), r0 = w.r_old.view(), z = w.z.view(), d = w.d.view(), q = w.q.view(), t = w.t.view();
  const exec::View<const Real> rc(r), r0c(r0), zc(z), dc(d), qc(q), xc(x);
  FcgReport rep;
  rep.b_norm = std::sqrt(double(detail::fcg_dot(s, dots, n, b, b, t)));
  apply(xc, q);  // r = b - A x
  detail::fcg_residual(s, n, fixed, b, qc, r);
  const double tol = std::max(rtol * rep.b_norm, atol);
  rep.residual = std::sqrt(double(detail::fcg_dot(s, dots, n, rc, rc, t)));
  if (rep.residual > tol && max_iterations > 0) {
    precondition(rc, z);
    detail::fcg_copy(s, n, zc, d);
    Real zr = detail::fcg_dot(s, dots, n, zc, rc, t);
    rep.breakdown = !(zr > 0);
    while (!rep.breakdown && rep.residual > tol && rep.iterations < max_iterations) {
      apply(dc, q);
      const Real dq = detail::fcg_dot(s, dots, n, dc, qc, t);
      if (!(dq > 0)) {  // not positive on this direction: report, do not divide
        rep.breakdown = true;
        break;
      }
      const Real alpha = zr / dq;
      detail::fcg_update(s, n, fixed, alpha, dc, qc, x, r, r0);
      ++rep.iterations;
      rep.residual = std::sqrt(double(detail::fcg_dot(s, dots, n, rc, rc, t)));
      if (!(rep.residual > tol)) break;
      precondition(rc, z);
      // Flexible CG: beta_k = z_{k+1} . (r_{k+1} - r_k) / (z_k . r_k)
      const Real zr_new = detail::fcg_dot(s, dots, n, zc, rc, t);
      const Real beta = (zr_new - detail::fcg_dot(s, dots, n, zc, r0c, t)) / zr;
      detail::fcg_direction(s, n, beta, zc, d);
      zr = zr_new;
      rep.breakdown = !(zr > 0);
    }
  }
  rep.converged = rep.residual <= tol;
  return rep;
}

}  // namespace geosph::linalg
