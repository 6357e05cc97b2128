#pragma once
// A solid case as the run driver sees it: the solid module's stepper for the case's material
// model and backend, plus the tool probes.
#include <memory>
#include <string>
#include <vector>

#include "geosph/scene/case_spec.hpp"
#include "geosph/solid/loads/load_program.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

namespace geosph::scene {

template <int D>
struct SolidCase {
  std::unique_ptr<solid::SolidStepper<D>> stepper;
  Real stable_dt = 0;  // at the case's cfl
  std::vector<std::pair<std::string, Index>> tools;  // name, body id
  solid::LoadProgram<D> loads;          // surface pressures and every tool's program, by time
  std::vector<std::string> load_names;  // [[loads]] in order (load k: field surface_load = k)
};

/// Builds the stepper for `host` (generated bodies, with tool flags and velocities applied).
/// Throws std::invalid_argument for a dt above the stable bound unless time.force_dt.
/// `whole_set` false: `host` is one rank's part of the case (scene::RankedSolidScene), so a load's
/// or a region probe's region may hold none of its particles; the ranks check that together.
template <int D>
SolidCase<D> make_solid_case(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend, bool whole_set = true);

/// The stepper for a prepared host set (fields kind/material/fixed present): what make_solid_case
/// ends with, and how a set is rebuilt after particles were removed (excavation). Every field of
/// `host` is kept by the solid (stresses, F, plastic state).
template <int D>
std::unique_ptr<solid::SolidStepper<D>> make_solid_stepper(const CaseSpec& spec, const ParticleSet<D>& host, exec::Backend backend);

/// After a self-weight stage (which ends at rest): the sample particles get the velocities of
/// `host0` (the case's body velocities and [[initial_velocity]] tables) again, held components at
/// zero, so the run starts from the case's initial state on its settled ground. False (nothing
/// written) when no sample particle of `host0` moves.
template <int D>
bool restore_initial_velocities(const ParticleSet<D>& host0, solid::SolidStepper<D>& stepper);

/// A particle set from a checkpoint checked against the case (body ids, kinds, supports, load and
/// region-probe memberships): std::invalid_argument naming the field and particle. make_solid_case
/// runs it on the set it is given; on ranks, scene::RankedSolidScene::check_share on each share.
template <int D>
void check_checkpoint_particles(const CaseSpec& spec, const ParticleSet<D>& host);

}  // namespace geosph::scene
