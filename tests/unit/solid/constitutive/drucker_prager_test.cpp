// Drucker-Prager return mapping (validation.md V3), float and double, for the three fits, with
// non-associative flow, psi = 0, softening and hardening:
//  - the fits: eta, xi of de Souza Neto §6.4.1; the outer cone passes through the MC
//    compression meridian and the inner cone through the extension meridian;
//  - constructed states with known answers on the cone and at the apex;
//  - random trial states: Kuhn-Tucker conditions of the mode (f <= tol, cone: d eps_p =
//    dgamma N with N = s/(2 sqrt J2) + eta_bar/3 1, apex: stress xi c / eta and d eps_p in the
//    potential's normal cone);
//  - associative perfect plasticity: maximum dissipation;
//  - elastic bit-exact, permutation bit-exact, re-return changes nothing.
// Tolerances as in mohr_coulomb_test.cpp (16 eps S, 16 eps |eps_tr|).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "geosph/solid/constitutive/drucker_prager.hpp"
#include "geosph/solid/constitutive/mohr_coulomb.hpp"

namespace {

using namespace geosph::solid;
using geosph::Vec3;
using LD = long double;
template <class T>
using V3 = geosph::math::VecT<T, 3>;
using VL = V3<LD>;
constexpr LD kC = 16;
constexpr LD kPi = 3.141592653589793238462643383279502884L;
const LD kSqrt23 = std::sqrt(LD(2) / LD(3));
LD deg(LD d) { return d * kPi / 180; }

struct Params {
  const char* name;
  DPFit fit;
  double phi, psi, c0, H, c_r;
};
const Params kSets[] = {
    {"ps_assoc", DPFit::PlaneStrain, 30, 30, 1e4, 0, 0},
    {"ps_nonassoc", DPFit::PlaneStrain, 30, 10, 1e4, 0, 0},
    {"outer_psi0", DPFit::OuterCone, 30, 0, 1e4, 0, 0},
    {"inner_soft", DPFit::InnerCone, 35, 5, 1e4, -1e6, 2e3},
    {"ps_hard", DPFit::PlaneStrain, 25, 25, 1e4, 5e5, 0},
    {"outer_steep", DPFit::OuterCone, 50, 20, 5e3, 0, 0},
};

template <class T>
DruckerPragerT<T> make_model(const Params& P) {
  const auto el = ElasticT<T>::from_E_nu(T(2e7), T(0.3));
  return DruckerPragerT<T>::from_mohr_coulomb(el, T(P.c0), T(deg(P.phi)), T(deg(P.psi)), T(P.H),
                                              T(P.c_r), P.fit);
}
template <class T>
VL to_ld(const V3<T>& v) {
  return VL(LD(v(0)), LD(v(1)), LD(v(2)));
}
struct Ref {
  LD K, G, eta, xi, eb, c0, H, c_r;
  template <class T>
  explicit Ref(const DruckerPragerT<T>& m)
      : K(m.el.K), G(m.el.G), eta(m.eta), xi(m.xi), eb(m.eta_bar), c0(m.c.k0), H(m.c.H),
        c_r(m.c.k_r) {}
  LD c(LD ep) const { return std::max(c_r, c0 + H * ep); }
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
  static VL dev(const VL& t) { return t - VL::Constant(t.sum() / 3); }
  LD f(const VL& t, LD coh) const {
    return dev(t).norm() / std::sqrt(LD(2)) + eta * t.sum() / 3 - xi * coh;
  }
  LD apex(LD coh) const { return xi * coh / eta; }
};

template <class T>
class ConstitutiveDruckerPrager : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
struct ScalarNames {
  template <class T>
  static std::string GetName(int) {
    return sizeof(T) == 8 ? "double" : "float";
  }
};
TYPED_TEST_SUITE(ConstitutiveDruckerPrager, Scalars, ScalarNames);

struct Stats {
  LD f = 0, e = 0;
  void print(const char* w) const {
    std::printf("  %-12s max |f| or stress err /(eps S) %.2Lf   strain err/(eps |e|) %.2Lf\n", w,
                f, e);
  }
};

template <class T>
void check_kkt(const DruckerPragerT<T>& m, const V3<T>& etr_T, T ep_T, const ReturnResultT<T>& r,
               Stats& st, const std::string& ctx) {
  SCOPED_TRACE(ctx);
  const Ref R(m);
  const LD eps = LD(geosph::math::epsilon<T>());
  const VL etr = to_ld(etr_T), ee = to_ld(r.eps_e), tau = to_ld(r.tau);
  const LD emax = etr.cwiseAbs().maxCoeff();
  const LD S = (3 * R.K + 2 * R.G) * emax + 2 * R.c0;
  const LD tolf = kC * eps * S, tole = kC * eps * emax;
  const LD cn = R.c(LD(ep_T) + LD(r.deps_p));
  auto upd = [&](LD& m_, LD v) { m_ = std::max(m_, v); };
  const LD terr = (tau - R.stress(ee)).cwiseAbs().maxCoeff();
  EXPECT_LE(terr, tolf);
  upd(st.f, terr / (eps * S));
  const LD f = R.f(tau, cn);
  EXPECT_LE(f, tolf);
  upd(st.f, std::max(f, LD(0)) / (eps * S));
  if (r.mode == ReturnMode::Elastic) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.eps_e(i), etr_T(i));
    EXPECT_EQ(r.deps_p, T(0));
    return;
  }
  const VL d = etr - ee;
  const LD derr = std::fabs(LD(r.deps_p) - kSqrt23 * d.norm());
  EXPECT_LE(derr, tole);
  upd(st.e, derr / (eps * emax));
  if (r.mode == ReturnMode::Smooth) {
    EXPECT_LE(std::fabs(f), tolf);
    const VL s_tr = Ref::dev(R.stress(etr));
    const VL N = s_tr / (std::sqrt(LD(2)) * s_tr.norm()) + VL::Constant(R.eb / 3);
    EXPECT_GE(LD(r.dgamma), 0);
    const LD err = (d - LD(r.dgamma) * N).cwiseAbs().maxCoeff();
    EXPECT_LE(err, tole) << "flow rule";
    upd(st.e, err / (eps * emax));
    // s keeps its direction (radial return)
    const VL s = Ref::dev(tau);
    EXPECT_LE((s * s_tr.norm() - s_tr * s.norm()).norm(), tolf * s_tr.norm());
  } else {
    ASSERT_EQ(r.mode, ReturnMode::Apex);
    const LD err = (tau - VL::Constant(R.apex(cn))).cwiseAbs().maxCoeff();
    EXPECT_LE(err, tolf);
    upd(st.f, err / (eps * S));
    EXPECT_NEAR(LD(r.dgamma), d.sum(), 3 * tole);
    if (R.eb > 0) {  // potential cone at its apex: sqrt2 eta_bar |dev d| <= tr d
      EXPECT_LE(std::sqrt(LD(2)) * R.eb * Ref::dev(d).norm(), d.sum() + 4 * tole);
    }
  }
}

TEST(ConstitutiveDruckerPragerFit, ParametersAndMeridians) {
  const double phi = double(deg(30)), psi = double(deg(10));
  const double s = std::sin(phi), t = std::tan(phi), r3 = std::sqrt(3.0);
  struct {
    DPFit fit;
    double eta, xi;
  } ref[] = {{DPFit::PlaneStrain, 3 * t / std::sqrt(9 + 12 * t * t), 3 / std::sqrt(9 + 12 * t * t)},
             {DPFit::OuterCone, 6 * s / (r3 * (3 - s)), 6 * std::cos(phi) / (r3 * (3 - s))},
             {DPFit::InnerCone, 6 * s / (r3 * (3 + s)), 6 * std::cos(phi) / (r3 * (3 + s))}};
  const auto el = Elastic::from_E_nu(2e7, 0.3);
  for (const auto& k : ref) {
    const auto m = DruckerPrager::from_mohr_coulomb(el, 1e4, phi, psi, 0, 0, k.fit);
    EXPECT_NEAR(m.eta, k.eta, 1e-15);
    EXPECT_NEAR(m.xi, k.xi, 1e-15);
    EXPECT_NEAR(m.eta_bar, DruckerPrager::fit_eta(psi, k.fit), 0);
  }
  // phi = 30: plane strain eta = 3 tan30 / sqrt(13) = 0.480384..., xi = 0.832050...
  EXPECT_NEAR(ref[0].eta, 0.48038446141526137, 1e-15);
  EXPECT_NEAR(ref[0].xi, 0.83205029433784372, 1e-15);
  // MC meridians: compression (t1 = t2 > t3) on the outer cone, extension (t1 > t2 = t3) on the
  // inner cone, for any pressure
  const MohrCoulomb mc = MohrCoulomb::make(el, 1e4, phi, psi);
  const auto outer = DruckerPrager::from_mohr_coulomb(el, 1e4, phi, psi, 0, 0, DPFit::OuterCone);
  const auto inner = DruckerPrager::from_mohr_coulomb(el, 1e4, phi, psi, 0, 0, DPFit::InnerCone);
  for (double t3 : {-1e6, -2e5, -3e4, 0.0, 1e4}) {
    const double cc = 2 * 1e4 * std::cos(phi);
    const double t1 = (cc + t3 * (1 - s)) / (1 + s);  // f13 = 0
    if (t1 < t3) continue;
    EXPECT_NEAR(mc.yield(Vec3(t1, t1, t3), 0), 0, 1e-9);
    EXPECT_NEAR(outer.yield(Vec3(t1, t1, t3), 0), 0, 1e-9) << "compression meridian";
    EXPECT_NEAR(inner.yield(Vec3(t1, t3, t3), 0), 0, 1e-9) << "extension meridian";
    // inscribed / circumscribed: the MC compression vertex lies outside the inner cone, the
    // MC extension vertex inside the outer cone
    EXPECT_GT(inner.yield(Vec3(t1, t1, t3), 0), 0);
    EXPECT_LT(outer.yield(Vec3(t1, t3, t3), 0), 0);
  }
}

TYPED_TEST(ConstitutiveDruckerPrager, ConstructedConeAndApexStates) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N01(0, 1);
  auto logu = [&](double lo, double hi) { return LD(std::pow(10.0, lo + (hi - lo) * U(rng))); };
  std::printf("[%s] constructed\n", sizeof(T) == 8 ? "double" : "float");
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    const Ref R(m);
    Stats st;
    for (int mode : {int(ReturnMode::Smooth), int(ReturnMode::Apex)}) {
      // psi = 0 apex: only perfect plasticity has p_trial > apex as the exact apex region
      if (mode == ReturnMode::Apex && R.eb == 0 && R.H != 0) continue;
      for (int it = 0; it < 150; ++it) {
        const LD ep_n = (it % 3 == 0) ? 0 : LD(0.02 * U(rng));
        VL nh(N01(rng), N01(rng), N01(rng));
        nh = Ref::dev(nh).normalized();
        const LD a = logu(-6, -1.5);
        VL d, t;
        if (mode == ReturnMode::Smooth) {
          d = a * (nh / std::sqrt(LD(2)) + VL::Constant(R.eb / 3));
        } else if (R.eb > 0) {  // inside the potential's cone at the apex
          d = a * (LD(0.9 * U(rng)) / std::sqrt(LD(2)) * nh + VL::Constant(R.eb / 3));
        } else {
          d = a * (LD(U(rng)) * nh + VL::Constant(logu(-1, 0.5)));
        }
        const LD dep = kSqrt23 * d.norm();
        const LD coh = R.c(ep_n + dep);
        if (mode == ReturnMode::Smooth) {
          const LD p = R.apex(coh) - coh * logu(-2, 1.7);
          const LD sj2 = R.xi * coh - R.eta * p;
          t = VL::Constant(p) + std::sqrt(LD(2)) * sj2 * nh;
        } else {
          t = VL::Constant(R.apex(coh));
        }
        const VL ee = R.strain(t), etr = ee + d;
        const V3<T> eT(T(etr(0)), T(etr(1)), T(etr(2)));
        const auto r = m(eT, T(ep_n));
        const std::string ctx = std::string(P.name) + " mode " + std::to_string(mode);
        ASSERT_EQ(r.mode, mode) << ctx << " case " << it;
        const LD emax = etr.cwiseAbs().maxCoeff();
        const LD S = (3 * R.K + 2 * R.G) * emax + 2 * R.c0;
        const LD terr = (to_ld(r.tau) - t).cwiseAbs().maxCoeff();
        const LD eerr = (to_ld(r.eps_e) - ee).cwiseAbs().maxCoeff();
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

TYPED_TEST(ConstitutiveDruckerPrager, RandomTrialStatesSatisfyKuhnTucker) {
  using T = TypeParam;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  std::printf("[%s] random\n", sizeof(T) == 8 ? "double" : "float");
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    Stats st;
    int count[5] = {0, 0, 0, 0, 0};
    for (int it = 0; it < 600; ++it) {
      const double mag = std::pow(10.0, -5 + 4 * U(rng));
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 4 == 1) e.array() += T(mag * (2 * U(rng) - 1));
      if (it % 4 == 2) e.array() += T(mag * U(rng) * 3);
      const T ep = (it % 2) ? T(0) : T(0.03 * U(rng));
      const auto r = m(e, ep);
      ++count[r.mode];
      check_kkt(m, e, ep, r, st, std::string(P.name) + " #" + std::to_string(it));
    }
    st.print(P.name);
    std::printf("    modes: elastic %d cone %d apex %d\n", count[0], count[1], count[4]);
    for (int k : {0, 1, 4}) EXPECT_GE(count[k], 20) << P.name << " mode " << k;
    EXPECT_EQ(count[2] + count[3], 0);
  }
}

TYPED_TEST(ConstitutiveDruckerPrager, AssociativeReturnMaximisesDissipation) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  const auto m = make_model<T>(kSets[0]);
  const Ref R(m);
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N01(0, 1);
  std::vector<VL> adm;
  adm.push_back(VL::Constant(R.apex(R.c0)));
  for (int i = 0; i < 300; ++i) {  // on the cone and inside
    VL nh(N01(rng), N01(rng), N01(rng));
    nh = Ref::dev(nh).normalized();
    const LD p = R.apex(R.c0) - LD(std::pow(10.0, 3 + 3 * U(rng)));
    const LD sj2 = (R.xi * R.c0 - R.eta * p) * (i % 2 ? LD(1) : LD(U(rng)));
    adm.push_back(VL::Constant(p) + std::sqrt(LD(2)) * sj2 * nh);
  }
  int plastic = 0;
  for (int it = 0; it < 400; ++it) {
    const double mag = std::pow(10.0, -4 + 3 * U(rng));
    V3<T> e;
    for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
    if (it % 3 == 1) e.array() += T(mag * U(rng) * 2);
    const auto r = m(e, T(0));
    if (r.mode == ReturnMode::Elastic) continue;
    ++plastic;
    const VL etr = to_ld(e), d = etr - to_ld(r.eps_e), tau = to_ld(r.tau);
    const LD emax = etr.cwiseAbs().maxCoeff();
    const LD S = (3 * R.K + 2 * R.G) * emax + 2 * R.c0;
    for (const VL& s : adm)
      ASSERT_LE(d.dot(s - tau), kC * eps * (emax * (s - tau).norm() + d.norm() * S))
          << "case " << it << " mode " << r.mode;
  }
  EXPECT_GT(plastic, 200);
}

TYPED_TEST(ConstitutiveDruckerPrager, ElasticPermutationAndReReturn) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  std::mt19937_64 rng(44);
  std::uniform_real_distribution<double> U(0, 1);
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    int elastic = 0;
    for (int it = 0; it < 300; ++it) {
      const double mag = std::pow(10.0, -5 + 3 * U(rng));
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 3 == 1) e.array() += T(mag * U(rng) * 2);
      const T ep = T(0.01 * U(rng));
      const auto r0 = m(e, ep);
      if (r0.mode == ReturnMode::Elastic) {
        ++elastic;
        for (int i = 0; i < 3; ++i) ASSERT_EQ(r0.eps_e(i), e(i));
        ASSERT_EQ(r0.deps_p, T(0));
        ASSERT_EQ(r0.dgamma, T(0));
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
        ASSERT_NEAR(LD(r2.eps_e(i)), LD(r0.eps_e(i)), kC * eps * emax) << P.name << " " << it;
      ASSERT_LE(LD(r2.deps_p), kC * eps * emax);
    }
    EXPECT_GT(elastic, 30);
  }
}

}  // namespace
