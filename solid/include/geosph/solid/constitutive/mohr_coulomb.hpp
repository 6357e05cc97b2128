#pragma once
// Mohr-Coulomb with non-associative flow, principal-space multi-surface return (de Souza Neto,
// Peric & Owen, "Computational Methods for Plasticity", §8.2.2, Boxes 8.4-8.5), host and device.
//
// Tension positive, tau_1 >= tau_2 >= tau_3. The six planes are
//     f_ij = (tau_i - tau_j) + (tau_i + tau_j) sin(phi) - 2 c cos(phi),   i != j,
// the active one in the sorted sector being the main plane f_13; the plastic potential is the
// same with psi. Flow vectors (principal plastic strain per unit multiplier):
//     main  (1-3): N_a = (1 + sin psi, 0, -(1 - sin psi))
//     right (1-2): N_b = (1 + sin psi, -(1 - sin psi), 0)   edge tau_1 > tau_2 = tau_3
//     left  (2-3): N_b = (0, 1 + sin psi, -(1 - sin psi))   edge tau_1 = tau_2 > tau_3
// Cohesion c(eps_p) = max(c_r, c0 + H eps_p) (LinearHardeningT).
//
// Algorithm (the book's order): elastic check on f_13; main-plane return, accepted if the
// result keeps tau_1 >= tau_2 >= tau_3; otherwise the edge is chosen by the sign of
//     (1 - sin psi) tau1_tr - 2 tau2_tr + (1 + sin psi) tau3_tr      (> 0: right, else left),
// (which of the two orderings the main-plane return violates first) and the two-plane return is
// accepted if the remaining ordering holds; otherwise the state goes to the apex
//     tau = c cot(phi) (1,1,1).
// Hardening: every return reduces to one scalar equation for deps_p (common.hpp,
// solve_hardening): with the project's deps_p = sqrt(2/3) |d eps_p| the edge and apex increments
// are not linear in the multipliers, so the book's closed forms are replaced by a safeguarded
// Newton on that scalar (a few iterations, fixed cap); for H = 0 there is no iteration.
//
// Apex with psi = 0: the flow potential has no apex (isochoric flow cannot bring a state with
// p_tr > c cot phi back), so the apex return is taken as in the book, as the only admissible
// stress: tau = c cot(phi) 1 with d eps_p = eps_tr - eps_apex, which then has a volumetric part.
// The hardening uses our deps_p (no division by sin psi), so psi = 0 needs no special case.
// phi = 0 (Tresca) has no apex; edge returns are then always accepted.
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

template <class T>
struct MohrCoulombT {
  using Scalar = T;
  ElasticT<T> el;
  T sin_phi, cos_phi;  ///< friction angle phi (0 <= phi < pi/2)
  T sin_psi;           ///< dilatancy angle psi (0 <= psi <= phi)
  LinearHardeningT<T> c;  ///< cohesion law max(c_r, c0 + H eps_p)

  /// Angles in radians.
  GEOSPH_HD static MohrCoulombT make(const ElasticT<T>& el, T c0, T phi, T psi, T H = T(0),
                                     T c_r = T(0)) {
    return MohrCoulombT{el, detail::m_sin(phi), detail::m_cos(phi), detail::m_sin(psi),
                        LinearHardeningT<T>{c0, H, c_r}};
  }

  /// f = max over the six planes = f_13 of the sorted stresses.
  GEOSPH_HD T yield(const VecT<T, 3>& tau, T eps_p) const {
    const T t1 = detail::c_max(tau(0), detail::c_max(tau(1), tau(2)));
    const T t3 = detail::c_min(tau(0), detail::c_min(tau(1), tau(2)));
    return (t1 - t3) + (t1 + t3) * sin_phi - T(2) * cos_phi * c.value(eps_p);
  }

  /// Apex stress c cot(phi) for the cohesion c (phi > 0).
  GEOSPH_HD T apex(T coh) const { return coh * cos_phi / sin_phi; }

  GEOSPH_HD ReturnResultT<T> operator()(const VecT<T, 3>& eps_trial, T eps_p) const {
    int p[3];
    const VecT<T, 3> e = detail::sort_desc(eps_trial, p);
    const VecT<T, 3> t = detail::hencky3(e, el.K, el.G);
    const T beta = T(2) * cos_phi;
    const T cn = c.value(eps_p);
    const T sf = sin_phi, sp = sin_psi;
    const T f13 = (t(0) - t(2)) + (t(0) + t(2)) * sf - beta * cn;
    if (f13 <= T(0)) return detail::elastic_result(eps_trial, t, p);

    using V = VecT<T, 3>;
    const V n13(T(1) + sf, T(0), -(T(1) - sf)), m13(T(1) + sp, T(0), -(T(1) - sp));
    {  // main plane
      const auto s = detail::return_to_plane(e, f13, n13, m13, beta, el.K, el.G, c, eps_p);
      if (s.tau(0) >= s.tau(1) && s.tau(1) >= s.tau(2))
        return detail::finish(s, p, s.dgam[0], ReturnMode::Smooth);
    }
    const bool right = (T(1) - sp) * t(0) - T(2) * t(1) + (T(1) + sp) * t(2) > T(0);
    if (right) {  // tau_1 > tau_2 = tau_3: planes 1-3 and 1-2
      // f13 - f12 = (1 - sin phi) (tau_2 - tau_3) = (1 - sin phi) 2G (e_2 - e_3)
      const T fd = (T(1) - sf) * T(2) * el.G * (e(1) - e(2));
      const V n[2] = {n13, V(T(1) + sf, -(T(1) - sf), T(0))};
      const V m[2] = {m13, V(T(1) + sp, -(T(1) - sp), T(0))};
      const auto s = detail::return_to_edge(e, f13, fd, n, m, beta, el.K, el.G, c, eps_p);
      if (s.tau(0) >= s.tau(2) || sf == T(0))
        return detail::finish(s, p, s.dgam[0] + s.dgam[1], ReturnMode::RightEdge);
    } else {  // tau_1 = tau_2 > tau_3: planes 1-3 and 2-3
      // f13 - f23 = (1 + sin phi) (tau_1 - tau_2) = (1 + sin phi) 2G (e_1 - e_2)
      const T fd = (T(1) + sf) * T(2) * el.G * (e(0) - e(1));
      const V n[2] = {n13, V(T(0), T(1) + sf, -(T(1) - sf))};
      const V m[2] = {m13, V(T(0), T(1) + sp, -(T(1) - sp))};
      const auto s = detail::return_to_edge(e, f13, fd, n, m, beta, el.K, el.G, c, eps_p);
      if (s.tau(0) >= s.tau(2) || sf == T(0))
        return detail::finish(s, p, s.dgam[0] + s.dgam[1], ReturnMode::LeftEdge);
    }
    // apex: tau = c cot(phi) 1; dgamma = volumetric plastic strain increment
    const auto s = detail::return_to_vertex(e, cos_phi / sin_phi, el.K, c, eps_p);
    const T dv = (e(0) - s.eps_e(0)) + (e(1) - s.eps_e(1)) + (e(2) - s.eps_e(2));
    return detail::finish(s, p, dv, ReturnMode::Apex);
  }
};
using MohrCoulomb = MohrCoulombT<Real>;

}  // namespace geosph::solid
