#pragma once
// "Elastic material -> no return mapping": the trial state is the final state.
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

/// Hencky elasticity without plasticity. Same interface as the elastoplastic models so that the
/// solid driver can template on the model.
template <class T>
struct ElasticOnlyT {
  using Scalar = T;
  ElasticT<T> el;

  /// Always f = -inf in effect; reported as -1 so that callers can test f <= 0 uniformly.
  GEOSPH_HD T yield(const VecT<T, 3>& /*tau*/, T /*eps_p*/) const { return T(-1); }

  /// eps_e = eps_trial (bit-exact), tau = hencky(eps_trial), mode Elastic.
  GEOSPH_HD ReturnResultT<T> operator()(const VecT<T, 3>& eps_trial, T /*eps_p*/) const {
    ReturnResultT<T> r;
    r.eps_e = eps_trial;
    r.tau = hencky_principal_stress(eps_trial, el);
    r.dgamma = T(0);
    r.deps_p = T(0);
    r.mode = ReturnMode::Elastic;
    return r;
  }
};
using ElasticOnly = ElasticOnlyT<Real>;

}  // namespace geosph::solid
