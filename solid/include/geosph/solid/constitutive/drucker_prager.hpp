#pragma once
// Drucker-Prager with non-associative flow (de Souza Neto, Peric & Owen §6.4.1, §8.3.1),
// principal-space return, host and device. Tension positive, p = tr(tau)/3, s = tau - p 1,
// J2 = |s|^2 / 2:
//     f   = sqrt(J2) + eta p - xi c(eps_p),      c(eps_p) = max(c_r, c0 + H eps_p)
//     Psi = sqrt(J2) + eta_bar p
// Cone return (mode Smooth): s keeps its direction, sqrt(J2) -= G dgamma, p -= K eta_bar dgamma,
// d eps_p = dgamma (s / (2 sqrt(J2)) + eta_bar / 3 1); accepted while sqrt(J2) >= 0 after the
// return, otherwise apex return (mode Apex): tau = (xi / eta) c 1 (eta > 0).
//
// Fit to Mohr-Coulomb (c, phi, psi) — DPFit, default PlaneStrain:
//   PlaneStrain  eta = 3 tan(phi) / sqrt(9 + 12 tan^2 phi), xi = 3 / sqrt(9 + 12 tan^2 phi)
//                (same plane-strain collapse as MC for associative flow, book §6.4.1; the fit
//                 used by the SPH geomechanics codes following Bui et al. 2008, which is what DP
//                 is here for: comparisons with those codes)
//   OuterCone    eta = 6 sin(phi) / (sqrt3 (3 - sin phi)), xi = 6 cos(phi) / (sqrt3 (3 - sin phi))
//                (coincides with MC on the compression meridian: same triaxial compression
//                 strength)
//   InnerCone    the same with 3 + sin(phi) (extension meridian)
// eta_bar is the eta of the same fit evaluated at psi.
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

enum class DPFit : int { PlaneStrain = 0, OuterCone = 1, InnerCone = 2 };

template <class T>
struct DruckerPragerT {
  using Scalar = T;
  ElasticT<T> el;
  T eta, xi, eta_bar;
  LinearHardeningT<T> c;  ///< cohesion law max(c_r, c0 + H eps_p)

  /// eta (or eta_bar) of a fit for the angle a (radians).
  GEOSPH_HD static T fit_eta(T a, DPFit fit) {
    const T s3 = T(1.7320508075688772935274463415058723669428);
    const T sa = detail::m_sin(a);
    if (fit == DPFit::PlaneStrain) {
      const T ta = detail::m_tan(a);
      return T(3) * ta / detail::m_sqrt(T(9) + T(12) * ta * ta);
    }
    if (fit == DPFit::OuterCone) return T(6) * sa / (s3 * (T(3) - sa));
    return T(6) * sa / (s3 * (T(3) + sa));
  }
  /// xi of a fit for the friction angle phi (radians).
  GEOSPH_HD static T fit_xi(T phi, DPFit fit) {
    const T s3 = T(1.7320508075688772935274463415058723669428);
    const T sa = detail::m_sin(phi), ca = detail::m_cos(phi);
    if (fit == DPFit::PlaneStrain) {
      const T ta = detail::m_tan(phi);
      return T(3) / detail::m_sqrt(T(9) + T(12) * ta * ta);
    }
    if (fit == DPFit::OuterCone) return T(6) * ca / (s3 * (T(3) - sa));
    return T(6) * ca / (s3 * (T(3) + sa));
  }

  /// From Mohr-Coulomb parameters (angles in radians).
  GEOSPH_HD static DruckerPragerT from_mohr_coulomb(const ElasticT<T>& el, T c0, T phi, T psi,
                                                    T H = T(0), T c_r = T(0),
                                                    DPFit fit = DPFit::PlaneStrain) {
    return DruckerPragerT{el, fit_eta(phi, fit), fit_xi(phi, fit), fit_eta(psi, fit),
                          LinearHardeningT<T>{c0, H, c_r}};
  }

  /// Apex stress xi c / eta (eta > 0).
  GEOSPH_HD T apex(T coh) const { return xi * coh / eta; }

  GEOSPH_HD T yield(const VecT<T, 3>& tau, T eps_p) const {
    const T pm = (tau(0) + tau(1) + tau(2)) / T(3);
    VecT<T, 3> s;
    for (int i = 0; i < 3; ++i) s(i) = tau(i) - pm;
    const T sj2 = detail::norm3(s) * T(0.70710678118654752440084436210484903928);
    return sj2 + eta * pm - xi * c.value(eps_p);
  }

  GEOSPH_HD ReturnResultT<T> operator()(const VecT<T, 3>& eps_trial, T eps_p) const {
    int p[3];
    const VecT<T, 3> e = detail::sort_desc(eps_trial, p);
    const VecT<T, 3> t = detail::hencky3(e, el.K, el.G);
    const T cn = c.value(eps_p);
    const T pm = (t(0) + t(1) + t(2)) / T(3);
    VecT<T, 3> s;
    for (int i = 0; i < 3; ++i) s(i) = t(i) - pm;
    const T ns = detail::norm3(s);
    const T sj2 = ns * T(0.70710678118654752440084436210484903928);
    const T f = sj2 + eta * pm - xi * cn;
    if (f <= T(0)) return detail::elastic_result(eps_trial, t, p);

    if (ns > T(0)) {  // cone: n = s/(2 sqrt J2) + eta/3 1 (n . tau = sqrt J2 + eta p)
      using V = VecT<T, 3>;
      const T a = T(1) / (T(2) * sj2);
      V n, m;
      for (int i = 0; i < 3; ++i) {
        n(i) = a * s(i) + eta / T(3);
        m(i) = a * s(i) + eta_bar / T(3);
      }
      const auto r = detail::return_to_plane(e, f, n, m, xi, el.K, el.G, c, eps_p);
      if (sj2 - el.G * r.dgam[0] >= T(0) || eta == T(0))
        return detail::finish(r, p, r.dgam[0], ReturnMode::Smooth);
    }
    const auto r = detail::return_to_vertex(e, xi / eta, el.K, c, eps_p);
    const T dv = (e(0) - r.eps_e(0)) + (e(1) - r.eps_e(1)) + (e(2) - r.eps_e(2));
    return detail::finish(r, p, dv, ReturnMode::Apex);
  }
};
using DruckerPrager = DruckerPragerT<Real>;

}  // namespace geosph::solid
