#include "geosph/scene/solid_scene.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "geosph/core/exec/with_backend.hpp"

namespace geosph::scene {

double run_dt(const CaseSpec& spec, double bound) {
  if (!spec.solid.dt_given) return bound;
  const double dt = spec.time.dt;
  if (dt > bound && !spec.solid.force_dt)
    throw std::invalid_argument(fmt::format("time.dt = {:g} s exceeds the stable bound {:g} s (cfl {:g} * d / c_p); "
                                            "lower it, or set time.force_dt = true to run anyway",
                                            dt, bound, spec.solid.cfl));
  return dt;
}

template <int D>
Index SolidScene<D>::tool(const std::string& name) const {
  for (const auto& [n, id] : solid.tools)
    if (n == name) return id;
  throw std::invalid_argument("no tool named '" + name + "' in the scene");
}

template <int D>
SolidScene<D> make_solid_scene(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend, bool whole_set) {
  SolidScene<D> s;
  s.solid = make_solid_case<D>(spec, host, backend, whole_set);
  s.loop = exec::with_backend(backend, [&](auto space) {
    return coupling::make_coupled_stepper<D, decltype(space)>(*s.solid.stepper, nullptr);
  });
  s.loop->set_loads(s.solid.loads);
  return s;
}

template <int D>
bool run_self_weight_stage(const CaseSpec& spec, SolidScene<D>& scene, const ParticleSet<D>& host0, Real dt) {
  if (spec.solid.stage_iterations <= 0) return false;
  scene.loop->geostatic(int(spec.solid.stage_iterations), dt, Real(spec.solid.stage_damping));
  // The stage ends at rest; the run starts from the case's initial velocities.
  restore_initial_velocities<D>(host0, *scene.solid.stepper);
  if (!std::isfinite(scene.solid.stepper->kinetic_energy()))
    throw CollectiveError("self-weight stage: the state is not finite after the stage");  // (the energy is the ranks')
  return true;
}

template struct SolidScene<2>;
template struct SolidScene<3>;
template SolidScene<2> make_solid_scene(const CaseSpec&, ParticleSet<2>&, exec::Backend, bool);
template SolidScene<3> make_solid_scene(const CaseSpec&, ParticleSet<3>&, exec::Backend, bool);
template bool run_self_weight_stage(const CaseSpec&, SolidScene<2>&, const ParticleSet<2>&, Real);
template bool run_self_weight_stage(const CaseSpec&, SolidScene<3>&, const ParticleSet<3>&, Real);

}  // namespace geosph::scene
