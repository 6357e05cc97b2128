#pragma once
// The coupled time loop: solid and pore-water passes of one step, in one readable place.
//
//   step(dt):
//     seepage.before_solid   external model: p (and grad p) on the particles -> f_ext
//     solid.compute_acceleration   stress pass at x^n (F, sigma'), a = (f_int + f_ext)/m + g
//     seepage.before_kick    u–w–p: porosity from F, free surface, Dirichlet zones; v_w* from v^n
//     solid.kick             v* = v^n + dt a  (fixed components held; tools, ghosts)
//     seepage.after_kick     u–w–p: PPE div(K grad p) = div q*, corrector writes v^{n+1}, v_w^{n+1}
//     solid.drift            x^{n+1} = x^n + dt v^{n+1}
//
// The geostatic stage (method.md §6) runs `iterations` such steps with the velocities damped
// (dynamic relaxation), then zeroes v and v_w. **Decision:** particles do move during the stage
// (by the settlement under self-weight): the solid computes F from positions, so stress cannot
// build up with x held (docs/coupling.md).
#include <cstdint>
#include <memory>

#include "geosph/coupling/seepage.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

namespace geosph::coupling {

template <int D>
class CoupledStepper {
 public:
  CoupledStepper(solid::SolidStepper<D>& solid, SeepageModel<D>* seepage) : solid_(solid), seepage_(seepage) {}
  virtual ~CoupledStepper() = default;

  void step(Real dt) {
    const double t_end = t_ + double(dt);
    if (seepage_) seepage_->before_solid(t_end, dt);
    solid_.compute_acceleration(dt);
    if (seepage_) seepage_->before_kick(t_end, dt);
    solid_.kick(dt);
    if (seepage_) seepage_->after_kick(dt);
    solid_.drift(dt);
    t_ = t_end;
    ++steps_;
  }

  /// I_init steps, v and v_w scaled by (1 - damping) after each, then v = v_w = 0. The clock
  /// and step count are reset afterwards (the stage is no part of the simulated time).
  void geostatic(int iterations, Real dt, Real damping) {
    for (int k = 0; k < iterations; ++k) {
      step(dt);
      if (damping > 0) scale_velocities(1 - damping);
    }
    scale_velocities(0);
    t_ = 0;
    steps_ = 0;
  }

  double time() const { return t_; }
  std::int64_t steps() const { return steps_; }
  /// Sets the clock of a stepper built from a checkpoint (--resume): the pressure zones' time
  /// tables read it.
  void set_clock(double t, std::int64_t steps) {
    t_ = t;
    steps_ = steps;
  }
  solid::SolidStepper<D>& solid() { return solid_; }
  SeepageModel<D>* seepage() { return seepage_; }

  /// v *= f and v_w *= f on deformable particles (fixed components stay zero).
  virtual void scale_velocities(Real f) = 0;

 private:
  solid::SolidStepper<D>& solid_;
  SeepageModel<D>* seepage_;
  double t_ = 0;
  std::int64_t steps_ = 0;
};

/// The stepper on Space (the solid's). Instantiated for Serial, OpenMP, Cuda.
template <int D, class Space>
std::unique_ptr<CoupledStepper<D>> make_coupled_stepper(solid::SolidStepper<D>& solid, SeepageModel<D>* seepage);

}  // namespace geosph::coupling
