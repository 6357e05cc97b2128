// Tensor helpers: trace, det, dev, double_contract, symmetrize.
#include "math_reference.hpp"

using namespace math_test;
using geosph::math::det;
using geosph::math::dev;
using geosph::math::double_contract;
using geosph::math::symmetrize;
using geosph::math::trace;

template <class C>
class MathTensor : public ::testing::Test {};
TYPED_TEST_SUITE(MathTensor, Configs, CfgNames);

namespace {
template <class T, int D>
MatT<T, D> random_matrix(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  MatT<T, D> A;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) A(i, j) = T(u(rng));
  return A;
}
}  // namespace

TYPED_TEST(MathTensor, KnownValues) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  MatT<T, D> A;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) A(i, j) = T(1 + i * D + j);  // 1 2 (3) / 3 4 ... small integers
  // All results are small integers or halves/thirds of them: exact, or 1 rounding for /3.
  EXPECT_EQ(trace<D>(A), D == 2 ? T(5) : T(15));
  EXPECT_EQ(det<D>(A), D == 2 ? T(-2) : T(0));
  const MatT<T, D> Dv = dev<D>(A);
  const T m = (D == 2 ? T(5) : T(15)) / T(D);
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) EXPECT_EQ(Dv(i, j), i == j ? A(i, i) - m : A(i, j));
  EXPECT_EQ(double_contract<D>(A, MatT<T, D>(MatT<T, D>::Identity())), trace<D>(A));
  const MatT<T, D> S = symmetrize<D>(A);
  EXPECT_EQ(S(0, 1), T(0.5) * (A(0, 1) + A(1, 0)));
  EXPECT_EQ(S, S.transpose());
}

TYPED_TEST(MathTensor, RandomIdentities) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(3 + D);
  for (int c = 0; c < 300; ++c) {
    const MatT<T, D> A = random_matrix<T, D>(rng), B = random_matrix<T, D>(rng);
    const MatL<D> Al = to_ld<D>(A), Bl = to_ld<D>(B);
    // tr(dev A) = 0: dev subtracts the rounded mean m from each diagonal entry; each subtraction
    // and the re-summation round once (entries <= 2): <= 2 D eps.
    EXPECT_LE(std::fabs(LD(trace<D>(MatT<T, D>(dev<D>(A))))), 2 * D * e);
    // A : B against long double: D^2 products and sums of terms <= 1: <= D^2 eps.
    EXPECT_LE(std::fabs(LD(double_contract<D>(A, B)) - (Al.array() * Bl.array()).sum()), D * D * e);
    // dev A : I = 0 and dev is idempotent up to rounding (trace of dev A is O(eps)).
    const MatT<T, D> I = MatT<T, D>::Identity();
    EXPECT_LE(std::fabs(LD(double_contract<D>(MatT<T, D>(dev<D>(A)), I))), 2 * D * e);
    // det against the long double LU determinant: terms <= 1, D! products of D factors: 8 eps.
    EXPECT_LE(std::fabs(LD(det<D>(A)) - Al.determinant()), 8 * e);
    // symmetrize: exactly symmetric, idempotent, and the symmetric part of A + W (W skew) is A's
    // symmetric part up to one rounding per entry.
    const MatT<T, D> S = symmetrize<D>(A);
    ASSERT_EQ(S, S.transpose());
    ASSERT_EQ(symmetrize<D>(S), S);
    EXPECT_LE((to_ld<D>(S) - (Al + Al.transpose()) / 2).cwiseAbs().maxCoeff(), e);
  }
}
