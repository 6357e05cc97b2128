// Rankine tension cut-off return mapping (validation.md V3), float and double, perfect
// plasticity, softening to zero, softening to a residual strength, hardening:
//  - constructed states with known answers on the plane (tau_1 = sigma_t), the edge
//    (tau_1 = tau_2 = sigma_t) and the triple corner, with sigma_t = sigma_t(eps_p + deps_p);
//  - random trial states: Kuhn-Tucker conditions of the returned mode;
//  - maximum plastic dissipation (Rankine is associative) for perfect plasticity;
//  - elastic states bit-exact, permutation bit-exact, re-return changes nothing.
// Tolerances as in mohr_coulomb_test.cpp: 16 eps S for stresses, S = (3K + 2G)|eps_tr|_inf +
// sigma_t0, and 16 eps |eps_tr|_inf for strains (rounding of eps_tr amplified by the moduli).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "geosph/solid/constitutive/rankine.hpp"

namespace {

using namespace geosph::solid;
using LD = long double;
template <class T>
using V3 = geosph::math::VecT<T, 3>;
using VL = V3<LD>;
constexpr LD kC = 16;
const LD kSqrt23 = std::sqrt(LD(2) / LD(3));

struct Params {
  const char* name;
  double st0, H, st_r;
};
// marble-like: E = 50 GPa, nu = 0.25, sigma_t = 6 MPa
const Params kSets[] = {{"perfect", 6e6, 0, 0},
                        {"softening", 6e6, -6e9, 0},
                        {"residual", 6e6, -2e10, 1e6},
                        {"hardening", 6e6, 3e9, 0}};

template <class T>
RankineT<T> make_model(const Params& P) {
  return RankineT<T>::make(ElasticT<T>::from_E_nu(T(5e10), T(0.25)), T(P.st0), T(P.H),
                           T(P.st_r));
}
template <class T>
VL to_ld(const V3<T>& v) {
  return VL(LD(v(0)), LD(v(1)), LD(v(2)));
}
struct Ref {
  LD K, G, st0, H, st_r;
  template <class T>
  explicit Ref(const RankineT<T>& m)
      : K(m.el.K), G(m.el.G), st0(m.sigma_t.k0), H(m.sigma_t.H), st_r(m.sigma_t.k_r) {}
  LD st(LD ep) const { return std::max(st_r, st0 + H * ep); }
  VL stress(const VL& e) const {
    const LD l = K - 2 * G / 3, tr = e.sum();
    return VL(l * tr + 2 * G * e(0), l * tr + 2 * G * e(1), l * tr + 2 * G * e(2));
  }
  VL strain(const VL& t) const {
    const LD p = t.sum() / 3;
    VL e;
    for (int i = 0; i < 3; ++i) e(i) = p / (3 * K) + (t(i) - p) / (2 * G);
    return e;
  }
};
void sort_idx(const VL& v, int p[3]) {
  p[0] = 0, p[1] = 1, p[2] = 2;
  std::sort(p, p + 3, [&](int a, int b) { return v(a) > v(b); });
}
VL permute(const VL& v, const int p[3]) { return VL(v(p[0]), v(p[1]), v(p[2])); }

template <class T>
class ConstitutiveRankine : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
struct ScalarNames {
  template <class T>
  static std::string GetName(int) {
    return sizeof(T) == 8 ? "double" : "float";
  }
};
TYPED_TEST_SUITE(ConstitutiveRankine, Scalars, ScalarNames);

struct Stats {
  LD f = 0, e = 0;
  void print(const char* w) const {
    std::printf("  %-10s max |f| or stress err /(eps S) %.2Lf   strain err/(eps |e|) %.2Lf\n", w,
                f, e);
  }
};

template <class T>
void check_kkt(const RankineT<T>& m, const V3<T>& etr_T, T ep_T, const ReturnResultT<T>& r,
               Stats& st, const std::string& ctx) {
  SCOPED_TRACE(ctx);
  const Ref R(m);
  const LD eps = LD(geosph::math::epsilon<T>());
  const VL etr = to_ld(etr_T), ee = to_ld(r.eps_e), tau = to_ld(r.tau);
  const LD emax = etr.cwiseAbs().maxCoeff();
  const LD S = (3 * R.K + 2 * R.G) * emax + R.st0;
  const LD tolf = kC * eps * S, tole = kC * eps * emax;
  const LD stn = R.st(LD(ep_T) + LD(r.deps_p));
  auto upd = [&](LD& m_, LD v) { m_ = std::max(m_, v); };
  const LD terr = (tau - R.stress(ee)).cwiseAbs().maxCoeff();
  EXPECT_LE(terr, tolf) << "tau = hencky(eps_e)";
  upd(st.f, terr / (eps * S));
  const LD f = tau.maxCoeff() - stn;
  EXPECT_LE(f, tolf);
  upd(st.f, std::max(f, LD(0)) / (eps * S));
  if (r.mode == ReturnMode::Elastic) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.eps_e(i), etr_T(i));
    EXPECT_EQ(r.deps_p, T(0));
    return;
  }
  int p[3];
  sort_idx(etr, p);
  const VL d = permute(etr - ee, p), ts = permute(tau, p);
  const LD derr = std::fabs(LD(r.deps_p) - kSqrt23 * d.norm());
  EXPECT_LE(derr, tole);
  upd(st.e, derr / (eps * emax));
  const int nact = r.mode == ReturnMode::Smooth ? 1 : r.mode == ReturnMode::LeftEdge ? 2 : 3;
  ASSERT_TRUE(r.mode == ReturnMode::Smooth || r.mode == ReturnMode::LeftEdge ||
              r.mode == ReturnMode::Apex);
  LD sum = 0;
  for (int i = 0; i < 3; ++i) {
    if (i < nact) {  // active: tau_i = sigma_t, d_i = multiplier >= 0
      EXPECT_LE(std::fabs(ts(i) - stn), tolf) << "active plane " << i;
      upd(st.f, std::fabs(ts(i) - stn) / (eps * S));
      EXPECT_GE(d(i), -tole);
      sum += d(i);
    } else {  // inactive: no plastic strain (flow rule d = sum dgamma_i e_i)
      EXPECT_LE(std::fabs(d(i)), tole) << "flow rule, component " << i;
      upd(st.e, std::fabs(d(i)) / (eps * emax));
    }
  }
  EXPECT_NEAR(LD(r.dgamma), sum, 3 * tole);
}

TYPED_TEST(ConstitutiveRankine, ConstructedStatesInEveryRegion) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> U(0, 1);
  auto logu = [&](double lo, double hi) { return LD(std::pow(10.0, lo + (hi - lo) * U(rng))); };
  std::printf("[%s] constructed\n", sizeof(T) == 8 ? "double" : "float");
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    const Ref R(m);
    Stats st;
    for (int mode : {int(ReturnMode::Smooth), int(ReturnMode::LeftEdge), int(ReturnMode::Apex)}) {
      for (int it = 0; it < 150; ++it) {
        const LD ep_n = (it % 3 == 0) ? 0 : LD(4e-4 * U(rng));
        const int nact = mode == ReturnMode::Smooth ? 1 : mode == ReturnMode::LeftEdge ? 2 : 3;
        VL d = VL::Zero();
        const LD a = logu(-7, -3);
        for (int i = 0; i < nact; ++i) d(i) = a * logu(-1.5, 1.5);
        const LD dep = kSqrt23 * d.norm();
        const LD s = R.st(ep_n + dep);
        VL t;
        // inactive principal stresses below the cut-off, from 1% to 100x sigma_t below
        t(2) = s - R.st0 * logu(-2, 2);
        t(1) = nact >= 2 ? s : t(2) + LD(0.05 + 0.9 * U(rng)) * (s - t(2));
        t(0) = s;
        if (nact == 3) t = VL::Constant(s);
        const VL ee = R.strain(t);
        VL etr = ee + d;
        int q[3] = {0, 1, 2};
        std::shuffle(q, q + 3, rng);
        etr = permute(etr, q);
        const V3<T> eT(T(etr(0)), T(etr(1)), T(etr(2)));
        const auto r = m(eT, T(ep_n));
        const std::string ctx = std::string(P.name) + " mode " + std::to_string(mode);
        ASSERT_EQ(r.mode, mode) << ctx << " case " << it;
        const LD emax = etr.cwiseAbs().maxCoeff();
        const LD S = (3 * R.K + 2 * R.G) * emax + R.st0;
        const LD terr = (to_ld(r.tau) - permute(t, q)).cwiseAbs().maxCoeff();
        const LD eerr = (to_ld(r.eps_e) - permute(ee, q)).cwiseAbs().maxCoeff();
        const LD derr = std::fabs(LD(r.deps_p) - dep);
        EXPECT_LE(terr, kC * eps * S) << ctx;
        EXPECT_LE(eerr, kC * eps * emax) << ctx;
        EXPECT_LE(derr, kC * eps * emax) << ctx;
        st.f = std::max(st.f, terr / (eps * S));
        st.e = std::max(st.e, std::max(eerr, derr) / (eps * emax));
        check_kkt(m, eT, T(ep_n), r, st, ctx);
      }
    }
    st.print(P.name);
  }
}

TYPED_TEST(ConstitutiveRankine, RandomTrialStatesSatisfyKuhnTucker) {
  using T = TypeParam;
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> U(0, 1);
  std::printf("[%s] random\n", sizeof(T) == 8 ? "double" : "float");
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    Stats st;
    int count[5] = {0, 0, 0, 0, 0};
    for (int it = 0; it < 600; ++it) {
      const double mag = std::pow(10.0, -6 + 4 * U(rng));  // sigma_t / E ~ 1e-4
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 3 == 1) e.array() += T(mag * U(rng));
      const T ep = (it % 2) ? T(0) : T(5e-4 * U(rng));
      const auto r = m(e, ep);
      ++count[r.mode];
      check_kkt(m, e, ep, r, st, std::string(P.name) + " #" + std::to_string(it));
    }
    st.print(P.name);
    std::printf("    modes: elastic %d plane %d edge %d corner %d\n", count[0], count[1], count[3],
                count[4]);
    EXPECT_EQ(count[ReturnMode::RightEdge], 0);
    for (int k : {0, 1, 3, 4}) EXPECT_GE(count[k], 20) << P.name << " mode " << k;
  }
}

TYPED_TEST(ConstitutiveRankine, ReturnMaximisesDissipation) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  const auto m = make_model<T>(kSets[0]);
  const Ref R(m);
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<VL> adm;
  adm.push_back(VL::Constant(R.st0));
  for (int i = 0; i < 300; ++i) {
    VL s;
    for (int k = 0; k < 3; ++k)
      s(k) = U(rng) < 0.3 ? R.st0 : R.st0 - LD(std::pow(10.0, 4 + 4 * U(rng)));
    adm.push_back(s);
  }
  int plastic = 0;
  for (int it = 0; it < 400; ++it) {
    const double mag = std::pow(10.0, -5 + 3 * U(rng));
    V3<T> e;
    for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
    if (it % 2) e.array() += T(mag * U(rng));
    const auto r = m(e, T(0));
    if (r.mode == ReturnMode::Elastic) continue;
    ++plastic;
    const VL etr = to_ld(e), d = etr - to_ld(r.eps_e), tau = to_ld(r.tau);
    const LD emax = etr.cwiseAbs().maxCoeff();
    const LD S = (3 * R.K + 2 * R.G) * emax + R.st0;
    for (const VL& s : adm)
      ASSERT_LE(d.dot(s - tau), kC * eps * (emax * (s - tau).norm() + d.norm() * S))
          << "case " << it << " mode " << r.mode;
  }
  EXPECT_GT(plastic, 150);
}

TYPED_TEST(ConstitutiveRankine, HandComputedCornerValues) {
  // Perfect plasticity, closed forms: one plane: dgamma = f / (lambda + 2G), tau_2 -= lambda
  // dgamma, tau_3 -= lambda dgamma; triple corner: tau = sigma_t 1, eps_e = sigma_t / (3K) 1.
  using T = TypeParam;
  const auto m = make_model<T>(kSets[0]);
  const double K = double(m.el.K), G = double(m.el.G), l = K - 2 * G / 3, st = 6e6;
  const double tol = 8 * double(geosph::math::epsilon<T>()) * 2e7;
  {
    const V3<T> e = hencky_principal_strain(V3<T>(T(1e7), T(-2e6), T(-8e6)), m.el);
    const auto r = m(V3<T>(e(2), e(0), e(1)), T(0));
    ASSERT_EQ(r.mode, ReturnMode::Smooth);
    const double dg = (1e7 - st) / (l + 2 * G);
    EXPECT_NEAR(double(r.tau(1)), st, tol);
    EXPECT_NEAR(double(r.tau(2)), -2e6 - l * dg, tol);
    EXPECT_NEAR(double(r.tau(0)), -8e6 - l * dg, tol);
    EXPECT_NEAR(double(r.dgamma), dg, 8 * double(geosph::math::epsilon<T>()) * 1e-3);
  }
  {  // nu = 0.25 (lambda = G): the edge return would leave tau_3 = 8 - 7/4 = 6.25 MPa > sigma_t
    const V3<T> e = hencky_principal_strain(V3<T>(T(1e7), T(9e6), T(8e6)), m.el);
    const auto r = m(e, T(0));
    ASSERT_EQ(r.mode, ReturnMode::Apex);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(double(r.tau(i)), st, tol);
      EXPECT_NEAR(double(r.eps_e(i)), st / (3 * K), 8 * double(geosph::math::epsilon<T>()) * 1e-3);
    }
  }
  {  // two at the cut-off: tau_1 = tau_2 = sigma_t, and with trial tau_1 = tau_2 the two
     // multipliers are equal: dgamma_each = f / (2 lambda + 2G), tau_3 -= 2 lambda dgamma_each
    const V3<T> e = hencky_principal_strain(V3<T>(T(9e6), T(9e6), T(-3e6)), m.el);
    const auto r = m(e, T(0));
    ASSERT_EQ(r.mode, ReturnMode::LeftEdge);
    const double dg = (9e6 - st) / (2 * l + 2 * G);
    EXPECT_NEAR(double(r.tau(0)), st, tol);
    EXPECT_NEAR(double(r.tau(1)), st, tol);
    EXPECT_NEAR(double(r.tau(2)), -3e6 - 2 * l * dg, tol);
  }
}

TYPED_TEST(ConstitutiveRankine, ElasticPermutationAndReReturn) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  std::mt19937_64 rng(34);
  std::uniform_real_distribution<double> U(0, 1);
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    int elastic = 0;
    for (int it = 0; it < 300; ++it) {
      const double mag = std::pow(10.0, -6 + 4 * U(rng));
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 3 == 1) e.array() += T(mag * U(rng));
      const T ep = T(3e-4 * U(rng));
      const auto r0 = m(e, ep);
      if (r0.mode == ReturnMode::Elastic) {
        ++elastic;
        for (int i = 0; i < 3; ++i) ASSERT_EQ(r0.eps_e(i), e(i));
        ASSERT_EQ(r0.deps_p, T(0));
      }
      for (const auto& q : perms) {
        const auto r = m(V3<T>(e(q[0]), e(q[1]), e(q[2])), ep);
        ASSERT_EQ(r.mode, r0.mode);
        for (int i = 0; i < 3; ++i) {
          ASSERT_EQ(r.eps_e(i), r0.eps_e(q[i]));
          ASSERT_EQ(r.tau(i), r0.tau(q[i]));
        }
        ASSERT_EQ(r.deps_p, r0.deps_p);
      }
      const auto r2 = m(r0.eps_e, ep + r0.deps_p);
      const LD emax = to_ld(e).cwiseAbs().maxCoeff();
      for (int i = 0; i < 3; ++i)
        ASSERT_NEAR(LD(r2.eps_e(i)), LD(r0.eps_e(i)), kC * eps * emax);
      ASSERT_LE(LD(r2.deps_p), kC * eps * emax);
    }
    EXPECT_GT(elastic, 30);
  }
}

}  // namespace
