#pragma once
// Coulomb friction of contact (docs/solid.md "Contact friction"): the collision strain of every
// particle in contact (sample and tool alike) goes through a cohesionless, non-dilatant
// Mohr–Coulomb return before the tension cut-off, so a contact stress can carry shear only in
// proportion to its compression.
//
// The coefficient: a thin layer of a Mohr–Coulomb material with friction angle phi_c and zero
// dilatancy, sheared to failure between two faces, carries tau / sigma_n = tan(delta) with
// sin(phi_c) = tan(delta) (Davis 1968: tan delta = sin phi cos psi / (1 - sin phi sin psi), psi = 0).
// So a wall friction coefficient mu = tan(delta) is phi_c = asin(mu), and mu < 1. mu = 0 is the
// zero-strength limit: the contact stress keeps only its mean (an isotropic pressure), which
// pushes along the contact normal alone. Without friction (the seed's, the default) contact shear
// is limited by nothing: platens and caps are perfectly rough.
#include "geosph/solid/constitutive/mohr_coulomb.hpp"
#include "geosph/solid/tl/materials.hpp"

namespace geosph::solid {

struct ContactFriction {
  bool on = false;
  bool frictionless = false;        // mu = 0
  MohrCoulomb mc[max_materials];    // c = 0, phi_c = asin(mu), psi = 0, each material's elasticity

  /// The returned principal contact strains of a particle of material k.
  GEOSPH_HD Vec3 operator()(Index k, const Vec3& eps) const {
    if (!on) return eps;
    if (frictionless) {
      const Real m = (eps[0] + eps[1] + eps[2]) / 3;
      return Vec3(m, m, m);
    }
    return Vec3(mc[k](eps, Real(0)).eps_e);
  }

  /// mu < 0: no friction limit.
  static ContactFriction from(const ElasticTable& t, int count, Real mu) {
    ContactFriction f;
    if (!(mu >= 0)) return f;
    f.on = true;
    f.frictionless = mu == 0;
    for (int k = 0; k < count; ++k) f.mc[k] = MohrCoulomb::make(t.el[k], Real(0), std::asin(mu), Real(0));
    return f;
  }
};

}  // namespace geosph::solid
