#pragma once
// Full-tensor stress update around a principal-space return mapping (method.md §4), host and
// device. Given the trial elastic left Cauchy-Green tensor B_e^trial = dF B_e^n dF^T:
//   eps_trial, Q = eigen(1/2 ln B_e^trial);  r = model(eps_trial, eps_p);
//   B_e = Q diag(exp(2 r.eps_e)) Q^T,  tau = Q diag(r.tau) Q^T,  eps_p += r.deps_p.
// The returned principal values keep the trial eigenvectors (exact for isotropic Hencky
// elasticity, de Souza Neto et al. ch. 14).
//
//   3D:                stress_update(model, Be_trial, eps_p)
//   2D plane strain:   stress_update(model, Be_trial (in-plane 2x2), Be_zz_trial, eps_p)
//                      (the out-of-plane stretch is a third principal value: eps(2) = 1/2 ln
//                      Be_zz; tau_zz and the new Be_zz come back in the *_zz fields)
// When the model reports Elastic, Be is the trial tensor itself (bit-exact), not a rebuild.
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

template <class T, int D>
struct StressUpdateT {
  MatT<T, D> Be;   ///< new elastic left Cauchy-Green tensor (D = 2: in-plane block)
  MatT<T, D> tau;  ///< Kirchhoff stress (D = 2: in-plane block)
  T Be_zz;         ///< D = 2: out-of-plane B_e; D = 3: 0 (unused)
  T tau_zz;        ///< D = 2: out-of-plane tau; D = 3: 0 (unused)
  T eps_p;         ///< new accumulated plastic strain eps_p + deps_p
  T deps_p;
  T dgamma;
  int mode;        ///< ReturnMode
};
template <int D>
using StressUpdate = StressUpdateT<Real, D>;

/// 3D.
template <class Model, class T = typename Model::Scalar>
GEOSPH_HD inline StressUpdateT<T, 3> stress_update(const Model& model, const MatT<T, 3>& Be_trial,
                                                   T eps_p) {
  const PrincipalStateT<T, 3> ps = principal_state(Be_trial);
  const ReturnResultT<T> r = model(ps.eps, eps_p);
  StressUpdateT<T, 3> u;
  u.Be = (r.mode == ReturnMode::Elastic) ? Be_trial : Be_from_principal<T, 3>(r.eps_e, ps.Q);
  u.tau = tensor_from_principal<T, 3>(r.tau, ps.Q);
  u.Be_zz = T(0);
  u.tau_zz = T(0);
  u.eps_p = eps_p + r.deps_p;
  u.deps_p = r.deps_p;
  u.dgamma = r.dgamma;
  u.mode = r.mode;
  return u;
}

/// 2D plane strain.
template <class Model, class T = typename Model::Scalar>
GEOSPH_HD inline StressUpdateT<T, 2> stress_update(const Model& model, const MatT<T, 2>& Be_trial,
                                                   T Be_zz_trial, T eps_p) {
  const PrincipalStateT<T, 2> ps = principal_state(Be_trial, Be_zz_trial);
  const ReturnResultT<T> r = model(ps.eps, eps_p);
  StressUpdateT<T, 2> u;
  const bool el = r.mode == ReturnMode::Elastic;
  u.Be = el ? Be_trial : Be_from_principal<T, 2>(r.eps_e, ps.Q);
  u.Be_zz = el ? Be_zz_trial : Be_zz_from_principal(r.eps_e);
  u.tau = tensor_from_principal<T, 2>(r.tau, ps.Q);
  u.tau_zz = r.tau(2);
  u.eps_p = eps_p + r.deps_p;
  u.deps_p = r.deps_p;
  u.dgamma = r.dgamma;
  u.mode = r.mode;
  return u;
}

}  // namespace geosph::solid
