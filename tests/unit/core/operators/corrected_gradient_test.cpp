// V1 (validation.md): the corrected gradient of a linear field is exact to round-off, for the TL
// set alone, the UL set alone and the two mixed in one correction matrix, on regular and jittered
// particles, 2D and 3D, at every particle whose correction matrix is invertible (boundary ones
// included: that is the point of the correction).
#include "geosph/core/operators/corrected_gradient.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <Eigen/LU>

#include "geosph/core/neighbours/neighbour_list.hpp"

using namespace geosph;

namespace {

template <int D>
struct Cloud {
  std::vector<Vec<D>> X;
  exec::Array<Vec<D>> x;
  exec::Array<Real> V;
  nbr::NeighbourList list;
  CubicSpline<D> w;
};

template <int D>
Cloud<D> make_cloud(int per_side, double jitter, unsigned seed, const Vec<D>& shift) {
  const double d = 0.01;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * d, jitter * d);
  Cloud<D> c;
  const int nz = D == 3 ? per_side : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < per_side; ++j)
      for (int i = 0; i < per_side; ++i) {
        Vec<D> p;
        p[0] = Real((i + 0.5) * d + u(rng));
        p[1] = Real((j + 0.5) * d + u(rng));
        if constexpr (D == 3) p[2] = Real((k + 0.5) * d + u(rng));
        c.X.push_back(p + shift);
      }
  const Index n = Index(c.X.size());
  c.x = exec::Array<Vec<D>>(exec::MemorySpace::host, n);
  c.V = exec::Array<Real>(exec::MemorySpace::host, n);
  for (Index i = 0; i < n; ++i) {
    c.x.host(i) = c.X[i];
    c.V.host(i) = Real(std::pow(d, D));
  }
  c.w = CubicSpline<D>::from_spacing(Real(d));
  nbr::CellList<D> cells;
  nbr::build_cell_list<D>(exec::Serial{}, exec::View<const Vec<D>>(c.x.view()), c.w.radius(), cells);
  nbr::build_neighbour_list<D>(exec::Serial{}, exec::View<const Vec<D>>(c.x.view()), c.w.radius(), nbr::AllPairs{}, cells, c.list);
  return c;
}

template <int D>
Mat<D> random_matrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2, 2);
  Mat<D> A;
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) A(a, b) = Real(u(rng));
  return A;
}

struct Parity {
  int keep;
  bool operator()(Index i, Index j) const { return ((i + j) & 1) == keep; }
};

// Relative error bound: the sums have ~26 terms of size |A| and L amplifies round-off by its
// condition number (<= 1e4 by construction, ~10 in practice); 1e-11 leaves a margin of ~100 over
// what double rounding gives here and is still ~1e5 below any real inconsistency.
constexpr double tol = 1e-11;

template <int D>
void check_tl_or_ul_alone(double jitter, unsigned seed) {
  auto c = make_cloud<D>(D == 3 ? 8 : 20, jitter, seed, Vec<D>::Zero());
  std::mt19937 rng(seed);
  const Mat<D> A = random_matrix<D>(rng);
  Vec<D> b = Vec<D>::Constant(Real(0.3));
  const Index n = c.list.n;
  exec::Array<Vec<D>> f(exec::MemorySpace::host, n);
  for (Index i = 0; i < n; ++i) f.host(i) = A * c.X[i] + b;
  int corrected = 0;
  for (Index i = 0; i < n; ++i) {
    const Row<D> row{c.list.indices.data(), c.list.offsets.host(i), c.list.offsets.host(i + 1),
                     exec::View<const Vec<D>>(c.x.view()), exec::View<const Real>(c.V.view())};
    Mat<D> L;
    if (!correction_from_moment<D>(moment_matrix<D>(i, row, c.w), L)) continue;
    ++corrected;
    const Mat<D> G = vector_gradient<D>(i, row, exec::View<const Vec<D>>(f.view()), L, c.w);
    ASSERT_LT((G - A).norm(), tol * A.norm()) << "particle " << i;
  }
  EXPECT_EQ(corrected, n) << "every particle of a full block has an invertible correction";
}

template <int D>
void check_mixed_sets(unsigned seed) {
  // T: pairs with even i + j in the reference configuration X; U: odd pairs in the current
  // configuration x = X + c. A translation keeps a linear field linear in both, so the mixed
  // gradient <grad0 f> + <grad f> must still be exact.
  Vec<D> shift = Vec<D>::Constant(Real(0.37));
  auto ref = make_cloud<D>(D == 3 ? 8 : 20, 0.25, seed, Vec<D>::Zero());
  auto cur = make_cloud<D>(D == 3 ? 8 : 20, 0.25, seed, shift);  // same jitter: x = X + shift
  std::mt19937 rng(seed + 1);
  const Mat<D> A = random_matrix<D>(rng);
  const Index n = ref.list.n;
  exec::Array<Vec<D>> f(exec::MemorySpace::host, n);
  exec::Array<Real> g(exec::MemorySpace::host, n);
  const Vec<D> a = A.row(0).transpose();
  for (Index i = 0; i < n; ++i) {
    f.host(i) = A * ref.X[i];
    g.host(i) = a.dot(ref.X[i]) + Real(1.5);
  }
  for (Index i = 0; i < n; ++i) {
    const Row<D> T{ref.list.indices.data(), ref.list.offsets.host(i), ref.list.offsets.host(i + 1),
                   exec::View<const Vec<D>>(ref.x.view()), exec::View<const Real>(ref.V.view())};
    const Row<D> U{cur.list.indices.data(), cur.list.offsets.host(i), cur.list.offsets.host(i + 1),
                   exec::View<const Vec<D>>(cur.x.view()), exec::View<const Real>(cur.V.view())};
    Mat<D> L;
    ASSERT_TRUE(correction_from_moment<D>(moment_matrix<D>(i, T, ref.w, Parity{0}) + moment_matrix<D>(i, U, cur.w, Parity{1}), L));
    const Mat<D> G = vector_gradient<D>(i, T, exec::View<const Vec<D>>(f.view()), L, ref.w, Parity{0}) +
                     vector_gradient<D>(i, U, exec::View<const Vec<D>>(f.view()), L, cur.w, Parity{1});
    ASSERT_LT((G - A).norm(), tol * A.norm()) << "particle " << i;
    const Vec<D> gs = scalar_gradient<D>(i, T, exec::View<const Real>(g.view()), L, ref.w, Parity{0}) +
                      scalar_gradient<D>(i, U, exec::View<const Real>(g.view()), L, cur.w, Parity{1});
    ASSERT_LT((gs - a).norm(), tol * a.norm()) << "particle " << i;
  }
}

}  // namespace

TEST(CorrectedGradient, PatchTestRegular2D) { check_tl_or_ul_alone<2>(0.0, 1); }
TEST(CorrectedGradient, PatchTestJittered2D) { check_tl_or_ul_alone<2>(0.3, 2); }
TEST(CorrectedGradient, PatchTestRegular3D) { check_tl_or_ul_alone<3>(0.0, 3); }
TEST(CorrectedGradient, PatchTestJittered3D) { check_tl_or_ul_alone<3>(0.3, 4); }
TEST(CorrectedGradient, MixedSetsAreExact2D) { check_mixed_sets<2>(5); }
TEST(CorrectedGradient, MixedSetsAreExact3D) { check_mixed_sets<3>(6); }

TEST(CorrectedGradient, UncorrectedGradientIsNotExactAtTheBoundary) {
  // The test above can fail: with L = I the gradient at a boundary particle is far from A.
  auto c = make_cloud<2>(10, 0.0, 7, Vec2::Zero());
  const Mat2 A = Mat2::Identity();
  exec::Array<Vec2> f(exec::MemorySpace::host, c.list.n);
  for (Index i = 0; i < c.list.n; ++i) f.host(i) = A * c.X[i];
  const Row<2> row{c.list.indices.data(), c.list.offsets.host(0), c.list.offsets.host(1),
                   exec::View<const Vec2>(c.x.view()), exec::View<const Real>(c.V.view())};
  const Mat2 G = vector_gradient<2>(0, row, exec::View<const Vec2>(f.view()), Mat2::Identity(), c.w);
  EXPECT_GT((G - A).norm(), 0.1);
}

TEST(CorrectedGradient, IsolatedParticleAndPairFallBackToIdentity) {
  Mat3 L;
  EXPECT_FALSE(correction_from_moment<3>(Mat3::Zero(), L));
  EXPECT_EQ(L, Mat3::Identity());
  // A pair: M = V gradW (x) r_ji is rank one.
  const auto w = CubicSpline<3>(1.0);
  const Vec3 r(0.3, 0.1, 0.0);
  const Mat3 M = -w.gradient(r) * r.transpose();
  EXPECT_FALSE(correction_from_moment<3>(M, L));
  EXPECT_EQ(L, Mat3::Identity());
  EXPECT_TRUE(correction_from_moment<3>(Mat3::Identity() * 2, L));
  EXPECT_NEAR((L - Mat3::Identity() * 0.5).norm(), 0.0, 1e-15);
}

TEST(CorrectedGradient, SmallInverseMatchesEigen) {
  std::mt19937 rng(9);
  for (int t = 0; t < 100; ++t) {
    const Mat3 A = random_matrix<3>(rng);
    Mat3 inv;
    const Real det = invert_small<3>(A, inv);
    EXPECT_NEAR(det, A.determinant(), 1e-12);
    EXPECT_LT((inv * A - Mat3::Identity()).norm(), 1e-10 * A.norm() * inv.norm());
    const Mat2 B = random_matrix<2>(rng);
    Mat2 binv;
    invert_small<2>(B, binv);
    EXPECT_LT((binv * B - Mat2::Identity()).norm(), 1e-10 * B.norm() * binv.norm());
  }
}
