// The assembled particle Laplacian: CSR invariants, exact symmetry, positive definiteness after
// Dirichlet elimination, identical assembly on Serial and OpenMP, an entry checked by hand, and
// the pattern-change detection.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <map>

#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/laplacian_pair.hpp"
#include "linalg_problems.hpp"

using namespace geosph;
using namespace geosph_linalg_test;
using F = linalg::LaplacianForm;

namespace {

template <int D, class Space>
linalg::PoissonSystem assemble(const ParticleProblem<D>& P, F form, DeviceProblem<D>* keep = nullptr) {
  const auto w = CubicSpline<D>::from_spacing(P.d);
  auto Q = upload<D>(Space{}, P, w.radius());
  auto in = Q.inputs();
  in.kernel = w;
  in.form = form;
  in.spacing = P.d;
  linalg::PoissonSystem sys;
  linalg::assemble_laplacian<D>(Space{}, in, sys);
  if (keep) *keep = std::move(Q);
  return sys;
}

Eigen::MatrixXd dense(const linalg::CsrMatrix& A) {
  const Index n = A.rows.local;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index k = A.offsets.host(i); k < A.offsets.host(i + 1); ++k) M(i, A.cols.host(k)) = A.values.host(k);
  return M;
}

template <int D>
void check_symmetric_positive_definite(int n, F form) {
  SCOPED_TRACE(std::string(linalg::to_string(form)) + " " + std::to_string(D) + "D");
  const auto P = make_problem<D>(n, 0.2, false, 11);
  const auto sys = assemble<D, exec::Serial>(P, form);
  linalg::validate(sys.A);
  const Eigen::MatrixXd M = dense(sys.A);
  // Bitwise symmetric: c_ij and c_ji are evaluated from symmetric expressions in a fixed order.
  EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  EXPECT_EQ(llt.info(), Eigen::Success) << "not positive definite";
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
  EXPECT_GT(lmin, 0);
  // Off-diagonals <= 0 (an M-matrix), and rows without Dirichlet neighbours sum to zero up to
  // rounding of the diagonal sum (relative 1e-13 of the diagonal: ~27 terms of similar size).
  for (Index i = 0; i < P.n; ++i) {
    for (Index j = 0; j < P.n; ++j)
      if (j != i) { EXPECT_LE(M(i, j), 0.0); }
    if (P.kind[std::size_t(i)] != Index(linalg::BoundaryKind::dirichlet) && sys.lift.host(i) == 0) {
      EXPECT_NEAR(M.row(i).sum(), 0.0, 1e-13 * M(i, i)) << "row " << i;
    }
  }
}

}  // namespace

TEST(LinalgMatrix, SymmetricPositiveDefiniteAfterDirichletElimination) {
  for (auto f : {F::morris, F::morris_lattice_normalised, F::morris_local_normalised}) {
    check_symmetric_positive_definite<2>(12, f);
    check_symmetric_positive_definite<3>(6, f);
  }
}

TEST(LinalgMatrix, PureNeumannIsSingular) {
  // No Dirichlet particle: the constant is in the null space (A 1 = 0 to rounding).
  auto P = make_problem<2>(10, 0.1, false);
  for (auto& k : P.kind) k = Index(linalg::BoundaryKind::neumann);
  const auto sys = assemble<2, exec::Serial>(P, F::morris_lattice_normalised);
  const Eigen::MatrixXd M = dense(sys.A);
  const Eigen::VectorXd r = M * Eigen::VectorXd::Ones(P.n);
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-13 * M.diagonal().maxCoeff());
}

TEST(LinalgMatrix, EntryAndRightHandSideByHand) {
  const auto P = make_problem<3>(5, 0.2, false, 3);
  const auto sys = assemble<3, exec::Serial>(P, F::morris);
  const auto w = CubicSpline<3>::from_spacing(P.d);
  const double eta2 = std::pow(0.1 * w.h, 2);
  const auto& A = sys.A;
  int checked = 0;
  for (Index i = 0; i < P.n; ++i) {
    if (P.kind[std::size_t(i)] == Index(linalg::BoundaryKind::dirichlet)) {
      ASSERT_EQ(A.row_nnz.host(i), 1);
      EXPECT_DOUBLE_EQ(sys.lift.host(i), A.values.host(A.offsets.host(i)) * P.g[std::size_t(i)]);
      EXPECT_EQ(sys.source_scale.host(i), 0);
      continue;
    }
    EXPECT_EQ(sys.source_scale.host(i), P.V[std::size_t(i)]);
    double diag = 0, lift = 0;
    std::map<Index, double> expect;
    for (Index j = 0; j < P.n; ++j) {
      if (j == i) continue;
      const Vec3 xij = P.x[std::size_t(i)] - P.x[std::size_t(j)];
      const double r = xij.norm();
      if (r >= w.radius()) continue;
      // Morris: V_i V_j (kappa_i + kappa_j) (-(x_ij . grad W)) / (r^2 + eta^2), computed directly.
      const double c = P.V[std::size_t(i)] * P.V[std::size_t(j)] * (P.kappa[std::size_t(i)] + P.kappa[std::size_t(j)]) *
                       (-xij.dot(w.gradient(xij))) / (r * r + eta2);
      diag += c;
      if (P.kind[std::size_t(j)] == Index(linalg::BoundaryKind::dirichlet))
        lift += c * P.g[std::size_t(j)];
      else
        expect[j] = -c;
    }
    expect[i] = diag;
    ASSERT_EQ(A.row_nnz.host(i), Index(expect.size()));
    Index k = A.offsets.host(i);
    for (const auto& [j, v] : expect) {  // std::map: sorted columns, as the CSR
      ASSERT_EQ(A.cols.host(k), j);
      // Same terms, other rounding order: relative 1e-12.
      EXPECT_NEAR(A.values.host(k), v, 1e-12 * std::abs(diag));
      ++k;
    }
    EXPECT_NEAR(sys.lift.host(i), lift, 1e-12 * std::abs(diag) * 2);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(LinalgMatrix, SerialAndOpenMPAreIdentical) {
  for (auto f : {F::morris_lattice_normalised, F::morris_local_normalised}) {
    const auto P2 = make_problem<2>(40, 0.15, false);
    const auto P3 = make_problem<3>(14, 0.15, false);
    auto same = [](const linalg::PoissonSystem& a, const linalg::PoissonSystem& b) {
      ASSERT_EQ(a.A.nnz, b.A.nnz);
      for (Index i = 0; i <= a.A.rows.local; ++i) ASSERT_EQ(a.A.offsets.host(i), b.A.offsets.host(i));
      for (Index k = 0; k < Index(a.A.nnz); ++k) {
        ASSERT_EQ(a.A.cols.host(k), b.A.cols.host(k));
        ASSERT_EQ(a.A.values.host(k), b.A.values.host(k));  // bitwise: each row is one thread's loop
      }
      for (Index i = 0; i < a.A.rows.local; ++i) {
        ASSERT_EQ(a.lift.host(i), b.lift.host(i));
        ASSERT_EQ(a.source_scale.host(i), b.source_scale.host(i));
      }
    };
    same(assemble<2, exec::Serial>(P2, f), assemble<2, exec::OpenMP>(P2, f));
    same(assemble<3, exec::Serial>(P3, f), assemble<3, exec::OpenMP>(P3, f));
  }
}

TEST(LinalgMatrix, RevisionsTellValuesFromPatternChanges) {
  auto P = make_problem<2>(12, 0.1, false);
  const auto w = CubicSpline<2>::from_spacing(P.d);
  auto Q = upload<2>(exec::Serial{}, P, w.radius());
  auto in = Q.inputs();
  in.kernel = w;
  in.spacing = P.d;
  linalg::PoissonSystem sys;
  linalg::assemble_laplacian<2>(exec::Serial{}, in, sys);
  const auto r0 = sys.A.revision, s0 = sys.A.structure_revision;
  for (Index i = 0; i < P.n; ++i) Q.kappa.host(i) *= 2;  // values only
  linalg::assemble_laplacian<2>(exec::Serial{}, in, sys);
  EXPECT_EQ(sys.A.revision, r0 + 1);
  EXPECT_EQ(sys.A.structure_revision, s0);
  Q.kind.host(P.n / 2) = Index(linalg::BoundaryKind::dirichlet);  // one more Dirichlet row
  linalg::assemble_laplacian<2>(exec::Serial{}, in, sys);
  EXPECT_EQ(sys.A.structure_revision, s0 + 1);
  EXPECT_EQ(sys.A.row_nnz.host(P.n / 2), 1);
}

// The optional exchange E_i (an outside at 0, docs/linalg.md): adds V_i E_i to the diagonal of
// unknown rows only, leaves every off-diagonal, the lift and Dirichlet rows as they were, and a
// wrong length is refused.
TEST(LinalgMatrix, ExchangeAddsToTheDiagonalOfUnknownRowsOnly) {
  auto P = make_problem<2>(8, 0.1, false);
  const auto w = CubicSpline<2>::from_spacing(P.d);
  auto Q = upload<2>(exec::Serial{}, P, w.radius());
  auto in = Q.inputs();
  in.kernel = w;
  in.spacing = P.d;
  linalg::PoissonSystem plain, with;
  linalg::assemble_laplacian<2>(exec::Serial{}, in, plain);
  exec::Array<Real> E(exec::MemorySpace::host, P.n, "E");
  for (Index i = 0; i < P.n; ++i) E.host(i) = Real(0.5 + 0.01 * double(i));
  in.exchange = E.view();
  linalg::assemble_laplacian<2>(exec::Serial{}, in, with);
  ASSERT_EQ(plain.A.nnz, with.A.nnz);
  int unknown = 0, dirichlet = 0;
  for (Index i = 0; i < P.n; ++i) {
    const bool dir = Q.kind.host(i) == Index(linalg::BoundaryKind::dirichlet);
    unknown += dir ? 0 : 1;
    dirichlet += dir ? 1 : 0;
    EXPECT_EQ(plain.lift.host(i), with.lift.host(i));
    for (Index k = plain.A.offsets.host(i); k < plain.A.offsets.host(i + 1); ++k) {
      const bool diag = plain.A.cols.host(k) == linalg::GlobalIndex(i);
      const double add = diag && !dir ? double(Q.V.host(i)) * double(E.host(i)) : 0.0;
      // The assembly adds V_i E_i to the same pair sum once: one rounding, far inside 1e-12.
      EXPECT_NEAR(with.A.values.host(k), plain.A.values.host(k) + add, 1e-12 * std::abs(plain.A.values.host(k)) + 1e-300)
          << "row " << i;
    }
  }
  EXPECT_GT(unknown, 0);
  EXPECT_GT(dirichlet, 0);
  exec::Array<Real> short_E(exec::MemorySpace::host, P.n - 1, "E short");
  in.exchange = short_E.view();
  EXPECT_THROW(linalg::assemble_laplacian<2>(exec::Serial{}, in, with), std::invalid_argument);
}

TEST(LinalgMatrix, LatticeMomentAndErrors) {
  // The continuous second moment is 1; at h_inf = 1.99 d the lattice sum is not.
  const double d = 0.01;
  const double m2 = linalg::lattice_second_moment<2>(CubicSpline<2>::from_spacing(d), d, 0.1);
  const double m3 = linalg::lattice_second_moment<3>(CubicSpline<3>::from_spacing(d), d, 0.1);
  std::printf("lattice second moment at h_inf = 1.99 d: 2D %.5f, 3D %.5f\n", m2, m3);
  EXPECT_GT(std::abs(m2 - 1), 0.003);  // seen 1.0051 (2D), 1.0120 (3D): what caps the plain form's error
  EXPECT_GT(std::abs(m3 - 1), 0.003);
  // With a wide kernel (h_inf = 6 d) and tiny eta the lattice sum approaches the integral.
  EXPECT_NEAR(linalg::lattice_second_moment<2>(CubicSpline<2>(6 * d), d, 1e-4), 1.0, 0.01);
  EXPECT_NEAR(linalg::lattice_second_moment<3>(CubicSpline<3>(6 * d), d, 1e-4), 1.0, 0.01);
  EXPECT_THROW(linalg::parse_laplacian_form("nope"), std::invalid_argument);
  EXPECT_EQ(linalg::parse_laplacian_form("morris_local_normalised"), F::morris_local_normalised);
  auto P = make_problem<2>(4, 0, false);
  const auto w = CubicSpline<2>::from_spacing(P.d);
  auto Q = upload<2>(exec::Serial{}, P, w.radius());
  auto in = Q.inputs();
  in.kernel = w;
  linalg::PoissonSystem sys;
  EXPECT_THROW(linalg::assemble_laplacian<2>(exec::Serial{}, in, sys), std::invalid_argument);  // no spacing
}
