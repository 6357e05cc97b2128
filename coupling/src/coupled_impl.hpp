#pragma once
// Space-specific pieces of the coupled stepper (velocity scaling for the geostatic stage).
#include "geosph/core/exec/for_each.hpp"
#include "geosph/coupling/coupled_stepper.hpp"

namespace geosph::coupling {

template <int D, class Space>
class CoupledStepperOn final : public CoupledStepper<D> {
 public:
  using CoupledStepper<D>::CoupledStepper;
  void scale_velocities(Real f) override {
    auto& ps = this->solid().particles();
    auto v = ps.template get<Vec<D>>(geosph::field::velocity);
    auto kin = exec::View<const Index>(ps.template get<Index>(solid::field::kinematic));
    exec::for_each(Space{}, ps.size(), [=] GEOSPH_HD(Index i) {
      if (kin[i] == 0) v[i] *= f;
    });
    if (ps.has(fluid::field::water_velocity)) {
      auto vw = ps.template get<Vec<D>>(fluid::field::water_velocity);
      exec::for_each(Space{}, ps.size(), [=] GEOSPH_HD(Index i) { vw[i] *= f; });
    }
  }
};

template <int D, class Space>
std::unique_ptr<CoupledStepper<D>> make_coupled_stepper(solid::SolidStepper<D>& solid, SeepageModel<D>* seepage) {
  return std::make_unique<CoupledStepperOn<D, Space>>(solid, seepage);
}

}  // namespace geosph::coupling

#define GEOSPH_INSTANTIATE_COUPLED(SPACE, D)                                                      \
  template std::unique_ptr<geosph::coupling::CoupledStepper<D>>                                   \
  geosph::coupling::make_coupled_stepper<D, SPACE>(geosph::solid::SolidStepper<D>&,               \
                                                   geosph::coupling::SeepageModel<D>*);
