// Hencky elasticity, the B_e <-> principal helpers and the tensor-level stress update
// (method.md §4), float and double:
//  - moduli conversions; principal stress/strain maps are inverse to each other;
//  - B_e = Q diag(exp(2 eps)) Q^T: principal_state recovers eps and Q, rebuild is identity;
//    B_e = I gives tau = 0 exactly (undeformed / rigidly rotated state);
//  - hencky_kirchhoff of a rotated diagonal B_e is the rotated principal stress;
//  - plane strain (2x2 block + zz) equals 3D with a block-diagonal B_e;
//  - stress_update: elastic mode keeps B_e bit-exact; plastic modes give a B_e whose Hencky
//    stress is the returned tau, with the trial eigenvectors; objectivity
//    stress_update(R B R^T) = R stress_update(B) R^T for every model;
//  - ElasticOnly returns the trial state.
// Tolerances: relative c eps with c from the eigen-solver's backward error (~4 eps ||B||,
// core/math tests) times the Hencky moduli; stated per check.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "geosph/solid/constitutive/constitutive.hpp"

namespace {

using namespace geosph::solid;
using geosph::math::MatT;
using geosph::math::VecT;

template <class T>
class ConstitutiveElastic : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
struct ScalarNames {
  template <class T>
  static std::string GetName(int) {
    return sizeof(T) == 8 ? "double" : "float";
  }
};
TYPED_TEST_SUITE(ConstitutiveElastic, Scalars, ScalarNames);

template <class T>
MatT<T, 3> random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0, 1);
  Eigen::Quaternion<double> q(n01(rng), n01(rng), n01(rng), n01(rng));
  q.normalize();
  return q.toRotationMatrix().cast<T>();
}
template <class T>
MatT<T, 2> random_rotation2(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-3.14159, 3.14159);
  const double a = U(rng);
  MatT<T, 2> R;
  R << T(std::cos(a)), T(-std::sin(a)), T(std::sin(a)), T(std::cos(a));
  return R;
}
template <class E>
auto max_abs(const Eigen::MatrixBase<E>& A) {
  return A.cwiseAbs().maxCoeff();
}

TEST(ConstitutiveElasticModuli, Conversions) {
  const Elastic el = Elastic::from_E_nu(5e10, 0.25);
  EXPECT_NEAR(el.E(), 5e10, 1e-15 * 5e10);
  EXPECT_NEAR(el.nu(), 0.25, 1e-15);
  EXPECT_NEAR(el.K, 5e10 / (3 * 0.5), 1e-15 * el.K);
  EXPECT_NEAR(el.G, 5e10 / 2.5, 1e-15 * el.G);
  EXPECT_NEAR(el.lambda(), 5e10 * 0.25 / (1.25 * 0.5), 1e-15 * el.K);
  EXPECT_NEAR(el.p_modulus(), el.lambda() + 2 * el.G, 1e-15 * el.K);
}

TYPED_TEST(ConstitutiveElastic, PrincipalMapsAreInverse) {
  using T = TypeParam;
  const auto el = ElasticT<T>::from_E_nu(T(2e7), T(0.3));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  const T eps = geosph::math::epsilon<T>();
  for (int it = 0; it < 200; ++it) {
    const VecT<T, 3> e(T(U(rng) * 1e-2), T(U(rng) * 1e-2), T(U(rng) * 1e-2));
    const VecT<T, 3> t = hencky_principal_stress(e, el);
    // tau_i = lambda tr + 2 G eps_i = K tr + 2 G dev_i
    const T tr = e.sum();
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(t(i), el.K * tr + 2 * el.G * (e(i) - tr / 3), 8 * eps * el.K * 3e-2);
    const VecT<T, 3> e2 = hencky_principal_strain(t, el);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e2(i), e(i), 16 * eps * 1e-2);
  }
}

TYPED_TEST(ConstitutiveElastic, PrincipalStateRoundTripAndUndeformed) {
  using T = TypeParam;
  const auto el = ElasticT<T>::from_E_nu(T(2e7), T(0.3));
  const T eps = geosph::math::epsilon<T>();
  // B_e = I: eps = 0 and tau = 0 exactly
  EXPECT_EQ(hencky_kirchhoff<T>(MatT<T, 3>::Identity(), el), (MatT<T, 3>::Zero()));
  T tzz = T(1);
  EXPECT_EQ(hencky_kirchhoff<T>(MatT<T, 2>::Identity(), T(1), el, tzz), (MatT<T, 2>::Zero()));
  EXPECT_EQ(tzz, T(0));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int it = 0; it < 200; ++it) {
    const double mag = std::pow(10.0, -4 + 3.5 * (U(rng) + 1) / 2);  // up to ~30% strain
    const VecT<T, 3> e(T(U(rng) * mag), T(U(rng) * mag), T(U(rng) * mag));
    const MatT<T, 3> R = random_rotation<T>(rng);
    const MatT<T, 3> B = Be_from_principal<T, 3>(e, R);
    const auto ps = principal_state(B);
    // principal values come back (descending) — compare as sorted sets
    VecT<T, 3> es = e;
    std::sort(es.data(), es.data() + 3, [](T a, T b) { return a > b; });
    const T bmax = B.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ps.eps(i), es(i), 16 * eps * bmax);
    // rebuild with the recovered vectors reproduces B
    EXPECT_LE(max_abs(Be_from_principal<T, 3>(ps.eps, ps.Q) - B), 16 * eps * bmax);
    // hencky_kirchhoff(B) = R diag(tau(e)) R^T
    const MatT<T, 3> tau = hencky_kirchhoff(B, el);
    const MatT<T, 3> ref = tensor_from_principal<T, 3>(hencky_principal_stress(e, el), R);
    EXPECT_LE(max_abs(tau - ref), 32 * eps * (3 * el.K + 2 * el.G) * bmax);
  }
}

TYPED_TEST(ConstitutiveElastic, PlaneStrainEqualsBlockDiagonal3D) {
  using T = TypeParam;
  const auto el = ElasticT<T>::from_E_nu(T(2e7), T(0.3));
  const auto mc = MohrCoulombT<T>::make(el, T(1e4), T(0.5), T(0.2), T(-2e5), T(2e3));
  const T eps = geosph::math::epsilon<T>();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int it = 0; it < 200; ++it) {
    const double mag = std::pow(10.0, -4 + 2.5 * (U(rng) + 1) / 2);
    const VecT<T, 3> e(T(U(rng) * mag), T(U(rng) * mag), T(U(rng) * mag));
    const MatT<T, 2> R2 = random_rotation2<T>(rng);
    const MatT<T, 2> B2 = Be_from_principal<T, 2>(e, R2);
    const T bzz = Be_zz_from_principal(e);
    MatT<T, 3> B3 = MatT<T, 3>::Zero();
    B3.template block<2, 2>(0, 0) = B2;
    B3(2, 2) = bzz;
    T tzz;
    const MatT<T, 2> t2 = hencky_kirchhoff(B2, bzz, el, tzz);
    const MatT<T, 3> t3 = hencky_kirchhoff(B3, el);
    const T tol = 32 * eps * (3 * el.K + 2 * el.G) * B3.cwiseAbs().maxCoeff();
    EXPECT_LE(max_abs(t2 - t3.template block<2, 2>(0, 0)), tol);
    EXPECT_NEAR(tzz, t3(2, 2), tol);
    EXPECT_NEAR(t3(0, 2), T(0), tol);
    const auto u2 = stress_update(mc, B2, bzz, T(0.01));
    const auto u3 = stress_update(mc, B3, T(0.01));
    ASSERT_EQ(u2.mode, u3.mode);
    EXPECT_LE(max_abs(u2.tau - u3.tau.template block<2, 2>(0, 0)), tol);
    EXPECT_NEAR(u2.tau_zz, u3.tau(2, 2), tol);
    EXPECT_LE(max_abs(u2.Be - u3.Be.template block<2, 2>(0, 0)), 32 * eps * B3.norm());
    EXPECT_NEAR(u2.Be_zz, u3.Be(2, 2), 32 * eps * B3.norm());
    EXPECT_NEAR(u2.eps_p, u3.eps_p, 64 * eps * B3.cwiseAbs().maxCoeff());
  }
}

/// stress_update for one model: consistency and objectivity.
template <class T, class Model>
void check_update(const Model& m, std::mt19937_64& rng, int& n_elastic, int& n_plastic) {
  const T eps = geosph::math::epsilon<T>();
  std::uniform_real_distribution<double> U(-1, 1);
  const double mag = std::pow(10.0, -5 + 3.5 * (U(rng) + 1) / 2);
  VecT<T, 3> e(T(U(rng) * mag), T(U(rng) * mag), T(U(rng) * mag));
  if (U(rng) > 0.3) e.array() += T(mag * U(rng));
  const MatT<T, 3> R = random_rotation<T>(rng);
  const MatT<T, 3> B = Be_from_principal<T, 3>(e, R);
  const T ep = T(0.005 * (U(rng) + 1));
  const auto u = stress_update(m, B, ep);
  // eps = 1/2 log(eigenvalues of B) has an absolute error ~eps |B| (log near 1), so the stress
  // scale is the moduli times |B|, not times |eps|
  const T bmax = B.cwiseAbs().maxCoeff();
  const T S = (3 * m.el.K + 2 * m.el.G) * bmax + T(1e4);
  if (u.mode == ReturnMode::Elastic) {
    ++n_elastic;
    EXPECT_EQ(u.Be, B) << "elastic: B_e unchanged bit-exact";
    EXPECT_EQ(u.deps_p, T(0));
    EXPECT_EQ(u.eps_p, ep);
  } else {
    ++n_plastic;
    EXPECT_GT(u.deps_p, T(0));
    EXPECT_EQ(u.eps_p, ep + u.deps_p);
  }
  // tau is the Hencky stress of the new B_e, and commutes with it (coaxial)
  EXPECT_LE(max_abs(hencky_kirchhoff(u.Be, m.el) - u.tau), 64 * eps * S);
  const MatT<T, 3> comm = u.tau * u.Be - u.Be * u.tau;
  EXPECT_LE(max_abs(comm), 64 * eps * S * u.Be.norm());
  // the returned principal state is that of the model applied to the trial principal values
  const auto ps = principal_state(B);
  const auto r = m(ps.eps, ep);
  EXPECT_EQ(r.mode, u.mode);
  EXPECT_LE(max_abs(tensor_from_principal<T, 3>(r.tau, ps.Q) - u.tau), T(0));
  // objectivity: rotating the trial B_e rotates tau and B_e
  const MatT<T, 3> Q = random_rotation<T>(rng);
  const auto ur = stress_update(m, MatT<T, 3>(Q * B * Q.transpose()), ep);
  EXPECT_EQ(ur.mode, u.mode);
  EXPECT_LE(max_abs(ur.tau - Q * u.tau * Q.transpose()), 64 * eps * S);
  EXPECT_LE(max_abs(ur.Be - Q * u.Be * Q.transpose()), 64 * eps * B.norm());
  EXPECT_NEAR(ur.deps_p, u.deps_p, 64 * eps * bmax);
}

TYPED_TEST(ConstitutiveElastic, StressUpdateEveryModel) {
  using T = TypeParam;
  const auto el = ElasticT<T>::from_E_nu(T(2e7), T(0.3));
  const auto mc = MohrCoulombT<T>::make(el, T(1e4), T(0.5236), T(0.1745), T(-2e5), T(2e3));
  const auto dp = DruckerPragerT<T>::from_mohr_coulomb(el, T(1e4), T(0.5236), T(0.1745));
  const auto rk = RankineT<T>::make(el, T(2e4), T(-1e6), T(0));
  const ElasticOnlyT<T> eo{el};
  std::mt19937_64 rng(4);
  int ne[4] = {0, 0, 0, 0}, np[4] = {0, 0, 0, 0};
  for (int it = 0; it < 200; ++it) {
    check_update<T>(mc, rng, ne[0], np[0]);
    check_update<T>(dp, rng, ne[1], np[1]);
    check_update<T>(rk, rng, ne[2], np[2]);
    check_update<T>(eo, rng, ne[3], np[3]);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(ne[k], 20);
    EXPECT_GT(np[k], 20);
  }
  EXPECT_EQ(np[3], 0);
}

TYPED_TEST(ConstitutiveElastic, ElasticOnlyReturnsTrial) {
  using T = TypeParam;
  const ElasticOnlyT<T> m{ElasticT<T>::from_E_nu(T(2e7), T(0.3))};
  const VecT<T, 3> e(T(0.3), T(-0.2), T(0.05));  // far beyond any yield stress
  const auto r = m(e, T(0.1));
  EXPECT_EQ(r.mode, ReturnMode::Elastic);
  EXPECT_EQ(r.eps_e, e);
  EXPECT_EQ(r.tau, hencky_principal_stress(e, m.el));
  EXPECT_EQ(r.deps_p, T(0));
  EXPECT_EQ(r.dgamma, T(0));
  EXPECT_LT(m.yield(r.tau, T(0)), T(0));
}

}  // namespace
