#pragma once
// Collision (contact) stress, seed §4.2 / method.md §5: the same Hencky machinery as the internal
// stress, in the current configuration, with every tensile principal value removed — contact
// pushes, never pulls.
//
//   dF_c = I + dt <grad v>_U,  B_c^trial = dF_c B_c dF_c^T,  eps_c = 1/2 ln B_c,
//   tau_c = C_el : eps_c, then tau_c,k = min(tau_c,k, 0) for each principal value k.
//
// Decision (the seed says "the remaining of the return mapping is the same as in 4.1"): the
// removal is a return mapping, so B_c is rebuilt from the strains of the returned stress. B_c
// therefore never stores a tensile stretch that a later compression would first have to undo.
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

template <int D>
struct CollisionUpdate {
  Mat<D> Bc;
  Mat<D> tau_c;
};

/// Principal tension cut-off at zero: tau_k <- min(tau_k, 0), strains consistent with it.
GEOSPH_HD inline Vec3 remove_tension(const Vec3& eps_trial, const Elastic& el, Vec3& eps_returned) {
  Vec3 tau = hencky_principal_stress(eps_trial, el);
  bool cut = false;
  for (int k = 0; k < 3; ++k)
    if (tau[k] > 0) {
      tau[k] = 0;
      cut = true;
    }
  eps_returned = cut ? hencky_principal_strain(tau, el) : eps_trial;
  return tau;
}

/// One collision-stress update. Plane strain (D = 2): F_c,zz = 1, so the third principal
/// stretch of B_c stays 1 (its strain is 0) and only the in-plane block is kept.
template <int D>
GEOSPH_HD CollisionUpdate<D> collision_stress_update(const Mat<D>& Bc, const Mat<D>& grad_v, Real dt,
                                                     const Elastic& el) {
  const Mat<D> dFc = Mat<D>::Identity() + dt * grad_v;
  const Mat<D> Bt = dFc * Bc * dFc.transpose();
  PrincipalState<D> ps;
  if constexpr (D == 2)
    ps = principal_state(Bt, Real(1));
  else
    ps = principal_state(Bt);
  // A fast approach within one step can make B_c^trial nearly singular (log -> -inf): the
  // contact strain is capped at -1 (stretch 1/e), far beyond any physical contact strain, so
  // the stress stays finite and the particles are pushed apart hard.
  Vec3 eps_trial = ps.eps;
  for (int k = 0; k < 3; ++k) eps_trial[k] = eps_trial[k] > Real(-1) ? eps_trial[k] : Real(-1);
  Vec3 eps;
  const Vec3 tau = remove_tension(eps_trial, el, eps);
  return {Be_from_principal<Real, D>(eps, ps.Q), tensor_from_principal<Real, D>(tau, ps.Q)};
}

}  // namespace geosph::solid
