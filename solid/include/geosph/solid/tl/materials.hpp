#pragma once
// Several materials of one constitutive family in one solid (strata of a slope, a sample and
// its platens). Each particle carries a material index; the table is small and trivially
// copyable, so kernels capture it by value (8 Mohr–Coulomb materials are about 1 KB of kernel
// parameters). Mixing families (an elastic body beside a Mohr–Coulomb one) is done by the most
// general family with parameters that never yield (docs/solid.md).
#include <stdexcept>
#include <vector>

#include "geosph/solid/constitutive/elastic.hpp"

namespace geosph::solid {

/// One material: its constitutive model and damage limit (D = min(1, eps_p / eps_limit); 0: no
/// damage).
///
/// ambient_pressure p_a [Pa] (compression positive) is the pressure of the medium around the
/// body, a triaxial cell's confining pressure: the internal force is computed from the stress
/// relative to -p_a I, so the body's free surface carries the traction -p_a n (on the deformed
/// surface: Nanson's J F^-T) and a body at sigma = -p_a I is in equilibrium exactly (docs/solid.md).
template <class Model>
struct Material {
  Model model;
  Real eps_limit = 0;
  Real ambient_pressure = 0;
};

inline constexpr int max_materials = 8;

template <class Model>
struct MaterialTable {
  Model model[max_materials];
  Real eps_limit[max_materials];
  Real ambient_pressure[max_materials];
  int count = 0;

  static MaterialTable from(const std::vector<Material<Model>>& m) {
    if (m.empty()) throw std::invalid_argument("solid: at least one material is needed");
    if (int(m.size()) > max_materials)
      throw std::invalid_argument("solid: at most " + std::to_string(max_materials) + " materials per solid");
    MaterialTable t{};
    t.count = int(m.size());
    for (int k = 0; k < t.count; ++k) {
      t.model[k] = m[std::size_t(k)].model;
      t.eps_limit[k] = m[std::size_t(k)].eps_limit;
      t.ambient_pressure[k] = m[std::size_t(k)].ambient_pressure;
    }
    return t;
  }
  bool any_damage() const {
    for (int k = 0; k < count; ++k)
      if (eps_limit[k] > 0) return true;
    return false;
  }
};

/// The elastic part of every material: what the collision stress, the hourglass control and the
/// time-step bound need, independent of the family.
struct ElasticTable {
  Elastic el[max_materials];
  Real E[max_materials];  // Young's moduli, kept so the force pass's pairs divide nothing
  Real eps_limit[max_materials];
  Real ambient_pressure[max_materials];  // the contact force is relative to it too (tl/detail/passes.hpp)
  template <class Model>
  static ElasticTable from(const MaterialTable<Model>& t) {
    ElasticTable e{};
    for (int k = 0; k < t.count; ++k) {
      e.el[k] = t.model[k].el;
      e.E[k] = t.model[k].el.E();
      e.eps_limit[k] = t.eps_limit[k];
      e.ambient_pressure[k] = t.ambient_pressure[k];
    }
    return e;
  }
};

}  // namespace geosph::solid
