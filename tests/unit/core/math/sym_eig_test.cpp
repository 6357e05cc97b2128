// sym_eig against prescribed spectra: A = Q0 diag(l) Q0^T built in long double from a random
// rotation Q0, rounded to T (float or double), decomposed in T, checked in long double.
#include "math_reference.hpp"

using namespace math_test;
using geosph::math::kJacobiMaxSweeps;
using geosph::math::sym_eig;

template <class C>
class MathSymEig : public ::testing::Test {};
TYPED_TEST_SUITE(MathSymEig, Configs, CfgNames);

namespace {
constexpr int kCases = 300;  // random cases per spectrum family
}

TYPED_TEST(MathSymEig, PrescribedSpectraRandomRotations) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(1234 + D + 10 * sizeof(T));
  MaxRatio eig_err{"eigenvalue error / (eps ||A||_2)"};
  MaxRatio rec_err{"||Q L Q^T - A||_F / (eps ||A||_F)"};
  MaxRatio orth_err{"||Q^T Q - I||_F / eps"};
  MaxRatio vec_err{"sin(q_i, q0_i) / (eps ||A||_2 / gap_i), separated"};
  MaxRatio sweeps_seen{"Jacobi sweeps"};
  for (Spectrum sp : kAllSpectra) {
    for (int c = 0; c < kCases; ++c) {
      const VecL<D> l = random_spectrum<D>(sp, rng);
      const MatL<D> Q0 = random_rotation<D>(rng);
      const MatT<T, D> A = to_t<T, D>(compose<D>(l, Q0));
      const MatL<D> Ain = to_ld<D>(A);  // the input actually decomposed
      VecT<T, D> lam;
      MatT<T, D> Q;
      const int sweeps = sym_eig<D>(A, lam, Q);
      SCOPED_TRACE(std::string(name(sp)) + " case " + std::to_string(c));
      sweeps_seen.add(sweeps);
      // The cap is never reached: the iteration stopped on its own criterion.
      ASSERT_LT(sweeps, kJacobiMaxSweeps);
      for (int i = 0; i + 1 < D; ++i) ASSERT_GE(lam(i), lam(i + 1)) << "not descending";

      const VecL<D> ls = sorted_desc<D>(l);
      const LD norm2 = max_abs<D>(l);
      // Weyl: each eigenvalue moves by at most ||dA||_2. Rounding A to T contributes
      // <= sqrt(D)/2 eps ||A||_2, the Jacobi rotations (backward stable, O(eps) relative each)
      // a few eps ||A||_2 more. Largest seen over 140,000 random cases per configuration:
      // 2.9 eps ||A||_2; 4 eps bounds it.
      for (int i = 0; i < D; ++i) {
        const LD err = std::fabs(LD(lam(i)) - ls(i));
        eig_err.add(err / (e * norm2));
        ASSERT_LE(err, 4 * e * norm2) << "eigenvalue " << i << ": " << lam(i) << " vs " << ls(i);
      }
      // Backward error of the decomposition (rounding of Q and lambda included): each rotation is
      // orthogonal to O(eps) and the errors of the ~6-15 rotations add up like a random walk.
      // Largest seen over 140,000 cases: 3.4 eps ||A||_F; 6 eps leaves the tail some room while
      // a single wrong rotation (O(1) error) or a sweep cap hit early (O(off(A))) fails at once.
      const MatL<D> Ql = to_ld<D>(Q);
      const VecL<D> ll = to_ld<D>(lam);
      const LD rec = fro<D>(MatL<D>(Ql * ll.asDiagonal() * Ql.transpose() - Ain));
      rec_err.add(rec / (e * fro<D>(Ain)));
      ASSERT_LE(rec, 6 * e * fro<D>(Ain));
      // Orthogonality: same accumulation of the rotations' rounding; the correction form of the
      // update, x' = x - s (y + h x), keeps it at <= 3.7 eps seen (the plain c x - s y form
      // reached 6.5 eps). 6 eps as for the reconstruction.
      const LD orth = fro<D>(MatL<D>(Ql.transpose() * Ql - MatL<D>::Identity()));
      orth_err.add(orth / e);
      ASSERT_LE(orth, 6 * e);
      // det Q - 1 ~ tr(Q^T Q - I) / 2: bounded by the orthogonality error.
      ASSERT_NEAR(double(Ql.determinant()), 1.0, double(6 * e)) << "Q is not a proper rotation";

      // Eigenvectors of well-separated eigenvalues: sin(angle) <= ||dA||_2 / gap (Davis-Kahan),
      // ||dA||_2 a few eps ||A||_2 as above; largest seen over 140,000 cases 3.8 eps ||A||_2 /
      // gap, tolerance 6. Only where the gap exceeds 1e-3 ||A||_2 (in float the near-repeated
      // pair is repeated after rounding, and eigenvectors of a repeated eigenvalue are not
      // unique).
      int order[D];
      for (int i = 0; i < D; ++i) order[i] = i;
      std::sort(order, order + D, [&](int a, int b) { return l(a) > l(b); });
      for (int i = 0; i < D; ++i) {
        LD gap = INFINITY;
        for (int j = 0; j < D; ++j)
          if (j != i) gap = std::min(gap, std::fabs(ls(i) - ls(j)));
        if (gap <= LD(1e-3) * norm2) continue;
        const VecL<D> q = Ql.col(i), q0 = Q0.col(order[i]);
        const LD sin_angle = (q - q.dot(q0) * q0).norm();
        vec_err.add(sin_angle / (e * norm2 / gap));
        ASSERT_LE(sin_angle, 6 * e * norm2 / gap) << "eigenvector " << i;
      }
    }
  }
}

TYPED_TEST(MathSymEig, MultipleOfIdentityIsExact) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  for (T c : {T(1), T(0), T(-3.5), T(1e-30), T(1e20)}) {
    const MatT<T, D> A = c * MatT<T, D>::Identity();
    VecT<T, D> lam;
    MatT<T, D> Q;
    const int sweeps = sym_eig<D>(A, lam, Q);
    EXPECT_EQ(sweeps, 1) << "nothing to rotate: one checking sweep";
    for (int i = 0; i < D; ++i) EXPECT_EQ(lam(i), c);
    EXPECT_EQ(Q, (MatT<T, D>::Identity())) << "c I must give Q = I exactly";
  }
}

TYPED_TEST(MathSymEig, DiagonalInputIsExact) {
  // No off-diagonal: no rotation, only the descending sort; eigenvalues must be bit-exact and Q a
  // signed permutation with det +1.
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-8, 8);
  for (int c = 0; c < kCases; ++c) {
    VecT<T, D> d;
    for (int i = 0; i < D; ++i) d(i) = T((c % 2 ? -1 : 1) * std::pow(10.0, u(rng)));
    if (c % 5 == 0) d(1) = d(0);  // repeated entries
    const MatT<T, D> A = d.asDiagonal();
    VecT<T, D> lam;
    MatT<T, D> Q;
    sym_eig<D>(A, lam, Q);
    VecT<T, D> ds = d;
    std::sort(ds.data(), ds.data() + D, [](T a, T b) { return a > b; });
    EXPECT_EQ(lam, ds);
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) ASSERT_TRUE(Q(i, j) == 0 || std::fabs(Q(i, j)) == 1);
    EXPECT_EQ(Q.determinant(), T(1));
    const MatT<T, D> B = Q * lam.asDiagonal() * Q.transpose();
    EXPECT_EQ(B, A);
  }
}

TYPED_TEST(MathSymEig, UsesTheSymmetricPart) {
  // A + W with W skew has the same symmetric part: the decomposition must be identical.
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  std::mt19937_64 rng(5);
  for (int c = 0; c < 50; ++c) {
    const MatT<T, D> S = to_t<T, D>(compose<D>(random_spectrum<D>(Spectrum::distinct, rng),
                                               random_rotation<D>(rng)));
    MatT<T, D> W = MatT<T, D>::Zero();
    W(0, 1) = T(0.25);
    W(1, 0) = T(-0.25);
    VecT<T, D> l1, l2;
    MatT<T, D> Q1, Q2;
    sym_eig<D>(S, l1, Q1);
    sym_eig<D>(MatT<T, D>(S + W), l2, Q2);
    // S(0,1) +- 0.25 then halved is exact unless |S(0,1)| is far below 0.25 (then 1 ulp of 0.25):
    // compare to the resulting perturbation, 1 ulp of 0.25 -> eps/4 absolute, times 4.
    for (int i = 0; i < D; ++i) EXPECT_NEAR(l1(i), l2(i), double(eps<T>() * (1 + S.norm())));
  }
}

TYPED_TEST(MathSymEig, ExtremeScalesStayFinite) {
  // Off-diagonal many orders below the diagonal difference (tau^2 overflows: rotation angle
  // underflows to 0) and off-diagonal dominating a zero diagonal (45 degree rotation).
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const T big = sizeof(T) == 8 ? T(1e150) : T(1e18);
  const T tiny = sizeof(T) == 8 ? T(1e-150) : T(1e-18);
  MatT<T, D> A = MatT<T, D>::Zero();
  A(0, 0) = big;  // a_11 = 0: the relative threshold is 0, so the rotation is not skipped
  A(0, 1) = A(1, 0) = tiny;
  VecT<T, D> lam;
  MatT<T, D> Q;
  sym_eig<D>(A, lam, Q);
  EXPECT_TRUE(lam.allFinite() && Q.allFinite());
  EXPECT_EQ(lam(0), big);
  for (int i = 1; i < D; ++i) EXPECT_EQ(lam(i), T(0)) << "exact value -tiny^2/big underflows";
  EXPECT_EQ(std::fabs(Q(0, 0)), T(1));

  A.setZero();
  A(0, 1) = A(1, 0) = T(1);
  sym_eig<D>(A, lam, Q);
  EXPECT_TRUE(lam.allFinite() && Q.allFinite());
  EXPECT_NEAR(lam(0), 1.0, 4 * eps<T>());
  EXPECT_NEAR(lam(D - 1), -1.0, 4 * eps<T>());
  EXPECT_LE((Q * lam.asDiagonal() * Q.transpose() - A).norm(), 4 * eps<T>());
}
