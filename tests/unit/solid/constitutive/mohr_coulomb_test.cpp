// Mohr-Coulomb principal-space return mapping (validation.md V3).
//
// Checks, for float and double and for several parameter sets (associative, non-associative,
// psi = 0, hardening, softening to a residual cohesion, Tresca, steep friction):
//  - constructed states: a returned state sigma is picked on the main plane, an edge or the apex,
//    a plastic strain increment in the cone of the active flow vectors is added to its elastic
//    strain, and the return must give back exactly sigma (mode, stress, strain, deps_p). With
//    hardening the cohesion of sigma is c(eps_p + deps_p) of that increment. This exercises
//    every region deliberately and has a known answer.
//  - random trial states (hundreds, from well inside to far outside the surface): the returned
//    state satisfies the discrete Kuhn-Tucker conditions of its mode (all six yield functions
//    <= tol, active ones = 0 to tol, plastic strain increment = non-negative combination of the
//    active flow vectors, apex stress), deps_p = sqrt(2/3) |d eps_p|, tau = hencky(eps_e);
//  - associative perfect plasticity: maximum plastic dissipation against sampled admissible
//    stresses (a region-selection check independent of the construction above);
//  - the explicit formulas of de Souza Neto et al. Box 8.5 (main plane, both edges, apex);
//  - elastic states bit-exact, permutation of the inputs permutes the outputs bit-exactly,
//    returning a returned state changes nothing.
//
// Tolerances. Stresses: 16 eps S with S = (3K + 2G) |eps_trial|_inf + 2c: the return evaluates
// tau = hencky(eps_trial - d eps_p); the rounding of eps_trial and of the subtraction is
// ~eps |eps_trial| per component and the Hencky map multiplies it by at most 3K + 2G, so the
// absolute error of any stress combination is a small multiple of eps S (measured maxima are
// printed: ~1-2 eps S). Strains (eps_e, d eps_p, deps_p): 16 eps |eps_trial|_inf for the same
// reason (measured: up to ~5 eps |eps_trial|). Long double (x86 80-bit) is used for the references.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "geosph/solid/constitutive/mohr_coulomb.hpp"

namespace {

using namespace geosph::solid;
using geosph::Vec3;
using LD = long double;
template <class T>
using V3 = geosph::math::VecT<T, 3>;
using VL = V3<LD>;

constexpr LD kPi = 3.141592653589793238462643383279502884L;
constexpr LD kC = 16;  // tolerance factor, see the header comment
LD deg(LD d) { return d * kPi / 180; }

struct Params {
  const char* name;
  double phi, psi, c0, H, c_r;  // degrees, Pa
};
const Params kSets[] = {
    {"assoc", 30, 30, 1e4, 0, 0},          {"nonassoc", 30, 10, 1e4, 0, 0},
    {"psi0", 30, 0, 1e4, 0, 0},            {"hardening", 35, 5, 1e4, 5e5, 0},
    {"softening", 30, 10, 1e4, -1e6, 2e3}, {"tresca", 0, 0, 1e4, 0, 0},
    {"steep", 50, 20, 5e3, 0, 0},          {"soft_assoc", 40, 40, 2e4, -5e5, 1e3},
    {"very_steep", 60, 60, 5e3, 0, 0},
};

template <class T>
MohrCoulombT<T> make_model(const Params& P) {
  const auto el = ElasticT<T>::from_E_nu(T(2e7), T(0.3));
  return MohrCoulombT<T>::make(el, T(P.c0), T(deg(P.phi)), T(deg(P.psi)), T(P.H), T(P.c_r));
}

template <class T>
VL to_ld(const V3<T>& v) {
  return VL(LD(v(0)), LD(v(1)), LD(v(2)));
}

/// Reference model data in long double from the (rounded) T parameters.
struct RefMC {
  LD K, G, sf, cf, sp, c0, H, c_r;
  template <class T>
  explicit RefMC(const MohrCoulombT<T>& m)
      : K(m.el.K), G(m.el.G), sf(m.sin_phi), cf(m.cos_phi), sp(m.sin_psi), c0(m.c.k0),
        H(m.c.H), c_r(m.c.k_r) {}
  LD c(LD ep) const { return std::max(c_r, c0 + H * ep); }
  LD lam() const { return K - 2 * G / 3; }
  VL stress(const VL& e) const {
    const LD tr = e.sum();
    return VL(lam() * tr + 2 * G * e(0), lam() * tr + 2 * G * e(1), lam() * tr + 2 * G * e(2));
  }
  VL strain(const VL& t) const {
    const LD p = t.sum() / 3;
    return VL(p / (3 * K) + (t(0) - p) / (2 * G), p / (3 * K) + (t(1) - p) / (2 * G),
              p / (3 * K) + (t(2) - p) / (2 * G));
  }
  /// Plane (i major, j minor) and its flow vector.
  VL nrm(int i, int j) const {
    VL n = VL::Zero();
    n(i) = 1 + sf;
    n(j) = -(1 - sf);
    return n;
  }
  VL flow(int i, int j) const {
    VL n = VL::Zero();
    n(i) = 1 + sp;
    n(j) = -(1 - sp);
    return n;
  }
  LD fij(const VL& t, int i, int j, LD coh) const {
    return (t(i) - t(j)) + (t(i) + t(j)) * sf - 2 * coh * cf;
  }
  LD fmax(const VL& t, LD coh) const {
    LD f = -INFINITY;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j) f = std::max(f, fij(t, i, j, coh));
    return f;
  }
  LD apex(LD coh) const { return coh * cf / sf; }
};

const LD kSqrt23 = std::sqrt(LD(2) / LD(3));

/// Trial indices sorted by descending trial value.
void sort_idx(const VL& v, int p[3]) {
  p[0] = 0, p[1] = 1, p[2] = 2;
  std::sort(p, p + 3, [&](int a, int b) { return v(a) > v(b); });
}
VL permute(const VL& v, const int p[3]) { return VL(v(p[0]), v(p[1]), v(p[2])); }

struct Stats {
  LD f = 0, t = 0, e = 0;  // max errors in units of eps S (stress) and eps |e_tr| (strain)
  void print(const char* what) const {
    std::printf("  %-28s max |f|/(eps S) %.2Lf   max stress err/(eps S) %.2Lf   strain err/(eps "
                "|e|) %.2Lf\n",
                what, f, t, e);
  }
};

template <class T>
class ConstitutiveMohrCoulomb : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
struct ScalarNames {
  template <class T>
  static std::string GetName(int) {
    return sizeof(T) == 8 ? "double" : "float";
  }
};
TYPED_TEST_SUITE(ConstitutiveMohrCoulomb, Scalars, ScalarNames);

/// Discrete Kuhn-Tucker check of one return. Returns false (with gtest failures) on violation.
template <class T>
void check_kkt(const MohrCoulombT<T>& m, const V3<T>& etr_T, T ep_T, const ReturnResultT<T>& r,
               Stats& st, const char* ctx) {
  const RefMC R(m);
  const LD eps = LD(geosph::math::epsilon<T>());
  const VL etr = to_ld(etr_T), ee = to_ld(r.eps_e), tau = to_ld(r.tau);
  const LD ep = ep_T, dep = r.deps_p;
  const LD emax = etr.cwiseAbs().maxCoeff();
  const LD S = (3 * R.K + 2 * R.G) * emax + 2 * R.c0;
  const LD tolf = kC * eps * S, tole = kC * eps * emax;
  const LD cn = R.c(ep + dep);
  SCOPED_TRACE(ctx);
  // tau = hencky(eps_e)
  const LD terr = (tau - R.stress(ee)).cwiseAbs().maxCoeff();
  EXPECT_LE(terr, tolf) << "tau != hencky(eps_e)";
  st.t = std::max(st.t, terr / (eps * S));
  // all six yield functions
  const LD f = R.fmax(tau, cn);
  EXPECT_LE(f, tolf) << "mode " << r.mode;
  st.f = std::max(st.f, std::max(f, LD(0)) / (eps * S));
  if (r.mode == ReturnMode::Elastic) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.eps_e(i), etr_T(i)) << "elastic: bit-exact";
    EXPECT_EQ(r.deps_p, T(0));
    EXPECT_EQ(r.dgamma, T(0));
    return;
  }
  int p[3];
  sort_idx(etr, p);
  const VL d = permute(etr - ee, p);  // plastic strain increment, trial-sorted frame
  const VL ts = permute(tau, p);
  const LD derr = std::fabs(dep - kSqrt23 * d.norm());
  EXPECT_LE(derr, tole) << "deps_p != sqrt(2/3) |d eps_p|";
  st.e = std::max(st.e, derr / (eps * emax));
  EXPECT_GE(dep, 0);
  const LD s = R.sp;
  auto chk_vec = [&](const VL& a, const VL& b, const char* what) {
    const LD err = (a - b).cwiseAbs().maxCoeff();
    EXPECT_LE(err, tole) << what;
    st.e = std::max(st.e, err / (eps * emax));
  };
  auto chk_span = [&](const VL& v, const VL& m1, const VL& m2, const char* what) {
    const VL nn = m1.cross(m2).normalized();
    const LD err = std::fabs(v.dot(nn));
    EXPECT_LE(err, tole) << what;
    st.e = std::max(st.e, err / (eps * emax));
  };
  auto chk_f0 = [&](LD fv, const char* what) {
    EXPECT_LE(std::fabs(fv), tolf) << what;
    st.f = std::max(st.f, std::fabs(fv) / (eps * S));
  };
  switch (r.mode) {
    case ReturnMode::Smooth: {
      chk_f0(R.fij(ts, 0, 2, cn), "main plane active");
      EXPECT_GE(ts(0), ts(1) - tolf);
      EXPECT_GE(ts(1), ts(2) - tolf);
      EXPECT_GE(LD(r.dgamma), 0);
      chk_vec(d, LD(r.dgamma) * R.flow(0, 2), "flow rule: d eps_p = dgamma N_13");
      break;
    }
    case ReturnMode::RightEdge: {  // planes 1-3 and 1-2, tau_2 = tau_3
      chk_f0(R.fij(ts, 0, 2, cn), "right edge: f13");
      chk_f0(R.fij(ts, 0, 1, cn), "right edge: f12");
      // d in span{N13, N12}: d . unit normal of the span = 0; multipliers from the two
      // components that determine them (their error is tole / (1 - sin psi)), >= 0
      chk_span(d, R.flow(0, 2), R.flow(0, 1), "flow rule: d = a N13 + b N12");
      const LD b = -d(1) / (1 - s), a = -d(2) / (1 - s);
      EXPECT_GE(a, -tole / (1 - s));
      EXPECT_GE(b, -tole / (1 - s));
      EXPECT_NEAR(LD(r.dgamma), a + b, 2 * tole / (1 - s));
      break;
    }
    case ReturnMode::LeftEdge: {  // planes 1-3 and 2-3, tau_1 = tau_2
      chk_f0(R.fij(ts, 0, 2, cn), "left edge: f13");
      chk_f0(R.fij(ts, 1, 2, cn), "left edge: f23");
      chk_span(d, R.flow(0, 2), R.flow(1, 2), "flow rule: d = a N13 + b N23");
      const LD a = d(0) / (1 + s), b = d(1) / (1 + s);
      EXPECT_GE(a, -tole);
      EXPECT_GE(b, -tole);
      EXPECT_NEAR(LD(r.dgamma), a + b, 2 * tole);
      break;
    }
    case ReturnMode::Apex: {
      ASSERT_GT(R.sf, 0) << "no apex for phi = 0";
      const LD ap = R.apex(cn);
      const LD err = (tau - VL::Constant(ap)).cwiseAbs().maxCoeff();
      EXPECT_LE(err, tolf) << "apex stress";
      st.t = std::max(st.t, err / (eps * S));
      EXPECT_NEAR(LD(r.dgamma), d.sum(), 3 * tole) << "apex dgamma = tr d eps_p";
      if (s > 0) {
        // d eps_p in the normal cone of the potential's pyramid at its apex: d . r <= 0 for its
        // six edge rays (permutations of (-(1-s)/(1+s), -(1-s)/(1+s), -1) and
        // (-(1-s), -(1+s), -(1+s))).
        const LD a = (1 - s) / (1 + s);
        const VL rays[2] = {VL(-a, -a, -1), VL(-(1 - s), -(1 + s), -(1 + s))};
        const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        for (const VL& ray : rays)
          for (const auto& q : perms)
            EXPECT_LE(d.dot(permute(ray, q)), tole * 2 * ray.norm()) << "apex flow cone";
      }
      break;
    }
    default:
      ADD_FAILURE() << "unknown mode " << r.mode;
  }
}

/// A constructed case: returned state sigma in a chosen region + plastic increment in the cone.
struct Constructed {
  VL eps_trial, tau, eps_e;
  LD deps_p;
  int mode;
};

template <class T>
Constructed construct(const MohrCoulombT<T>& m, int mode, LD ep_n, std::mt19937_64& rng) {
  const RefMC R(m);
  std::uniform_real_distribution<double> U(0, 1);
  auto logu = [&](double lo, double hi) { return LD(std::pow(10.0, lo + (hi - lo) * U(rng))); };
  const LD s = R.sp;
  VL d = VL::Zero();
  const LD a = logu(-6, -1.5);
  const LD b = a * logu(-2, 2);
  if (mode == ReturnMode::Smooth) d = a * R.flow(0, 2);
  if (mode == ReturnMode::RightEdge) d = a * R.flow(0, 2) + b * R.flow(0, 1);
  if (mode == ReturnMode::LeftEdge) d = a * R.flow(0, 2) + b * R.flow(1, 2);
  if (mode == ReturnMode::Apex) {
    if (s > 0) {
      // all six flow vectors with comparable weights: the interior of the apex cone (on its
      // faces the main-plane or an edge return reaches the apex too, with another mode)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          if (i != j) d += a * logu(-1, 1) * R.flow(i, j);
    } else {  // psi = 0: any increment with a volumetric part (p_trial above the apex)
      for (int i = 0; i < 3; ++i) d(i) = a * LD(2 * U(rng) - 1);
      d.array() += a * logu(-1, 0.5) - d.sum() / 3;  // deviatoric part + positive volumetric
    }
  }
  const LD dep = kSqrt23 * d.norm();
  const LD c = R.c(ep_n + dep);
  VL t;
  const LD L = c * logu(-2, 1.7);  // distance of tau_3 below the apex (pressure range)
  const LD t3 = (R.sf > 0) ? R.apex(c) - L : L * LD(2 * U(rng) - 1) * 10;
  const LD t1 = (2 * c * R.cf + t3 * (1 - R.sf)) / (1 + R.sf);
  if (mode == ReturnMode::Smooth) t = VL(t1, t3 + LD(0.05 + 0.9 * U(rng)) * (t1 - t3), t3);
  if (mode == ReturnMode::RightEdge) t = VL(t1, t3, t3);
  if (mode == ReturnMode::LeftEdge) t = VL(t1, t1, t3);
  if (mode == ReturnMode::Apex) t = VL::Constant(R.apex(c));
  Constructed k;
  k.tau = t;
  k.eps_e = R.strain(t);
  k.eps_trial = k.eps_e + d;
  k.deps_p = dep;
  k.mode = mode;
  // random caller order
  int q[3] = {0, 1, 2};
  std::shuffle(q, q + 3, rng);
  k.eps_trial = permute(k.eps_trial, q);
  k.tau = permute(k.tau, q);
  k.eps_e = permute(k.eps_e, q);
  return k;
}

TYPED_TEST(ConstitutiveMohrCoulomb, ConstructedStatesInEveryRegion) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> U(0, 1);
  std::printf("[%s] constructed states\n", sizeof(T) == 8 ? "double" : "float");
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    const RefMC R(m);
    Stats st;
    for (int mode = ReturnMode::Smooth; mode <= ReturnMode::Apex; ++mode) {
      if (mode == ReturnMode::Apex && R.sf == 0) continue;  // Tresca: no apex
      for (int it = 0; it < 100; ++it) {
        const LD ep_n = (it % 3 == 0) ? 0 : LD(0.02 * U(rng));
        const Constructed k = construct(m, mode, ep_n, rng);
        const V3<T> etr(T(k.eps_trial(0)), T(k.eps_trial(1)), T(k.eps_trial(2)));
        const T epT = T(ep_n);
        const auto r = m(etr, epT);
        const std::string ctx = std::string(P.name) + " mode " + std::to_string(mode) + " case " +
                                std::to_string(it);
        ASSERT_EQ(r.mode, mode) << ctx;
        const LD emax = k.eps_trial.cwiseAbs().maxCoeff();
        const LD S = (3 * R.K + 2 * R.G) * emax + 2 * R.c0;
        const LD terr = (to_ld(r.tau) - k.tau).cwiseAbs().maxCoeff();
        const LD eerr = (to_ld(r.eps_e) - k.eps_e).cwiseAbs().maxCoeff();
        const LD derr = std::fabs(LD(r.deps_p) - k.deps_p);
        EXPECT_LE(terr, kC * eps * S) << ctx;
        EXPECT_LE(eerr, kC * eps * emax) << ctx;
        EXPECT_LE(derr, kC * eps * emax) << ctx;
        st.t = std::max(st.t, terr / (eps * S));
        st.e = std::max(st.e, std::max(eerr, derr) / (eps * emax));
        check_kkt(m, etr, epT, r, st, ctx.c_str());
      }
    }
    st.print(P.name);
  }
}

TYPED_TEST(ConstitutiveMohrCoulomb, RandomTrialStatesSatisfyKuhnTucker) {
  using T = TypeParam;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  std::printf("[%s] random trial states\n", sizeof(T) == 8 ? "double" : "float");
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    Stats st;
    int count[5] = {0, 0, 0, 0, 0};
    for (int it = 0; it < 600; ++it) {
      // magnitude from 1e-5 (elastic range: c / G ~ 1e-3) to 1e-1, plus hydrostatic offsets
      const double mag = std::pow(10.0, -5 + 4 * U(rng));
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 4 == 1) e.array() += T(mag * (2 * U(rng) - 1));
      if (it % 4 == 2) e.array() += T(mag * U(rng) * 3);  // tension side: apex region
      const T ep = (it % 2) ? T(0) : T(0.03 * U(rng));
      const auto r = m(e, ep);
      ++count[r.mode];
      check_kkt(m, e, ep, r, st, (std::string(P.name) + " #" + std::to_string(it)).c_str());
    }
    st.print(P.name);
    std::printf("    modes: elastic %d smooth %d right %d left %d apex %d\n", count[0], count[1],
                count[2], count[3], count[4]);
    // coverage (the thin right-edge sector of very_steep gets a few; the constructed test hits
    // every region deliberately)
    for (int k = 0; k < 4; ++k) EXPECT_GE(count[k], 3) << P.name << " mode " << k;
    if (m.sin_phi > 0) {
      EXPECT_GE(count[4], 3) << P.name << " apex";
    }
  }
}

TYPED_TEST(ConstitutiveMohrCoulomb, AssociativeReturnMaximisesDissipation) {
  // Associative perfect plasticity: the return is the closest point in the energy norm, i.e.
  // d eps_p . (sigma* - tau) <= 0 for every admissible sigma*. Sampled sigma*: the apex, points
  // on the six edge rays of the hexagonal pyramid and random interior points.
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  const Params P{"assoc", 30, 30, 1e4, 0, 0};
  const auto m = make_model<T>(P);
  const RefMC R(m);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<VL> adm;
  const LD ap = R.apex(R.c0);
  const LD a = (1 - R.sf) / (1 + R.sf);
  const VL rays[2] = {VL(-a, -a, -1), VL(-(1 - R.sf), -(1 + R.sf), -(1 + R.sf))};
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  adm.push_back(VL::Constant(ap));
  for (const VL& ray : rays)
    for (const auto& q : perms)
      for (LD t : {LD(1e3), LD(1e4), LD(1e5), LD(1e6)})
        adm.push_back(VL::Constant(ap) + t * permute(ray, q));
  while (adm.size() < 400) {
    VL s;
    for (int i = 0; i < 3; ++i) s(i) = LD(1e5 * (2 * U(rng) - 1));
    if (R.fmax(s, R.c0) <= 0) adm.push_back(s);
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
    for (const VL& s : adm) {
      const LD tol = kC * eps * (emax * (s - tau).norm() + d.norm() * S);
      ASSERT_LE(d.dot(s - tau), tol) << "mode " << r.mode << " case " << it;
    }
  }
  EXPECT_GT(plastic, 200);
}

TEST(ConstitutiveMohrCoulombBook, Box85ExplicitFormulas) {
  // de Souza Neto, Peric & Owen Box 8.5 written out (perfect plasticity): main plane, right and
  // left edge, apex, from trial stresses chosen in each region; compared with the generic
  // plane-set solver of the header.
  const double E = 2e7, nu = 0.3, c = 1e4, phi = double(deg(30)), psi = double(deg(10));
  const auto el = Elastic::from_E_nu(E, nu);
  const MohrCoulomb m = MohrCoulomb::make(el, c, phi, psi);
  const double K = el.K, G = el.G, sf = std::sin(phi), cf = std::cos(phi), sp = std::sin(psi);
  const double a = 4 * G * (1 + sf * sp / 3) + 4 * K * sf * sp;
  const double b_r = 2 * G * (1 + sf + sp - sf * sp / 3) + 4 * K * sf * sp;
  const double b_l = 2 * G * (1 - sf - sp - sf * sp / 3) + 4 * K * sf * sp;
  const double c1 = 2 * G * (1 + sp / 3) + 2 * K * sp;  // rate of sigma_1 along N13
  const double c2 = (4 * G / 3 - 2 * K) * sp;           // of sigma_2
  const double c3 = 2 * G * (1 - sp / 3) - 2 * K * sp;  // of sigma_3 (with sign +)
  struct Case {
    double s1, s2, s3;
    int mode;
  };
  // trial stresses [Pa], sorted; the expected region is asserted from the book's own checks.
  const Case cases[] = {{2e4, -3e4, -1.2e5, ReturnMode::Smooth},
                        {3e4, -9.5e4, -1.0e5, ReturnMode::RightEdge},
                        {-1e4, -1.5e4, -1.5e5, ReturnMode::LeftEdge},
                        {6e4, 5e4, 2e4, ReturnMode::Apex}};
  for (const Case& k : cases) {
    const double f13 = (k.s1 - k.s3) + (k.s1 + k.s3) * sf - 2 * c * cf;
    ASSERT_GT(f13, 0);
    double s1, s2, s3;
    int mode;
    const double dg = f13 / a;  // main plane
    s1 = k.s1 - c1 * dg, s2 = k.s2 + c2 * dg, s3 = k.s3 + c3 * dg;
    mode = ReturnMode::Smooth;
    if (!(s1 >= s2 && s2 >= s3)) {
      const bool right = (1 - sp) * k.s1 - 2 * k.s2 + (1 + sp) * k.s3 > 0;
      const double fb = right ? (k.s1 - k.s2) + (k.s1 + k.s2) * sf - 2 * c * cf
                              : (k.s2 - k.s3) + (k.s2 + k.s3) * sf - 2 * c * cf;
      const double bb = right ? b_r : b_l;
      const double ga = (a * f13 - bb * fb) / (a * a - bb * bb);
      const double gb = (a * fb - bb * f13) / (a * a - bb * bb);
      if (right) {
        s1 = k.s1 - (ga + gb) * c1;
        s2 = k.s2 + ga * c2 + gb * c3;
        s3 = k.s3 + ga * c3 + gb * c2;
      } else {
        s1 = k.s1 - ga * c1 + gb * c2;
        s2 = k.s2 + ga * c2 - gb * c1;
        s3 = k.s3 + (ga + gb) * c3;
      }
      mode = right ? ReturnMode::RightEdge : ReturnMode::LeftEdge;
      if (!(s1 >= s3)) {
        s1 = s2 = s3 = c * cf / sf;
        mode = ReturnMode::Apex;
      }
    }
    ASSERT_EQ(mode, k.mode) << "the case is not in the intended region";
    const Vec3 etr = hencky_principal_strain(Vec3(k.s1, k.s2, k.s3), el);
    // caller order reversed, to exercise the sorting
    const ReturnResult r = m(Vec3(etr(2), etr(0), etr(1)), 0.0);
    EXPECT_EQ(r.mode, k.mode);
    const double tol = 1e-12 * std::fabs(k.s3);
    EXPECT_NEAR(r.tau(1), s1, tol);
    EXPECT_NEAR(r.tau(2), s2, tol);
    EXPECT_NEAR(r.tau(0), s3, tol);
    std::printf("  mode %d: tau = (%.6f, %.6f, %.6f) kPa, book (%.6f, %.6f, %.6f)\n", r.mode,
                r.tau(1) / 1e3, r.tau(2) / 1e3, r.tau(0) / 1e3, s1 / 1e3, s2 / 1e3, s3 / 1e3);
  }
}

TYPED_TEST(ConstitutiveMohrCoulomb, ElasticStatesUnchangedBitExact) {
  using T = TypeParam;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    const RefMC R(m);
    int n = 0;
    while (n < 200) {
      VL s;
      for (int i = 0; i < 3; ++i) s(i) = LD(2e5 * (2 * U(rng) - 1));
      if (R.fmax(s, R.c0) > -1e-6L * R.c0) continue;
      ++n;
      const VL e = R.strain(s);
      const V3<T> eT(T(e(0)), T(e(1)), T(e(2)));
      const auto r = m(eT, T(0));
      ASSERT_EQ(r.mode, ReturnMode::Elastic);
      for (int i = 0; i < 3; ++i) ASSERT_EQ(r.eps_e(i), eT(i));
      EXPECT_EQ(r.dgamma, T(0));
      EXPECT_EQ(r.deps_p, T(0));
      const V3<T> t = hencky_principal_stress(eT, m.el);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(LD(r.tau(i)), LD(t(i)), 8 * LD(geosph::math::epsilon<T>()) * 2e5);
    }
  }
}

TYPED_TEST(ConstitutiveMohrCoulomb, PermutedTrialGivesPermutedResult) {
  using T = TypeParam;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    for (int it = 0; it < 100; ++it) {
      const double mag = std::pow(10.0, -4 + 3 * U(rng));
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 3 == 1) e.array() += T(mag * U(rng) * 2);
      const auto r0 = m(e, T(0.01));
      for (const auto& q : perms) {
        const V3<T> eq(e(q[0]), e(q[1]), e(q[2]));
        const auto r = m(eq, T(0.01));
        ASSERT_EQ(r.mode, r0.mode);
        for (int i = 0; i < 3; ++i) {
          ASSERT_EQ(r.eps_e(i), r0.eps_e(q[i]));
          ASSERT_EQ(r.tau(i), r0.tau(q[i]));
        }
        ASSERT_EQ(r.deps_p, r0.deps_p);
        ASSERT_EQ(r.dgamma, r0.dgamma);
      }
    }
  }
}

TYPED_TEST(ConstitutiveMohrCoulomb, ReturningAReturnedStateChangesNothing) {
  using T = TypeParam;
  const LD eps = LD(geosph::math::epsilon<T>());
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> U(0, 1);
  for (const Params& P : kSets) {
    const auto m = make_model<T>(P);
    for (int it = 0; it < 200; ++it) {
      const double mag = std::pow(10.0, -4 + 3 * U(rng));
      V3<T> e;
      for (int i = 0; i < 3; ++i) e(i) = T(mag * (2 * U(rng) - 1));
      if (it % 3 == 1) e.array() += T(mag * U(rng) * 2);
      const T ep = T(0.01 * U(rng));
      const auto r1 = m(e, ep);
      const auto r2 = m(r1.eps_e, ep + r1.deps_p);
      const LD emax = to_ld(e).cwiseAbs().maxCoeff();
      for (int i = 0; i < 3; ++i)
        ASSERT_NEAR(LD(r2.eps_e(i)), LD(r1.eps_e(i)), kC * eps * emax) << P.name << " " << it;
      ASSERT_LE(LD(r2.deps_p), kC * eps * emax) << P.name << " " << it;
    }
  }
}

}  // namespace
