#pragma once
// Isotropic Hencky elasticity (method.md §4, seed eq. 11), host and device:
//
//   tau = C_el : eps_e,   eps_e = 1/2 ln B_e,   principal: tau_i = lambda tr(eps) + 2 G eps_i
//                                                              = K tr(eps) + 2 G dev(eps)_i
//
// Principal-space functions (3 principal values, also in 2D plane strain) and the full-tensor
// helpers that go between B_e and its principal log strains:
//
//   PrincipalStateT<T, D>     eps (3 principal log strains) + Q (D x D eigenvectors of B_e)
//   principal_state(Be)                 D = 3
//   principal_state(Be, Be_zz)          D = 2 plane strain: Be is the in-plane 2x2 block, Be_zz
//                                       the out-of-plane stretch^2; eps = (in-plane 0,
//                                       in-plane 1, zz)
//   Be_from_principal(eps_e, Q)         Q diag(exp(2 eps_e)) Q^T (D = 2: the in-plane block)
//   Be_zz_from_principal(eps_e)         exp(2 eps_e(2))  (D = 2 only)
//   tensor_from_principal(v, Q)         Q diag(v) Q^T (D = 2: v(0), v(1); v(2) is the zz value)
//   hencky_kirchhoff(Be, el [, Be_zz, tau_zz])   tau from B_e through the eigen-decomposition
//
// Accuracy: eps = 1/2 log(lambda(B_e)) has an absolute error of ~eps_machine (log of a number
// near 1), i.e. a stress error ~eps_machine K; that is the resolution of B_e itself.
#include "geosph/core/math/sym_eig.hpp"
#include "geosph/core/math/sym_func.hpp"
#include "geosph/solid/constitutive/common.hpp"

namespace geosph::solid {

/// Isotropic linear elastic moduli: bulk modulus K and shear modulus G (K > 0, G > 0).
template <class T>
struct ElasticT {
  T K;
  T G;
  /// From Young's modulus and Poisson's ratio (-1 < nu < 1/2).
  GEOSPH_HD static ElasticT from_E_nu(T E, T nu) {
    return ElasticT{E / (T(3) * (T(1) - T(2) * nu)), E / (T(2) * (T(1) + nu))};
  }
  /// Lame's first parameter lambda = K - 2G/3.
  GEOSPH_HD T lambda() const { return K - T(2) / T(3) * G; }
  /// Young's modulus 9KG / (3K + G).
  GEOSPH_HD T E() const { return T(9) * K * G / (T(3) * K + G); }
  /// Poisson's ratio (3K - 2G) / (2 (3K + G)).
  GEOSPH_HD T nu() const { return (T(3) * K - T(2) * G) / (T(2) * (T(3) * K + G)); }
  /// P-wave (constrained) modulus K + 4G/3, for the time step bound (method.md §7).
  GEOSPH_HD T p_modulus() const { return K + T(4) / T(3) * G; }
};
using Elastic = ElasticT<Real>;

/// Principal Kirchhoff stresses from principal elastic log strains (same order).
template <class T>
GEOSPH_HD inline VecT<T, 3> hencky_principal_stress(const VecT<T, 3>& eps_e,
                                                    const ElasticT<T>& el) {
  return detail::hencky3(eps_e, el.K, el.G);
}

/// Stored energy per reference volume of the Hencky model, psi = K/2 (tr eps)^2 + G |dev eps|^2,
/// from the principal elastic log strains (tau = d psi / d eps).
template <class T>
GEOSPH_HD inline T hencky_energy(const VecT<T, 3>& eps_e, const ElasticT<T>& el) {
  const T tr = eps_e(0) + eps_e(1) + eps_e(2), m = tr / T(3);
  const T d0 = eps_e(0) - m, d1 = eps_e(1) - m, d2 = eps_e(2) - m;
  return T(0.5) * el.K * tr * tr + el.G * (d0 * d0 + d1 * d1 + d2 * d2);
}

/// Inverse: eps_i = p / (3K) + s_i / (2G), p = tr(tau)/3, s = tau - p.
template <class T>
GEOSPH_HD inline VecT<T, 3> hencky_principal_strain(const VecT<T, 3>& tau,
                                                    const ElasticT<T>& el) {
  const T p = (tau(0) + tau(1) + tau(2)) / T(3);
  const T ev = p / (T(3) * el.K);
  VecT<T, 3> e;
  for (int i = 0; i < 3; ++i) e(i) = ev + (tau(i) - p) / (T(2) * el.G);
  return e;
}

/// Principal elastic log strains of B_e and the eigenvectors (columns of Q, det Q = +1).
/// D = 3: eps sorted descending (as sym_eig gives them). D = 2 (plane strain): eps(0), eps(1)
/// in-plane (descending), eps(2) the out-of-plane value, Q the in-plane 2x2 rotation.
template <class T, int D>
struct PrincipalStateT {
  VecT<T, 3> eps;
  MatT<T, D> Q;
};
template <int D>
using PrincipalState = PrincipalStateT<Real, D>;

/// 3D: B_e symmetric positive definite.
template <class T>
GEOSPH_HD inline PrincipalStateT<T, 3> principal_state(const MatT<T, 3>& Be) {
  PrincipalStateT<T, 3> ps;
  VecT<T, 3> lam;
  math::sym_eig<3>(Be, lam, ps.Q);
  for (int i = 0; i < 3; ++i) ps.eps(i) = T(0.5) * math::detail::m_log(lam(i));
  return ps;
}

/// 2D plane strain: in-plane block Be (2x2) and the out-of-plane component Be_zz > 0.
template <class T>
GEOSPH_HD inline PrincipalStateT<T, 2> principal_state(const MatT<T, 2>& Be, T Be_zz) {
  PrincipalStateT<T, 2> ps;
  VecT<T, 2> lam;
  math::sym_eig<2>(Be, lam, ps.Q);
  ps.eps(0) = T(0.5) * math::detail::m_log(lam(0));
  ps.eps(1) = T(0.5) * math::detail::m_log(lam(1));
  ps.eps(2) = T(0.5) * math::detail::m_log(Be_zz);
  return ps;
}

/// Q diag(v(0..D-1)) Q^T (exactly symmetric). In 2D v(2) (the zz value) is not used.
template <class T, int D>
GEOSPH_HD inline MatT<T, D> tensor_from_principal(const VecT<T, 3>& v, const MatT<T, D>& Q) {
  VecT<T, D> d;
  for (int i = 0; i < D; ++i) d(i) = v(i);
  return math::sym_from_eig<D>(d, Q);
}

/// B_e = Q diag(exp(2 eps_e)) Q^T (D = 2: the in-plane block; the zz part is
/// Be_zz_from_principal).
template <class T, int D>
GEOSPH_HD inline MatT<T, D> Be_from_principal(const VecT<T, 3>& eps_e, const MatT<T, D>& Q) {
  VecT<T, 3> b;
  for (int i = 0; i < 3; ++i) b(i) = math::detail::m_exp(T(2) * eps_e(i));
  return tensor_from_principal<T, D>(b, Q);
}

/// Out-of-plane B_e,zz = exp(2 eps_e(2)) of a plane-strain state.
template <class T>
GEOSPH_HD inline T Be_zz_from_principal(const VecT<T, 3>& eps_e) {
  return math::detail::m_exp(T(2) * eps_e(2));
}

/// Kirchhoff stress of a 3D elastic left Cauchy-Green tensor B_e.
template <class T>
GEOSPH_HD inline MatT<T, 3> hencky_kirchhoff(const MatT<T, 3>& Be, const ElasticT<T>& el) {
  const PrincipalStateT<T, 3> ps = principal_state(Be);
  return tensor_from_principal<T, 3>(hencky_principal_stress(ps.eps, el), ps.Q);
}

/// Plane strain: in-plane Kirchhoff stress (returned) and its out-of-plane component tau_zz.
template <class T>
GEOSPH_HD inline MatT<T, 2> hencky_kirchhoff(const MatT<T, 2>& Be, T Be_zz, const ElasticT<T>& el,
                                             T& tau_zz) {
  const PrincipalStateT<T, 2> ps = principal_state(Be, Be_zz);
  const VecT<T, 3> t = hencky_principal_stress(ps.eps, el);
  tau_zz = t(2);
  return tensor_from_principal<T, 2>(t, ps.Q);
}

}  // namespace geosph::solid
