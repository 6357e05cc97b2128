#pragma once
// A coupled soil-water case as the run driver sees it (docs/case-file.md "Pore water"): the
// solid case, the built-in u-w-p pore water on its particles, the coupled stepper, the geostatic
// stage and the excavation after it, and the PPE cost counters.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "geosph/scene/case_spec.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/scene/solid_case.hpp"

namespace geosph::scene {

/// b = dt n0 g / k, the step over the drag's relaxation time, of each wet material the case uses
/// (by SolidSpec::materials; -1 where no wet body uses it, infinity where k = 0). Above about 1 the
/// approximate projection's spread, not k, sets how far a pressure change goes (docs/fluid.md,
/// "Consolidation at large b").
std::vector<double> water_b(const CaseSpec& spec, double dt);

/// The projection a water case runs, and why (run.json's water.projection_choice).
struct ProjectionChoice {
  fluid::Projection projection = fluid::Projection::approximate;
  double b_max = 0;
  std::string reason;
};

/// water.projection as given, or for "auto" fluid::auto_projection: exact where the largest b is
/// above fluid::exact_projection_above_b, unless the case uses what only the approximate
/// projection supports (cavitation, impermeable faces, ppe.warm_start = false: the exact one's p_old
/// is the warm start), which the reason then names.
/// `dt`: the run's step (the case's dt, else the stable bound).
ProjectionChoice choose_projection(const CaseSpec& spec, double dt);

template <int D>
struct WaterCase {
  SolidCase<D> solid;
  fluid::WaterParams<D> params;
  ProjectionChoice projection;  // params.projection and why
  std::unique_ptr<fluid::PoreWater<D>> water;
  std::unique_ptr<coupling::UwpSeepage<D>> seepage;
  std::unique_ptr<coupling::CoupledStepper<D>> coupled;
  exec::Backend backend = exec::Backend::serial;
  std::vector<std::string> probe_names;
  std::vector<Index> probe_index;  // particle followed by each point probe
  // counters
  double ppe_assembly = 0, ppe_setup = 0, ppe_solve = 0, geostatic_seconds = 0, excavation_seconds = 0;
  std::int64_t ppe_iterations = 0, ppe_setups = 0, ppe_solves = 0, geostatic_steps = 0;
  std::int64_t ppe_outer_iterations = 0;  // exact projection: FCG iterations
  std::int64_t ppe_floating_rows = 0;     // rows of floating wet lumps held at p = 0, summed over steps
  std::int64_t ppe_floating_steps = 0;    // steps with at least one such row
  Index removed = 0;
  fluid::PpeReport last;
  /// On MPI ranks (scene::RankedWaterScene): the halo every stepper built for this case runs
  /// with (CoupledStepper::set_halo); nullptr on one rank. probe_index then holds global ids.
  HaloExchange* halo = nullptr;

  void step(Real dt);
};

/// Sets the water fields of a freshly generated host set (wet, n0 per material/body, water walls)
/// and scales the wet particles' mass to the grains' (1 - n0) rho_s V0 (body density = rho_s).
/// Call before make_solid_case.
template <int D>
void prepare_water_host(const CaseSpec& spec, ParticleSet<D>& host);

/// Solid case + pore water + coupled stepper on `backend`. A host set read from a checkpoint
/// (it has the water fields) is used as it is: no porosity or mass set-up again.
/// (`--resume` of a water case then skips the geostatic stage and the excavation, sets the
/// stepper's clock and restores the probe particles with set_probe_particles.)
/// With `halo` (one MPI rank's part of the case, scene::RankedWaterScene): `host` is the rank's
/// owned particles and ghosts, with field gid; the whole-set checks are left to the ranks
/// (RankedSolidScene::check_share), the stable dt is the bound over the ranks, the point probes
/// follow the particle nearest each point over the ranks (by global id), and what the water does
/// not do on ranks is refused on every rank alike (a one-rank PPE solver). Collective.
template <int D>
WaterCase<D> make_water_case(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend, HaloExchange* halo = nullptr);

/// The solid's stepper and the pore water rebuilt from `host`, a set with the case's whole state
/// (every field kept: after an excavation, or a rebalance on ranks); the clock and the counters
/// are the caller's to carry.
template <int D>
void rebuild_water_case(const CaseSpec& spec, WaterCase<D>& c, const ParticleSet<D>& host);

/// The geostatic stage (water.geostatic_iterations at dt), then the excavation: particles in the
/// [[excavation]] regions are removed (host copy, select, solid and water rebuilt from it: every
/// field of the kept particles survives). Returns the number removed.
template <int D>
Index geostatic_and_excavate(const CaseSpec& spec, WaterCase<D>& c, Real dt);
/// The same with the cut given (on ranks RankedWaterScene's, which renumbers over the ranks).
template <int D>
Index geostatic_and_excavate(const CaseSpec& spec, WaterCase<D>& c, Real dt, const std::function<Index()>& cut);

/// The particles the point probes follow, "i,j,..." (-1: excavated), for a checkpoint's metadata;
/// a resumed run follows the same particles (nearest-point search on moved or re-indexed
/// particles could pick a neighbour).
template <int D>
std::string probe_particles(const WaterCase<D>& c);

/// Restores probe_particles' list; std::invalid_argument when it does not fit the case or set
/// (`particles`: the case's count, where it is not the stepper's set: on ranks; -1: the set's).
template <int D>
void set_probe_particles(WaterCase<D>& c, const std::string& list, Index particles = -1);

/// Removes the particles inside the regions now (what geostatic_and_excavate does after the stage).
/// One rank's (on ranks RankedWaterScene::excavate).
template <int D>
Index excavate(const CaseSpec& spec, WaterCase<D>& c);

/// The indices among the first n particles of `h` that lie outside every [[excavation]] region (by
/// current position), in order.
template <int D>
std::vector<Index> excavation_keep(const CaseSpec& spec, const ParticleSet<D>& h, Index n);

/// The kept particles of an excavation re-referenced at their current configuration (X = x,
/// F = I, V0 = J V0, n0 = n; a collapsed particle keeps its reference), their T rows to be
/// recorded afresh on ranks.
template <int D>
void re_reference_after_excavation(ParticleSet<D>& kept);

}  // namespace geosph::scene
