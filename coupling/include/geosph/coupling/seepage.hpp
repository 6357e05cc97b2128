#pragma once
// The seepage-model interface: what pore water does to the soil in each coupled step
// (coupled_stepper.hpp shows the order). Two implementations here:
//   UwpSeepage       the built-in u–w–p module (fluid/water.hpp): PPE and corrector after the kick
//   ExternalSeepage  another group's model (PorePressureModel) gives pore pressure on the
//                    particles each step (optionally its gradient or the force density); the
//                    skeleton feels f_ext = -V grad p. The particles' mass is then the saturated
//                    mass rho_sat V0 (water moves with the skeleton; docs/coupling.md).
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/particles/halo.hpp"
#include "geosph/core/particles/particle_set.hpp"
#include "geosph/fluid/water.hpp"

namespace geosph::coupling {

template <int D>
class SeepageModel {
 public:
  virtual ~SeepageModel() = default;
  virtual std::string name() const = 0;
  /// Before the solid's stress pass (x^n, v^n): forces the solid's acceleration must include
  /// (field f_ext). t is the time at the end of the step.
  virtual void before_solid(double /*t*/, Real /*dt*/) {}
  /// After compute_acceleration (F, tau at x^n), before the kick: v still holds v^n.
  virtual void before_kick(double /*t*/, Real /*dt*/) {}
  /// After the kick: v holds the skeleton predictor v*; a model may correct it here.
  virtual void after_kick(Real /*dt*/) {}
  /// The last PPE's report (built-in module), else empty.
  virtual fluid::PpeReport last_ppe() const { return {}; }
  /// On ranks (CoupledStepper::set_halo, docs/parallel.md): the model's part of the scene is the
  /// solid's set, owned particles then ghosts. Refused (std::logic_error) by models that do not
  /// run on ranks.
  virtual void set_halo(HaloExchange* halo) {
    if (halo) throw std::logic_error("coupling: the seepage model '" + name() + "' does not run on ranks (docs/parallel.md)");
  }
};

/// An external pore-pressure model, evaluated on the host each step.
template <int D>
class PorePressureModel {
 public:
  enum class Provides { pressure, pressure_and_gradient, force_density };
  virtual ~PorePressureModel() = default;
  virtual Provides provides() const { return Provides::pressure; }
  /// x: current positions (host), t: time at the end of the step. Fill p[i] [Pa]; with
  /// pressure_and_gradient also g[i] = grad p [Pa/m]; with force_density g[i] is the force per
  /// unit volume the water exerts on the skeleton [N/m^3] (p then only for output).
  virtual void evaluate(double t, const std::vector<Vec<D>>& x, std::vector<Real>& p, std::vector<Vec<D>>& g) = 0;
};

/// The built-in u–w–p module as a seepage model (it must outlive this object).
template <int D>
class UwpSeepage final : public SeepageModel<D> {
 public:
  explicit UwpSeepage(fluid::PoreWater<D>& water) : water_(water) {}
  std::string name() const override { return "u-w-p"; }
  void before_kick(double t, Real dt) override {
    water_.begin_step(t);  // porosity from F(x^n), volumes, free surface, Dirichlet zones
    water_.predict(dt);    // v_w* from v^n
  }
  void after_kick(Real dt) override { last_ = water_.project(dt); }  // PPE, corrector: v, v_w
  fluid::PpeReport last_ppe() const override { return last_; }
  void set_halo(HaloExchange* halo) override { water_.set_halo(halo); }

 private:
  fluid::PoreWater<D>& water_;
  fluid::PpeReport last_;
};

/// An external model feeding pore pressure to the skeleton through f_ext.
template <int D>
class ExternalSeepage final : public SeepageModel<D> {
 public:
  /// `ps`: the solid stepper's particles; `force`: fluid::make_pressure_force on the same set.
  ExternalSeepage(ParticleSet<D>& ps, std::shared_ptr<PorePressureModel<D>> model,
                  std::unique_ptr<fluid::PressureForce<D>> force);
  std::string name() const override { return "external"; }
  /// Evaluates the model and applies its force. A model that resizes p or grad_p, or returns a
  /// value that is not finite (p, or grad_p where it provides one), stops the run with
  /// std::runtime_error naming the evaluation, t, the particle and its position; the particle
  /// fields are then as before the call (nothing of that evaluation is written).
  void before_solid(double t, Real dt) override;
  /// Evaluations of the model so far (one per step, the geostatic stage's included).
  long evaluations() const { return evaluations_; }

 private:
  ParticleSet<D>& ps_;
  std::shared_ptr<PorePressureModel<D>> model_;
  std::unique_ptr<fluid::PressureForce<D>> force_;
  std::vector<Vec<D>> x_, g_;
  std::vector<Real> p_;
  long evaluations_ = 0;
};

}  // namespace geosph::coupling
