#pragma once
// The coupled time loop: solid and pore-water passes of one step, in one readable place.
//
//   step(dt):
//     loads.before_step      surface pressures p(t), prescribed tool velocities v(t + dt/2)
//     seepage.before_solid   external model: p (and grad p) on the particles -> f_ext
//     solid.compute_acceleration   stress pass at x^n (F, sigma'), a = (f_int + f_ext)/m + g
//     loads.after_forces     force-driven tools: v += dt (F_contact + M g + F(t)) / M
//     seepage.before_kick    u–w–p: porosity from F, free surface, Dirichlet zones; v_w* from v^n
//     solid.kick             v* = v^n + dt a  (fixed components held; tools, ghosts)
//     seepage.after_kick     u–w–p: PPE div(K grad p) = div q*, corrector writes v^{n+1}, v_w^{n+1}
//     solid.drift            x^{n+1} = x^n + dt v^{n+1}
//
// The geostatic stage (method.md §6) runs `iterations` such steps with the velocities damped
// (dynamic relaxation), then zeroes v and v_w. **Decision:** particles do move during the stage
// (by the settlement under self-weight): the solid computes F from positions, so stress cannot
// build up with x held (docs/coupling.md). During the stage the tools are at rest and the
// surface loads at their pressure of t = 0 (solid::LoadProgram::hold).
//
// Without a seepage model this is the solid's own time loop (dry scenes: the loads, the tools'
// programs and the self-weight stage are the same as in wet ones).
#include <cstdint>
#include <memory>

#include "geosph/coupling/seepage.hpp"
#include "geosph/solid/loads/load_program.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

namespace geosph::coupling {

template <int D>
class CoupledStepper {
 public:
  CoupledStepper(solid::SolidStepper<D>& solid, SeepageModel<D>* seepage) : solid_(solid), seepage_(seepage) {}
  virtual ~CoupledStepper() = default;

  /// The loads and tool programs applied each step (none by default). The stepper keeps its
  /// own copy (with the force-driven tools' state).
  void set_loads(const solid::LoadProgram<D>& loads) {
    loads_ = loads.empty() ? nullptr : std::make_unique<solid::LoadProgram<D>>(loads);
  }

  void step(Real dt) {
    const double t_end = t_ + double(dt);
    if (loads_ && !staging_) loads_->before_step(solid_, t_, dt);
    if (seepage_) seepage_->before_solid(t_end, dt);
    solid_.compute_acceleration(dt);
    if (loads_ && !staging_) loads_->after_forces(solid_, t_, dt);
    if (seepage_) seepage_->before_kick(t_end, dt);
    solid_.kick(dt);
    if (seepage_) seepage_->after_kick(dt);
    solid_.drift(dt);
    t_ = t_end;
    ++steps_;
  }

  /// I_init steps from rest, v and v_w scaled by (1 - damping) after each, then v = v_w = 0. The
  /// clock and step count are reset afterwards (the stage is no part of the simulated time). The
  /// stage starts at rest too: an initial velocity belongs to the run after it (the program gives
  /// it back then), and carried into the stage it would move the ground while it settles.
  void geostatic(int iterations, Real dt, Real damping) {
    if (loads_) loads_->hold(solid_);
    scale_velocities(0);
    staging_ = true;
    for (int k = 0; k < iterations; ++k) {
      step(dt);
      if (damping > 0) scale_velocities(1 - damping);
    }
    staging_ = false;
    scale_velocities(0);
    t_ = 0;
    steps_ = 0;
  }

  /// One rank's part of a coupled scene (docs/parallel.md, "The water on ranks"): the solid's
  /// particles are the owned ones followed by the ghosts of `halo`; the solid's set_halo (its
  /// ghosts refreshed after each of its passes, the stress pass run again) and then the seepage
  /// model's (the pore water's refreshes, its PPE over the ranks). The passes of step() are then
  /// those of one rank; every rank must step alike (the passes exchange). Collective.
  void set_halo(HaloExchange* halo) {
    solid_.set_halo(halo);
    if (seepage_) seepage_->set_halo(halo);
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
  std::unique_ptr<solid::LoadProgram<D>> loads_;
  bool staging_ = false;
  double t_ = 0;
  std::int64_t steps_ = 0;
};

/// The stepper on Space (the solid's). Instantiated for Serial, OpenMP, Cuda.
template <int D, class Space>
std::unique_ptr<CoupledStepper<D>> make_coupled_stepper(solid::SolidStepper<D>& solid, SeepageModel<D>* seepage);

}  // namespace geosph::coupling
