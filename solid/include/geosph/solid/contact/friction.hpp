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
//
// By pair of bodies: mu(a, b) for the contact of body a with body b (a == b: a body's contact with
// itself: its debris, or parts that were more than 2h apart in the reference configuration), a
// default for the pairs not named. A particle carries one collision stress whatever it touches,
// so it takes the smallest coefficient of the pairs it is in contact with (a rough pair counts as
// no limit). Away from junctions both sides of an interface then use the interface's mu; a
// particle at a junction of a slippery and a rough interface slips, while its rough neighbour
// across the junction may not.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/solid/constitutive/mohr_coulomb.hpp"
#include "geosph/solid/tl/materials.hpp"

namespace geosph::solid {

/// One named pair's coefficient (mu < 0: rough, no limit).
struct ContactFrictionPair {
  Index a = 0, b = 0;
  Real mu = -1;
};

struct ContactFriction {
  /// Bodies whose pairs can be given their own coefficient (body ids 0..capacity-1); the pairs of
  /// bodies beyond take the default.
  static constexpr int body_capacity = 16;
  static constexpr int level_capacity = 8;  // distinct coefficients in one scene

  bool by_pair = false;  // some pair differs from the default
  Real mu_default = -1;  // < 0: rough
  Real level_mu[level_capacity] = {};
  std::int8_t pair_level[body_capacity][body_capacity] = {};  // index into level_mu, -1 rough
  Elastic el[max_materials];  // each material's elasticity (the contact layer's)

  /// The coefficient of the contact between bodies a and b (< 0: rough).
  GEOSPH_HD Real mu(Index a, Index b) const {
    if (!by_pair || a < 0 || b < 0 || a >= body_capacity || b >= body_capacity) return mu_default;
    const int l = pair_level[a][b];
    return l < 0 ? Real(-1) : level_mu[l];
  }

  /// The smaller limit of two coefficients (< 0: no limit).
  GEOSPH_HD static Real slipperier(Real m1, Real m2) {
    if (m1 < 0) return m2;
    if (m2 < 0) return m1;
    return m1 < m2 ? m1 : m2;
  }

  /// The returned principal contact strains of a particle of material k under coefficient mu.
  GEOSPH_HD Vec3 operator()(Index k, Real mu_c, const Vec3& eps) const {
    if (!(mu_c >= 0)) return eps;
    if (mu_c == 0) {
      const Real m = (eps[0] + eps[1] + eps[2]) / 3;
      return Vec3(m, m, m);
    }
    // phi_c = asin(mu): sin phi_c = mu, cos phi_c = sqrt(1 - mu^2); no cohesion, no dilatancy.
    const MohrCoulomb mc{el[k], mu_c, detail::m_sqrt(Real(1) - mu_c * mu_c), Real(0), LinearHardening{}};
    return Vec3(mc(eps, Real(0)).eps_e);
  }

  /// One coefficient for every pair (mu < 0: none), and `pairs` naming their own (each 0 <= mu < 1
  /// or rough). Throws std::invalid_argument for a body id beyond body_capacity or more distinct
  /// coefficients than level_capacity.
  static ContactFriction from(const ElasticTable& t, int count, Real mu_default,
                              const std::vector<ContactFrictionPair>& pairs = {}) {
    auto check = [](Real m) {
      if (std::isnan(double(m)) || m >= 1)
        throw std::invalid_argument("contact friction: mu must be in [0, 1) (or < 0: rough), got " + std::to_string(double(m)));
    };
    check(mu_default);
    for (const auto& p : pairs) check(p.mu);
    ContactFriction f;
    for (int k = 0; k < count; ++k) f.el[k] = t.el[k];
    f.mu_default = mu_default < 0 ? Real(-1) : mu_default;
    if (pairs.empty()) return f;
    int levels = 0;
    auto level_of = [&](Real m) -> std::int8_t {
      if (m < 0) return -1;
      for (int l = 0; l < levels; ++l)
        if (f.level_mu[l] == m) return std::int8_t(l);
      if (levels == level_capacity)
        throw std::invalid_argument("contact friction: at most " + std::to_string(level_capacity) + " distinct coefficients");
      f.level_mu[levels] = m;
      return std::int8_t(levels++);
    };
    const std::int8_t def = level_of(f.mu_default);
    for (auto& row : f.pair_level)
      for (auto& l : row) l = def;
    for (const auto& p : pairs) {
      if (p.a < 0 || p.b < 0 || p.a >= body_capacity || p.b >= body_capacity)
        throw std::invalid_argument("contact friction: pairs name bodies 0.." + std::to_string(body_capacity - 1) + " only");
      const std::int8_t l = level_of(p.mu < 0 ? Real(-1) : p.mu);
      f.pair_level[p.a][p.b] = f.pair_level[p.b][p.a] = l;
    }
    f.by_pair = true;
    return f;
  }
};

}  // namespace geosph::solid
