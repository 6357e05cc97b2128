#pragma once
// A dry solid case ready to step, the way `geosph run` steps it: the solid case (stepper, tools,
// load programs) and the time loop that drives it (coupling::CoupledStepper without a seepage
// model: the clock, each tool's velocity or force program, the surface loads), plus the
// self-weight stage. For library users who build a case in code or from a file and step it
// themselves (docs/api/scene.md; examples/drive-solid-cpp).
#include <memory>

#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/scene/solid_case.hpp"

namespace geosph::scene {

template <int D>
struct SolidScene {
  SolidCase<D> solid;
  std::unique_ptr<coupling::CoupledStepper<D>> loop;
  /// One step of dt: tool programs and loads at the clock's time, then the solid's step.
  void step(Real dt) { loop->step(dt); }
  double time() const { return loop->time(); }
  /// The force the other bodies exert on body b through contact (a tool: the measured load).
  Vec<D> body_force(Index b) { return solid.stepper->body_force(b); }
  /// The body id of the tool named `name`; std::invalid_argument when there is none.
  Index tool(const std::string& name) const;
};

/// The step a run of the case takes (method.md section 7): time.dt when the case gives one and it
/// is within `bound` (the stable bound, SolidCase::stable_dt) or time.force_dt is set, else the
/// bound. std::invalid_argument (naming the key and the bound) for a dt above it, unforced.
double run_dt(const CaseSpec& spec, double bound);

/// make_solid_case for `host` (generate_particles, or a set of one's own with the same fields),
/// and the time loop with the case's load programs. Throws as make_solid_case does (`whole_set`:
/// as there).
template <int D>
SolidScene<D> make_solid_scene(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend, bool whole_set = true);

/// The case's self-weight stage (solid.stage_iterations steps of dt with damping
/// solid.stage_damping, tools at rest, loads at their t = 0 pressure; no simulated time), then
/// the case's initial velocities again from `host0` (the set the scene was built from). False,
/// and nothing done, when the case has no stage. std::runtime_error when the state is not finite
/// after it.
template <int D>
bool run_self_weight_stage(const CaseSpec& spec, SolidScene<D>& scene, const ParticleSet<D>& host0, Real dt);

}  // namespace geosph::scene
