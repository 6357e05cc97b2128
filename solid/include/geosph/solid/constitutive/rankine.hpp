#pragma once
// Rankine tension cut-off (Brazilian test, method.md §4), principal-space multi-surface return,
// host and device. With tau_1 >= tau_2 >= tau_3 (tension positive) the three planes are
//     f_i = tau_i - sigma_t(eps_p),   sigma_t(eps_p) = max(sigma_r, sigma_t0 + H eps_p),
// associative flow (d eps_p = sum dgamma_i e_i). The return is the multi-surface closest point
// of de Souza Neto, Peric & Owen ch. 8 (the Tresca/Mohr-Coulomb pattern with the planes
// tau_i = sigma_t): one plane (mode Smooth), the two largest at the cut-off (mode LeftEdge,
// tau_1 = tau_2 = sigma_t), all three (mode Apex, tau = sigma_t (1,1,1)). The first active set
// whose returned state satisfies the remaining yield conditions is taken.
//
// Floor: sigma_r >= 0 is the residual tensile strength (default 0: a fully softened point
// carries no tension; the returned state is then tau_i <= 0 with the largest at 0).
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

template <class T>
struct RankineT {
  using Scalar = T;
  ElasticT<T> el;
  LinearHardeningT<T> sigma_t;  ///< tensile strength law max(sigma_r, sigma_t0 + H eps_p)

  GEOSPH_HD static RankineT make(const ElasticT<T>& el, T sigma_t0, T H = T(0),
                                 T sigma_r = T(0)) {
    return RankineT{el, LinearHardeningT<T>{sigma_t0, H, sigma_r}};
  }

  /// f = max_i tau_i - sigma_t(eps_p).
  GEOSPH_HD T yield(const VecT<T, 3>& tau, T eps_p) const {
    return detail::c_max(tau(0), detail::c_max(tau(1), tau(2))) - sigma_t.value(eps_p);
  }

  GEOSPH_HD ReturnResultT<T> operator()(const VecT<T, 3>& eps_trial, T eps_p) const {
    int p[3];
    const VecT<T, 3> e = detail::sort_desc(eps_trial, p);
    const VecT<T, 3> ttr = detail::hencky3(e, el.K, el.G);
    const T kn = sigma_t.value(eps_p);
    if (ttr(0) - kn <= T(0)) return detail::elastic_result(eps_trial, ttr, p);

    using V = VecT<T, 3>;
    const V e0(T(1), T(0), T(0)), e1(T(0), T(1), T(0));
    {  // one plane
      const auto s =
          detail::return_to_plane(e, ttr(0) - kn, e0, e0, T(1), el.K, el.G, sigma_t, eps_p);
      if (s.tau(1) <= kn + s.dk) return detail::finish(s, p, s.dgam[0], ReturnMode::Smooth);
    }
    {  // two largest at the cut-off
      const V n[2] = {e0, e1};
      const T fd = T(2) * el.G * (e(0) - e(1));  // f_1 - f_2 = tau_1 - tau_2
      const auto s = detail::return_to_edge(e, ttr(0) - kn, fd, n, n, T(1), el.K, el.G, sigma_t,
                                            eps_p);
      if (s.tau(2) <= kn + s.dk)
        return detail::finish(s, p, s.dgam[0] + s.dgam[1], ReturnMode::LeftEdge);
    }
    // all three: tau = sigma_t (1,1,1); dgamma = sum of the three multipliers = tr(d eps_p)
    const auto s = detail::return_to_vertex(e, T(1), el.K, sigma_t, eps_p);
    const T dv = (e(0) - s.eps_e(0)) + (e(1) - s.eps_e(1)) + (e(2) - s.eps_e(2));
    return detail::finish(s, p, dv, ReturnMode::Apex);
  }
};
using Rankine = RankineT<Real>;

}  // namespace geosph::solid
