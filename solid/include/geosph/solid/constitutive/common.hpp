#pragma once
// Shared pieces of the pointwise constitutive updates (docs/constitutive.md), host and device:
//
//   ReturnMode / ReturnResultT   what every return mapping gives back
//   LinearHardeningT             k(eps_p) = max(k_r, k0 + H eps_p): cohesion (MC, DP) or tensile
//                                strength (Rankine), H > 0 hardening, H < 0 softening, k_r floor
//   kEqvPlastic                  sqrt(2/3): deps_p = sqrt(2/3) |d eps_p| (principal vector norm)
//   detail::                     sorting with the permutation, the scalar hardening solve and
//                                the returns to one plane, to a symmetric edge and to a
//                                hydrostatic vertex that every model is built from.
//
// Everything works in principal space with three principal values (2D plane strain passes the
// two in-plane values and the out-of-plane one) and is templated on the scalar T (float/double);
// the geosph::Real aliases (ReturnResult, LinearHardening, ...) are what the drivers use.
#include "geosph/core/math/scalar.hpp"
#include "geosph/core/types.hpp"

namespace geosph::solid {

using math::MatT;
using math::VecT;

/// Which part of the yield surface the state was returned to (ReturnResultT::mode).
///   Elastic    trial state admissible, returned unchanged
///   Smooth     one surface: MC main plane, Rankine major-stress plane, DP cone
///   RightEdge  MC edge sigma_1 > sigma_2 = sigma_3 (planes "1-3" and "1-2"; de Souza Neto's
///              "right corner"; triaxial extension meridian)
///   LeftEdge   MC edge sigma_1 = sigma_2 > sigma_3 (planes "1-3" and "2-3"; the book's "left
///              corner"; triaxial compression meridian); Rankine with the two largest principal
///              stresses at the cut-off
///   Apex       hydrostatic vertex: MC / DP apex, Rankine with all three at the cut-off
struct ReturnMode {
  enum : int { Elastic = 0, Smooth = 1, RightEdge = 2, LeftEdge = 3, Apex = 4 };
};

/// Result of a principal-space return mapping. Vectors are in the caller's order of the trial
/// principal values (the eigenvector association is kept).
template <class T>
struct ReturnResultT {
  VecT<T, 3> eps_e;  ///< returned elastic principal log strains
  VecT<T, 3> tau;    ///< principal Kirchhoff stresses, tau = hencky(eps_e), tension positive
  /// Plastic multiplier: Smooth: the one multiplier; edges / Rankine corner: the sum of the
  /// active multipliers; MC / DP apex: the volumetric plastic strain increment tr(d eps_p) (the
  /// book's apex variable). 0 when elastic.
  T dgamma;
  /// Increment of the accumulated plastic strain, deps_p = sqrt(2/3) |eps_trial - eps_e| (norm
  /// of the principal plastic log-strain increment). For isochoric uniaxial flow
  /// (e, -e/2, -e/2) it equals the axial plastic strain e. 0 when elastic.
  T deps_p;
  int mode;  ///< ReturnMode
};
using ReturnResult = ReturnResultT<Real>;

/// sqrt(2/3), the factor of the accumulated plastic strain.
template <class T>
GEOSPH_HD constexpr T kEqvPlastic() {
  return T(0.81649658092772603273242802490196379732198249355222);
}

/// Linear hardening / softening with a floor: k(eps_p) = max(k_r, k0 + H eps_p).
/// H > 0 hardens, H < 0 softens down to the residual k_r (k_r <= k0; k_r = 0 for a tension
/// cut-off that can vanish, or a cohesion that softens away). H = 0: perfect plasticity.
/// Well-posedness of the local problem needs |H| small against the elastic moduli (see
/// docs/constitutive.md; any realistic softening modulus satisfies it by orders of magnitude).
template <class T>
struct LinearHardeningT {
  T k0;      ///< initial value (eps_p = 0)
  T H;       ///< slope d k / d eps_p
  T k_r;     ///< floor (residual value)
  GEOSPH_HD T value(T eps_p) const {
    const T v = k0 + H * eps_p;
    return v > k_r ? v : k_r;
  }
  /// dk/deps_p (right derivative at the kink is not needed: the kink is a measure-zero set).
  GEOSPH_HD T slope(T eps_p) const { return (k0 + H * eps_p > k_r) ? H : T(0); }
};
using LinearHardening = LinearHardeningT<Real>;

namespace detail {

// Host/device scalar functions come from core/math (one set of float/double overloads).
using math::detail::m_cos;
using math::detail::m_fabs;
using math::detail::m_sin;
using math::detail::m_tan;
using math::detail::m_sqrt;

template <class T>
GEOSPH_HD inline T c_max(T a, T b) {
  return a > b ? a : b;
}
template <class T>
GEOSPH_HD inline T c_min(T a, T b) {
  return a < b ? a : b;
}

template <class T>
GEOSPH_HD inline T dot3(const VecT<T, 3>& a, const VecT<T, 3>& b) {
  return a(0) * b(0) + a(1) * b(1) + a(2) * b(2);
}
template <class T>
GEOSPH_HD inline T norm3(const VecT<T, 3>& a) {
  return m_sqrt(dot3(a, a));
}

/// Descending order with its permutation: sorted(k) = v(p[k]). Stable sorting network
/// (0,1), (1,2), (0,1): the sorted values depend only on the multiset of inputs, so a permuted
/// input gives bit-identical sorted values.
template <class T>
GEOSPH_HD inline VecT<T, 3> sort_desc(const VecT<T, 3>& v, int p[3]) {
  p[0] = 0;
  p[1] = 1;
  p[2] = 2;
  const int pr[3][2] = {{0, 1}, {1, 2}, {0, 1}};
  for (const auto& q : pr)
    if (v(p[q[0]]) < v(p[q[1]])) {
      const int t = p[q[0]];
      p[q[0]] = p[q[1]];
      p[q[1]] = t;
    }
  VecT<T, 3> s;
  for (int k = 0; k < 3; ++k) s(k) = v(p[k]);
  return s;
}

/// Inverse of sort_desc: out(p[k]) = sorted(k).
template <class T>
GEOSPH_HD inline VecT<T, 3> unsort(const VecT<T, 3>& s, const int p[3]) {
  VecT<T, 3> v;
  for (int k = 0; k < 3; ++k) v(p[k]) = s(k);
  return v;
}

/// Isotropic Hencky elasticity in principal space, tau = lambda tr(e) 1 + 2 G e, with the
/// trace summed in index order (so it is a function of the ordered vector only).
template <class T>
GEOSPH_HD inline VecT<T, 3> hencky3(const VecT<T, 3>& e, T K, T G) {
  const T tr = e(0) + e(1) + e(2);
  const T lt = (K - T(2) / T(3) * G) * tr;
  VecT<T, 3> t;
  for (int i = 0; i < 3; ++i) t(i) = lt + T(2) * G * e(i);
  return t;
}

/// Newton iteration cap of the scalar hardening solve. Piecewise-linear hardening makes the
/// residual piecewise smooth; converged solves take 1 (H = 0: none), 2-5 iterations.
constexpr int kHardeningMaxIter = 40;

/// The one scalar equation of every return with hardening. The plastic strain increment is
/// affine in the change of the hardening variable dk: d eps_p = w0 - dk w1 (for a plane set,
/// w0 = M A^{-1} f_trial and w1 = M A^{-1} beta 1; for a vertex, the trial strain minus the
/// vertex strain). With e = deps_p and dk(e) = k(eps_p_n + e) - k(eps_p_n), solve
///     F(e) = e - sqrt(2/3) |w0 - dk(e) w1| = 0,   e >= 0,
/// by Newton's method safeguarded with bisection on a bracket [lo, hi] (F(0) <= 0; hi is found
/// by doubling from the perfectly plastic value). Returns e and dk(e) (dk_out).
template <class T>
GEOSPH_HD inline T solve_hardening(const VecT<T, 3>& w0, const VecT<T, 3>& w1,
                                   const LinearHardeningT<T>& h, T eps_p_n, T& dk_out) {
  const T kq = kEqvPlastic<T>();
  const T e0 = kq * norm3(w0);  // perfectly plastic value (dk = 0)
  const T kn = h.value(eps_p_n);
  if (h.H == T(0) || e0 == T(0)) {
    dk_out = T(0);
    return e0;
  }
  const T eps = math::epsilon<T>();
  // F and F' at e.
  T Fv = T(0), dF = T(1);
  auto eval = [&](T e) {
    const T dk = h.value(eps_p_n + e) - kn;
    VecT<T, 3> w;
    for (int i = 0; i < 3; ++i) w(i) = w0(i) - dk * w1(i);
    const T nw = norm3(w);
    Fv = e - kq * nw;
    // d|w|/de = -(w . w1) k'(e) / |w|
    dF = T(1) + (nw > T(0) ? kq * h.slope(eps_p_n + e) * dot3(w, w1) / nw : T(0));
  };
  T lo = T(0), hi = e0;
  eval(hi);
  for (int it = 0; it < 64 && Fv < T(0); ++it) {
    lo = hi;
    hi = T(2) * hi;
    eval(hi);
  }
  T x = hi;  // F(hi) >= 0 (or the cap was hit, then x is the best we have)
  const T ftol = T(4) * eps * e0;
  for (int it = 0; it < kHardeningMaxIter; ++it) {
    eval(x);
    if (m_fabs(Fv) <= ftol) break;
    if (Fv < T(0))
      lo = x;
    else
      hi = x;
    T xn = (dF > T(0)) ? x - Fv / dF : T(0.5) * (lo + hi);
    if (!(xn > lo && xn < hi)) xn = T(0.5) * (lo + hi);
    const bool small = m_fabs(xn - x) <= eps * x;
    x = xn;
    if (small || hi - lo <= eps * hi) break;
  }
  dk_out = h.value(eps_p_n + x) - kn;
  return x;
}

/// Result of a return to planes or a vertex, in sorted principal order.
template <class T>
struct SortedReturn {
  VecT<T, 3> eps_e;
  VecT<T, 3> tau;
  T dgam[3];  ///< active multipliers (planes only)
  T deps_p;
  T dk;       ///< change of the hardening variable
};

/// Return to one plane f(tau) = nrm . tau - beta k(eps_p) = 0 with flow vector m
/// (d eps_p = dgam m): with a = nrm . D m (D: Hencky moduli),
///   a dgam = f_trial - beta dk,
/// so dgam is affine in dk and the scalar solve_hardening gives dk. f vanishes to rounding for
/// whatever dk the scalar solve returns, because dk enters the multiplier and the hardening
/// variable consistently. Used for the MC main plane, the Rankine major plane and the DP cone
/// (nrm = s/(2 sqrt J2) + eta/3 1 is constant along the radial return).
template <class T>
GEOSPH_HD inline SortedReturn<T> return_to_plane(const VecT<T, 3>& eps_tr, T ftr,
                                                 const VecT<T, 3>& nrm, const VecT<T, 3>& m,
                                                 T beta, T K, T G, const LinearHardeningT<T>& h,
                                                 T eps_p_n) {
  const T lam = K - T(2) / T(3) * G;
  const T trm = m(0) + m(1) + m(2);
  VecT<T, 3> Dm;
  for (int i = 0; i < 3; ++i) Dm(i) = lam * trm + T(2) * G * m(i);
  const T a = dot3(nrm, Dm);
  const T g0 = ftr / a, g1 = beta / a;  // dgam = g0 - dk g1
  SortedReturn<T> r;
  r.deps_p = solve_hardening<T>(g0 * m, g1 * m, h, eps_p_n, r.dk);
  r.dgam[0] = g0 - r.dk * g1;
  r.dgam[1] = T(0);
  r.dgam[2] = T(0);
  for (int i = 0; i < 3; ++i) r.eps_e(i) = eps_tr(i) - r.dgam[0] * m(i);
  r.tau = hencky3(r.eps_e, K, G);
  return r;
}

/// Return to an edge of two planes with the permutation symmetry of MC and Rankine edges:
/// A = [[a, b], [b, a]] (A_kl = nrm_k . D flow_l). Solved in the sum/difference basis,
///   dgam_0 + dgam_1 = (f_0 + f_1 - 2 beta dk) / (a + b),
///   dgam_0 - dgam_1 = (f_0 - f_1) / (a - b),
/// with f_0 - f_1 (fdiff) and a - b = nrm_0 . D (flow_0 - flow_1) passed / formed without
/// cancellation: both are small when the two planes are nearly parallel in the energy metric
/// (large friction angles), and Cramer's rule on A would lose cond(A) ~ (a+b)/(a-b) digits
/// there. The caller gives fdiff from the difference of two principal strains.
template <class T>
GEOSPH_HD inline SortedReturn<T> return_to_edge(const VecT<T, 3>& eps_tr, T f0, T fdiff,
                                                const VecT<T, 3> (&nrm)[2],
                                                const VecT<T, 3> (&flow)[2], T beta, T K, T G,
                                                const LinearHardeningT<T>& h, T eps_p_n) {
  const T lam = K - T(2) / T(3) * G;
  VecT<T, 3> ms, md;
  for (int i = 0; i < 3; ++i) {
    ms(i) = flow[0](i) + flow[1](i);
    md(i) = flow[0](i) - flow[1](i);
  }
  const T trs = ms(0) + ms(1) + ms(2), trd = md(0) + md(1) + md(2);
  VecT<T, 3> Dms, Dmd;
  for (int i = 0; i < 3; ++i) {
    Dms(i) = lam * trs + T(2) * G * ms(i);
    Dmd(i) = lam * trd + T(2) * G * md(i);
  }
  const T apb = dot3(nrm[0], Dms), amb = dot3(nrm[0], Dmd);
  const T sum0 = (T(2) * f0 - fdiff) / apb, dif = fdiff / amb, sum1 = T(2) * beta / apb;
  // dgam = g0 - dk g1
  const T g0[2] = {T(0.5) * (sum0 + dif), T(0.5) * (sum0 - dif)};
  const T g1 = T(0.5) * sum1;
  VecT<T, 3> w0, w1;
  for (int i = 0; i < 3; ++i) {
    w0(i) = g0[0] * flow[0](i) + g0[1] * flow[1](i);
    w1(i) = g1 * ms(i);
  }
  SortedReturn<T> r;
  r.deps_p = solve_hardening(w0, w1, h, eps_p_n, r.dk);
  r.dgam[0] = g0[0] - r.dk * g1;
  r.dgam[1] = g0[1] - r.dk * g1;
  r.dgam[2] = T(0);
  for (int i = 0; i < 3; ++i)
    r.eps_e(i) = eps_tr(i) - (r.dgam[0] * flow[0](i) + r.dgam[1] * flow[1](i));
  r.tau = hencky3(r.eps_e, K, G);
  return r;
}

/// Return to the hydrostatic vertex tau = alpha k(eps_p) (1,1,1) (MC apex alpha = cot phi,
/// DP apex alpha = xi / eta, Rankine triple corner alpha = 1): the elastic strain is
/// alpha k / (3K) (1,1,1) and d eps_p = eps_tr - that, so w0 = eps_tr - alpha k_n/(3K) 1 and
/// w1 = alpha/(3K) 1 in solve_hardening.
template <class T>
GEOSPH_HD inline SortedReturn<T> return_to_vertex(const VecT<T, 3>& eps_tr, T alpha, T K,
                                                  const LinearHardeningT<T>& h, T eps_p_n) {
  const T a3k = alpha / (T(3) * K);
  const T kn = h.value(eps_p_n);
  VecT<T, 3> w0, w1;
  for (int i = 0; i < 3; ++i) {
    w0(i) = eps_tr(i) - a3k * kn;
    w1(i) = a3k;
  }
  SortedReturn<T> r;
  r.deps_p = solve_hardening(w0, w1, h, eps_p_n, r.dk);
  const T kv = kn + r.dk;
  const T ev = a3k * kv;
  for (int i = 0; i < 3; ++i) {
    r.eps_e(i) = ev;
    r.tau(i) = alpha * kv;
    r.dgam[i] = T(0);
  }
  return r;
}

/// Packs a sorted return into the caller's order.
template <class T>
GEOSPH_HD inline ReturnResultT<T> finish(const SortedReturn<T>& s, const int p[3], T dgamma,
                                         int mode) {
  ReturnResultT<T> r;
  r.eps_e = unsort(s.eps_e, p);
  r.tau = unsort(s.tau, p);
  r.dgamma = dgamma;
  r.deps_p = s.deps_p;
  r.mode = mode;
  return r;
}

/// The trial state returned unchanged (bit-exact eps_e).
template <class T>
GEOSPH_HD inline ReturnResultT<T> elastic_result(const VecT<T, 3>& eps_trial,
                                                 const VecT<T, 3>& tau_sorted, const int p[3]) {
  ReturnResultT<T> r;
  r.eps_e = eps_trial;
  r.tau = unsort(tau_sorted, p);
  r.dgamma = T(0);
  r.deps_p = T(0);
  r.mode = ReturnMode::Elastic;
  return r;
}

}  // namespace detail
}  // namespace geosph::solid
