#pragma once
// Collision (contact) stress, seed §4.2 / method.md §5: the same Hencky machinery as the internal
// stress, in the current configuration, with every tensile principal value removed — contact
// pushes, never pulls.
//
//   dF_c = I + dt <grad v>_U,  B_c^trial = dF_c B_c dF_c^T,  eps_c = 1/2 ln B_c,
//   eps_c <- the material's return mapping (contact yield), tau_c = C_el : eps_c,
//   then tau_c,k = min(tau_c,k, 0) for each principal value k.
//
// Decisions (the seed says the contact stress "has a similar behavior as the internal stress with
// the exception that it does not produce traction forces ... the remaining of the return mapping
// is the same as in 4.1"; docs/solid.md):
// - Contact yield (SolidParams::contact_yield, off by default, on in the triaxial cases): the
//   contact strain goes through the particle's own yield criterion first, so debris of a
//   frictional material keeps a friction limit (Mohr–Coulomb debris cannot carry a deviator
//   beyond its strength; without it the 2D triaxial's debris was an elastic packing: 963 of
//   1250 particles detached and 2 were thrown out, against 273 and none). For Rankine it
//   moves the first peaks little (the return caps a tension the cut-off then removes;
//   Brazilian CI under 0.1%), the post-peak more. The seed's sentence can be read as this or
//   as the cut-off alone; docs/solid.md says why it is not the default yet (the Selborne
//   failure runs out with it).
// - The removal is a return mapping too, so B_c is rebuilt from the strains of the returned
//   stress. B_c therefore never stores a tensile stretch that a later compression would first
//   have to undo.
#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

template <int D>
struct CollisionUpdate {
  Mat<D> Bc;
  Mat<D> tau_c;
  Real Bc_zz = 1;  ///< D = 2: out-of-plane contact stretch (F_c,zz = 1; a yield return changes it)
};

/// No yield criterion on the contact strain: the tension cut-off alone (rigid tools).
struct NoContactYield {
  GEOSPH_HD Vec3 operator()(const Vec3& eps) const { return eps; }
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

/// One collision-stress update from B_c (and, D = 2, its out-of-plane stretch Bc_zz; F_c,zz = 1
/// keeps it unless the yield return changes it). `yield` maps the trial principal log strains to
/// the returned elastic ones: the material's return mapping for a deformable particle (contact
/// yield, seed §4.2 "the remaining of the return mapping is the same as in 4.1"), NoContactYield
/// for a tool. The tension cut-off comes after it: removing a positive principal stress lowers
/// both the Mohr–Coulomb and the Drucker–Prager yield function, so the result stays admissible.
/// With grad_v = 0 and dt = 0 this is the contact state of an elastic state (detachment, below).
template <int D, class Yield = NoContactYield>
GEOSPH_HD CollisionUpdate<D> collision_stress_update(const Mat<D>& Bc, Real Bc_zz, const Mat<D>& grad_v, Real dt,
                                                     const Elastic& el, const Yield& yield = {}) {
  const Mat<D> dFc = Mat<D>::Identity() + dt * grad_v;
  const Mat<D> Bt = dFc * Bc * dFc.transpose();
  PrincipalState<D> ps;
  if constexpr (D == 2)
    ps = principal_state(Bt, Bc_zz);
  else
    ps = principal_state(Bt);
  // A fast approach within one step can make B_c^trial nearly singular (log -> -inf): the
  // contact strain is capped at -1 (stretch 1/e), far beyond any physical contact strain, so
  // the stress stays finite and the particles are pushed apart hard.
  Vec3 eps_trial = ps.eps;
  for (int k = 0; k < 3; ++k) eps_trial[k] = eps_trial[k] > Real(-1) ? eps_trial[k] : Real(-1);
  eps_trial = yield(eps_trial);
  Vec3 eps;
  const Vec3 tau = remove_tension(eps_trial, el, eps);
  CollisionUpdate<D> c{Be_from_principal<Real, D>(eps, ps.Q), tensor_from_principal<Real, D>(tau, ps.Q), Real(1)};
  if constexpr (D == 2) c.Bc_zz = Be_zz_from_principal(eps);
  return c;
}

/// The contact state a particle takes when it detaches (D reaches 1): its elastic state with the
/// tension removed, so the compression it carried goes on through the collision stress instead
/// of being released in one step (docs/solid.md "Detachment keeps the compression").
template <int D>
GEOSPH_HD CollisionUpdate<D> contact_state_at_detachment(const Mat<D>& Be, Real Be_zz, const Elastic& el) {
  return collision_stress_update<D>(Be, Be_zz, Mat<D>::Zero(), Real(0), el);
}

}  // namespace geosph::solid
