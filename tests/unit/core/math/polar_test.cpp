// polar(F, R, U) against F = R0 U0 built in long double from a random rotation R0 and an SPD U0
// with prescribed stretches (principal values), rounded to T.
//
// Error model for the tolerances: the rounding of F (dF ~ eps ||F||) limits any algorithm to
// ||dU|| <~ sqrt(2) ||dF|| and ||dR|| <~ 2 ||dF|| / (sigma_i + sigma_j) <~ 2 eps kappa
// (kappa = sigma_max / sigma_min). The one-sided Jacobi in polar() reaches that: columns
// orthogonalised to eps, so ||R^T R - I||, ||R U - F|| / ||F|| and ||U - U0|| / ||U0|| are a few
// eps for every kappa, ||R - R0|| a few eps kappa. (An eigen-decomposition of the formed F^T F
// would give O(eps kappa^2) for R: 76 eps at kappa = 10; these tolerances reject it.)
#include "math_reference.hpp"

using namespace math_test;
using geosph::math::det;
using geosph::math::polar;
using geosph::math::sym_eig;

template <class C>
class MathPolar : public ::testing::Test {};
TYPED_TEST_SUITE(MathPolar, Configs, CfgNames);

namespace {
constexpr int kCases = 400;
}

TYPED_TEST(MathPolar, RandomStretchesAndRotations) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(81 + D);
  MaxRatio r_orth{"||R^T R - I||_F / eps"};
  MaxRatio r_rec{"||R U - F||_F / (eps ||F||_F)"};
  MaxRatio r_R{"||R - R0||_F / (eps kappa)"};
  MaxRatio r_U{"||U - U0||_F / (eps ||U0||_F)"};
  MaxRatio r_sw{"one-sided Jacobi sweeps"};
  for (int c = 0; c < kCases; ++c) {
    // Stretches in [1/2, 2] (kappa <= 4), [1/10, 10] (kappa <= 100) and [10^-1.5, 10^1.5]
    // (kappa <= 1000) in turn; the families of positive_spectrum give repeated and near-repeated
    // stretches.
    const LD decades[3] = {std::log10(LD(2)), LD(1), LD(1.5)};
    const VecL<D> s = positive_spectrum<D>(c / 3, decades[c % 3], rng);
    const MatL<D> V = random_rotation<D>(rng);
    const MatL<D> U0 = compose<D>(s, V);
    const MatL<D> R0 = random_rotation<D>(rng);
    const MatT<T, D> F = to_t<T, D>(MatL<D>(R0 * U0));
    MatT<T, D> R, U;
    const int sweeps = polar<D>(F, R, U);
    SCOPED_TRACE("case " + std::to_string(c));
    r_sw.add(sweeps);
    ASSERT_LT(sweeps, geosph::math::kJacobiMaxSweeps) << "stopped on its criterion, not the cap";
    const MatL<D> Rl = to_ld<D>(R), Ul = to_ld<D>(U), Fl = to_ld<D>(F);
    const LD kappa = s.maxCoeff() / s.minCoeff();
    const MatL<D> I = MatL<D>::Identity();
    // Largest seen (20,000 cases per configuration, kappa up to 1000): orthogonality 5.2 eps,
    // reconstruction 3.8 eps, ||R - R0|| 2.2 eps kappa (largest at kappa ~ 1; it grows slower
    // than kappa), ||U - U0|| 3.2 eps; tolerance 8 for all four.
    const LD orth = fro<D>(MatL<D>(Rl.transpose() * Rl - I));
    r_orth.add(orth / e);
    ASSERT_LE(orth, 8 * e);
    ASSERT_NEAR(double(det<D>(Rl)), 1.0, double(8 * e)) << "R must be a proper rotation";
    const LD rec = fro<D>(MatL<D>(Rl * Ul - Fl));
    r_rec.add(rec / (e * fro<D>(Fl)));
    ASSERT_LE(rec, 8 * e * fro<D>(Fl));
    const LD dR = fro<D>(MatL<D>(Rl - R0));
    r_R.add(dR / (e * kappa));
    ASSERT_LE(dR, 8 * e * kappa);
    const LD dU = fro<D>(MatL<D>(Ul - U0));
    r_U.add(dU / (e * fro<D>(U0)));
    ASSERT_LE(dU, 8 * e * fro<D>(U0));
    // U symmetric (exactly, by construction) and positive definite.
    ASSERT_EQ(U, U.transpose());
    VecT<T, D> lu;
    MatT<T, D> Qu;
    sym_eig<D>(U, lu, Qu);
    ASSERT_GT(lu(D - 1), T(0));
  }
}

TYPED_TEST(MathPolar, PureRotationGivesIdentityStretch) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(91 + D);
  MaxRatio r_U{"F = rotation: ||U - I||_F / eps"};
  MaxRatio r_R{"F = rotation: ||R - F||_F / eps"};
  for (int c = 0; c < kCases; ++c) {
    const MatT<T, D> F = to_t<T, D>(random_rotation<D>(rng));
    MatT<T, D> R, U;
    polar<D>(F, R, U);
    // F is orthogonal up to the rounding of its entries (~eps): its columns are already
    // orthogonal to ~eps, the rotations (if any) are O(eps), sigma = 1 + O(eps), so
    // U = I + O(eps) and R = F + O(eps). Largest seen (20,000 cases) 0.9 (U), 2.0 (R);
    // tolerance 6.
    const LD dU = fro<D>(MatL<D>(to_ld<D>(U) - MatL<D>::Identity()));
    const LD dR = fro<D>(MatL<D>(to_ld<D>(R) - to_ld<D>(F)));
    r_U.add(dU / e);
    r_R.add(dR / e);
    ASSERT_LE(dU, 6 * e) << "case " << c;
    ASSERT_LE(dR, 6 * e) << "case " << c;
  }
}

TYPED_TEST(MathPolar, IdentityAndUniformStretch) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  const MatT<T, D> I = MatT<T, D>::Identity();
  MatT<T, D> R, U;
  polar<D>(I, R, U);
  EXPECT_EQ(R, I) << "undeformed state: exact";
  EXPECT_EQ(U, I);
  std::mt19937_64 rng(101 + D);
  for (int c = 0; c < 100; ++c) {
    // F = a R0: U = a I, R = R0 (repeated stretch: C = a^2 I + O(eps a^2)).
    const LD a = std::pow(LD(10), LD(c % 5) - 2);
    const MatL<D> R0 = random_rotation<D>(rng);
    const MatT<T, D> F = to_t<T, D>(MatL<D>(a * R0));
    polar<D>(F, R, U);
    // As for a pure rotation, relative to a (a^2 C is exactly a repeated eigenvalue: V is
    // arbitrary, U must still be a I): tolerance 6 eps.
    ASSERT_LE(fro<D>(MatL<D>(to_ld<D>(U) - a * MatL<D>::Identity())), 6 * e * a);
    ASSERT_LE(fro<D>(MatL<D>(to_ld<D>(R) - R0)), 6 * e);
  }
}
