// Functions of symmetric matrices (sym_log, sym_log1p, sym_exp, sym_sqrt, sym_apply,
// sym_from_eig) against long double references Q0 f(diag l) Q0^T from the prescribed spectrum.
//
// Error model used for the tolerances (symmetric A, 2-/Frobenius norms): the input rounding and
// the backward error of sym_eig perturb A by dA with ||dA|| <= c eps ||A|| (c ~ 4, see
// sym_eig_test); the Frechet derivative of a matrix function f at symmetric A is bounded by the
// largest divided difference |f(a) - f(b)| / |a - b| over the spectrum, i.e. max |f'| there; f is
// evaluated on the eigenvalues to ~1 ulp and the reconstruction adds ~eps ||f(A)||.
#include "math_reference.hpp"

using namespace math_test;
using geosph::math::sym_apply;
using geosph::math::sym_eig;
using geosph::math::sym_exp;
using geosph::math::sym_from_eig;
using geosph::math::sym_log;
using geosph::math::sym_log1p;
using geosph::math::sym_sqrt;

template <class C>
class MathSymFunc : public ::testing::Test {};
TYPED_TEST_SUITE(MathSymFunc, Configs, CfgNames);

namespace {
constexpr int kCases = 400;
}

TYPED_TEST(MathSymFunc, LogOfDiagonalIsExact) {
  // No rotation: Q is a signed permutation, so log is applied to the exact entries and put back
  // without rounding.
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-8, 8);
  for (int c = 0; c < kCases; ++c) {
    VecT<T, D> d;
    for (int i = 0; i < D; ++i) d(i) = T(std::pow(10.0, u(rng)));
    if (c % 3 == 0) d(D - 1) = d(0);
    const MatT<T, D> A = d.asDiagonal();
    const MatT<T, D> L = sym_log<D>(A);
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) ASSERT_EQ(L(i, j), i == j ? std::log(d(i)) : T(0));
  }
}

TYPED_TEST(MathSymFunc, MultipleOfIdentity) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const MatT<T, D> I = MatT<T, D>::Identity();
  EXPECT_EQ(sym_log<D>(I), (MatT<T, D>::Zero())) << "log I = 0 exactly (undeformed state)";
  EXPECT_EQ(sym_exp<D>(MatT<T, D>(MatT<T, D>::Zero())), I);
  EXPECT_EQ(sym_log1p<D>(MatT<T, D>(MatT<T, D>::Zero())), (MatT<T, D>::Zero()));
  for (T c : {T(0.5), T(3), T(1e-6), T(1e6)}) {
    const MatT<T, D> cI = c * I, logcI = std::log(c) * I, sqrtcI = std::sqrt(c) * I;
    EXPECT_EQ(sym_log<D>(cI), logcI);
    EXPECT_EQ(sym_sqrt<D>(cI), sqrtcI);
  }
}

TYPED_TEST(MathSymFunc, LogMatchesReference) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(21 + D);
  MaxRatio ratio{"sym_log error / (eps (kappa + ||log A||))"};
  for (int c = 0; c < kCases; ++c) {
    // Spectra in [1e-2, 1e2] (kappa up to 1e4), including repeated and near-repeated
    // eigenvalues: log A is unique even where the eigenvectors are not.
    const VecL<D> l = positive_spectrum<D>(c, 2, rng);
    const MatL<D> Q0 = random_rotation<D>(rng);
    const MatT<T, D> A = to_t<T, D>(compose<D>(l, Q0));
    const MatL<D> ref = compose_f<D>(l, Q0, [](LD x) { return std::log(x); });
    const LD err = fro<D>(MatL<D>(to_ld<D>(sym_log<D>(A)) - ref));
    // log' = 1/x: the eigen backward error c eps ||A|| becomes c eps kappa(A); evaluating log
    // and reconstructing add ~eps ||log A||. Largest seen over 20,000 cases: 2.1 (double and
    // float); 6 bounds the c ~ 4 of sym_eig's backward error with margin.
    const LD bound = e * (l.maxCoeff() / l.minCoeff() + max_abs<D>(VecL<D>(l.array().log())));
    ratio.add(err / bound);
    ASSERT_LE(err, 6 * bound) << "case " << c;
  }
}

TYPED_TEST(MathSymFunc, ExpMatchesReference) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(31 + D);
  std::uniform_real_distribution<double> u(-3, 3);
  MaxRatio ratio{"sym_exp error / (eps (1 + ||S||) ||exp S||)"};
  for (int c = 0; c < kCases; ++c) {
    // Hencky strains: eigenvalues in [-3, 3] (stretches e^-3 .. e^3).
    VecL<D> l;
    for (int i = 0; i < D; ++i) l(i) = u(rng);
    if (c % 4 == 1) l(1) = l(0);
    if (c % 4 == 2) l.setConstant(l(0));
    const MatL<D> Q0 = random_rotation<D>(rng);
    const MatT<T, D> S = to_t<T, D>(compose<D>(l, Q0));
    const MatL<D> ref = compose_f<D>(l, Q0, [](LD x) { return std::exp(x); });
    const LD err = fro<D>(MatL<D>(to_ld<D>(sym_exp<D>(S)) - ref));
    // exp' = exp <= ||exp S||: dS ~ c eps ||S|| gives c eps ||S|| ||exp S||; exp and the
    // reconstruction add ~eps ||exp S||. Largest seen over 20,000 cases 1.9; tolerance 6.
    const LD bound = e * (1 + max_abs<D>(l)) * std::exp(l.maxCoeff());
    ratio.add(err / bound);
    ASSERT_LE(err, 6 * bound) << "case " << c;
  }
}

TYPED_TEST(MathSymFunc, LogExpRoundTrips) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(41 + D);
  std::uniform_real_distribution<double> u(-2, 2);
  MaxRatio r1{"log(exp S) - S / (eps (1 + ||S||) e^(l_max - l_min))"};
  MaxRatio r2{"exp(log A) - A / (eps ||A|| (kappa + ||log A||))"};
  for (int c = 0; c < kCases; ++c) {
    VecL<D> l;
    for (int i = 0; i < D; ++i) l(i) = u(rng);
    if (c % 4 == 1) l(1) = l(0);
    if (c % 4 == 2) l.setConstant(l(0));
    const MatT<T, D> S = to_t<T, D>(compose<D>(l, random_rotation<D>(rng)));
    const MatL<D> back = to_ld<D>(sym_log<D>(MatT<T, D>(sym_exp<D>(S))));
    // exp S carries c eps (1 + ||S||) ||exp S|| (previous test), log' <= 1/lambda_min(exp S):
    // the product is c eps (1 + ||S||) e^(l_max - l_min). Largest seen over 20,000 cases 2.3;
    // tolerance 6.
    const LD b1 = e * (1 + max_abs<D>(l)) * std::exp(l.maxCoeff() - l.minCoeff());
    const LD err1 = fro<D>(MatL<D>(back - to_ld<D>(S)));
    r1.add(err1 / b1);
    ASSERT_LE(err1, 6 * b1) << "case " << c;

    const VecL<D> p = positive_spectrum<D>(c, 2, rng);
    const MatT<T, D> A = to_t<T, D>(compose<D>(p, random_rotation<D>(rng)));
    const MatL<D> again = to_ld<D>(sym_exp<D>(MatT<T, D>(sym_log<D>(A))));
    // log A carries c eps (kappa + ||log A||) (LogMatchesReference), exp' <= ||A||: relative
    // error c eps (kappa + ||log A||). Largest seen over 20,000 cases 2.1; tolerance 6.
    const LD b2 = e * max_abs<D>(p) *
                  (p.maxCoeff() / p.minCoeff() + max_abs<D>(VecL<D>(p.array().log())));
    const LD err2 = fro<D>(MatL<D>(again - to_ld<D>(A)));
    r2.add(err2 / b2);
    ASSERT_LE(err2, 6 * b2) << "case " << c;
  }
}

TYPED_TEST(MathSymFunc, Log1pKeepsSmallStrainsAccurate) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(51 + D);
  std::uniform_real_distribution<double> u(-1, 1);
  MaxRatio r{"sym_log1p error / (eps ||E||), ||E|| in 1e-9 .. 1"};
  MaxRatio r_log{"sym_log(I + E) error / (eps ||E||), same E (for comparison)"};
  for (int c = 0; c < kCases; ++c) {
    // E = C - I for strains from 1e-9 to 0.5: eigenvalues scale * [-1, 1].
    const LD scale = std::pow(LD(10), LD(-9 + 9 * (u(rng) + 1) / 2)) * LD(0.5);
    VecL<D> l;
    for (int i = 0; i < D; ++i) l(i) = scale * LD(u(rng));
    if (c % 3 == 1) l(1) = l(0);
    const MatL<D> Q0 = random_rotation<D>(rng);
    const MatT<T, D> E = to_t<T, D>(compose<D>(l, Q0));
    const MatL<D> ref = compose_f<D>(l, Q0, [](LD x) { return std::log1p(x); });
    const LD nE = std::max(max_abs<D>(l), LD(1e-30));
    // log1p' = 1/(1 + x) <= 2 for x >= -1/2: the backward error c eps ||E|| of sym_eig(E) stays
    // c eps ||E||; log1p and the reconstruction add eps ||log(I + E)|| <= 2 eps ||E||. Largest
    // seen over 20,000 cases 5.1; tolerance 8 (= 2 x the c ~ 4 of sym_eig).
    const LD err = fro<D>(MatL<D>(to_ld<D>(sym_log1p<D>(E)) - ref));
    r.add(err / (e * nE));
    ASSERT_LE(err, 8 * e * nE) << "case " << c << " scale " << double(scale);
    const MatT<T, D> IpE = MatT<T, D>::Identity() + E;
    r_log.add(fro<D>(MatL<D>(to_ld<D>(sym_log<D>(IpE)) - ref)) / (e * nE));
  }
}

TYPED_TEST(MathSymFunc, SqrtMatchesReference) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(61 + D);
  MaxRatio r{"sym_sqrt error / (eps sqrt(||A||) (sqrt(kappa) + 1))"};
  for (int c = 0; c < kCases; ++c) {
    const VecL<D> l = positive_spectrum<D>(c, 2, rng);
    const MatL<D> Q0 = random_rotation<D>(rng);
    const MatT<T, D> A = to_t<T, D>(compose<D>(l, Q0));
    const MatT<T, D> R = sym_sqrt<D>(A);
    const MatL<D> ref = compose_f<D>(l, Q0, [](LD x) { return std::sqrt(x); });
    // sqrt' = 1/(2 sqrt x): c eps ||A|| / (2 sqrt(l_min)) = c/2 eps sqrt(||A||) sqrt(kappa),
    // plus eps ||sqrt A|| from evaluation and reconstruction. Largest seen over 20,000 cases
    // 1.4; tolerance 6.
    const LD bound = e * std::sqrt(l.maxCoeff()) * (std::sqrt(l.maxCoeff() / l.minCoeff()) + 1);
    const LD err = fro<D>(MatL<D>(to_ld<D>(R) - ref));
    r.add(err / bound);
    ASSERT_LE(err, 6 * bound) << "case " << c;
    ASSERT_EQ(R, R.transpose()) << "result exactly symmetric";
  }
  // Positive semi-definite with an exact zero eigenvalue: rounding may give -eps ||A||, which is
  // clamped; the result must stay finite and square back to A.
  for (int c = 0; c < 50; ++c) {
    VecL<D> l = positive_spectrum<D>(0, 1, rng);
    l(0) = 0;
    const MatL<D> Q0 = random_rotation<D>(rng);
    const MatT<T, D> A = to_t<T, D>(compose<D>(l, Q0));
    const MatT<T, D> R = sym_sqrt<D>(A);
    ASSERT_TRUE(R.allFinite());
    // sqrt(A)^2 = A: the clamped eigenvalue contributes <= c eps ||A||; 8 eps ||A||.
    ASSERT_LE(fro<D>(MatL<D>(to_ld<D>(MatT<T, D>(R * R)) - to_ld<D>(A))),
              8 * e * max_abs<D>(l));
  }
}

TYPED_TEST(MathSymFunc, ApplyAndFromEig) {
  using T = typename TypeParam::T;
  constexpr int D = TypeParam::D;
  const LD e = eps<T>();
  std::mt19937_64 rng(71 + D);
  struct Square {
    T operator()(T x) const { return x * x; }
  };
  for (int c = 0; c < kCases; ++c) {
    const MatT<T, D> A = to_t<T, D>(
        compose<D>(random_spectrum<D>(kAllSpectra[c % 7], rng), random_rotation<D>(rng)));
    // f(x) = x^2 gives A A. Backward error c eps ||A|| of the decomposition, squared:
    // 2 c eps ||A||^2, plus the rounding of A A itself (~D eps ||A||^2): 12 eps ||A||_F^2.
    const MatT<T, D> A2 = sym_apply<D>(A, Square{});
    const LD nA = fro<D>(to_ld<D>(A));
    ASSERT_LE(fro<D>(MatL<D>(to_ld<D>(A2) - to_ld<D>(A) * to_ld<D>(A))), 12 * e * nA * nA);
    ASSERT_EQ(A2, A2.transpose());
    // sym_from_eig(sym_eig(A)) = A up to the backward error (<= 6 eps, sym_eig_test).
    VecT<T, D> lam;
    MatT<T, D> Q;
    sym_eig<D>(A, lam, Q);
    const MatT<T, D> B = sym_from_eig<D>(lam, Q);
    ASSERT_EQ(B, B.transpose());
    ASSERT_LE(fro<D>(MatL<D>(to_ld<D>(B) - to_ld<D>(A))), 6 * e * nA);
  }
}
