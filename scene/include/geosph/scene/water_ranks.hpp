#pragma once
// A coupled soil-water case on MPI ranks (docs/parallel.md "Wet cases on ranks"): the case's
// particles split by recursive bisection as for a dry case (RankedSolidScene), each rank stepping
// the solid and the u-w-p pore water of its owned particles and the ghosts within `reach` of its
// box, the PPE's rows split with them (the distributed petsc or hypre solver). Rebalanced as the
// mass moves, as the dry scene is: bisected again by the current positions, migrated, the halo
// planned again and the solid and the water rebuilt from the particles' full state (pore
// pressure, water velocity, porosity among it; the clock and the PPE counters kept). The geostatic
// stage runs on the ranks and is followed by a rebalance (the settled positions are the ones the
// run's halo is planned by); so does the excavation after it: each rank removes its owned
// particles in the regions, the kept ones are re-referenced and renumbered over the ranks (the
// order one rank keeps), then rebuilt and rebalanced. Every projection and option of the water
// runs on ranks; a PPE solver of one process is refused on every rank alike.
#include <memory>

#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/scene/ranks.hpp"
#include "geosph/scene/water_case.hpp"

namespace geosph::scene {

template <int D>
class RankedWaterScene {
 public:
  /// `share`: this rank's part of the case's particles with field gid (add_global_ids before the
  /// split: generate_particles' set, or a checkpoint's with the water fields), any split. `reach`:
  /// the halo's width beyond each box, at least the kernel's radius. Collective; throws as
  /// make_water_case and RankedSolidScene::check_share do, on every rank alike.
  RankedWaterScene(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share, Real reach,
                   exec::Backend backend);
  /// One step of the coupled case. Every `check_every` steps it asks how far the particles have
  /// moved since the halo was planned and rebalances first when that has used half the halo's
  /// margin ((reach - kernel radius) / 2 of motion allowed: the water's U list needs the kernel
  /// radius plus twice the motion within the reach).
  void step(Real dt);
  /// Bisect by the current positions, migrate, plan the halo, rebuild. Collective.
  void rebalance();
  /// The case's geostatic stage (water.geostatic_iterations at dt) on the ranks and its
  /// [[excavation]] with the relaxation after it, then the case's initial velocities again (none
  /// after a cut: the case file refuses them), then a rebalance. Collective. False when the case
  /// has neither stage nor excavation.
  bool run_geostatic_stage(Real dt);
  /// The [[excavation]] now (what the stage runs after its iterations): every rank's owned
  /// particles in the regions removed, the kept ones re-referenced (re_reference_after_excavation)
  /// and numbered 0..n-1 in the order of their old global ids (as one rank's cut keeps them), the
  /// probes' particles renumbered (-1: excavated), the solid and the water rebuilt on a new
  /// bisection. Returns the number removed over the ranks. Collective.
  Index excavate();
  /// The particles over the ranks (after an excavation, fewer than the case made).
  Index particles() const { return particles_; }

  WaterCase<D>& water_case() { return c_; }
  const WaterCase<D>& water_case() const { return c_; }
  const par::GhostLayer& halo() const { return *halo_; }
  int rebalances() const { return rebalances_; }
  int check_every = 10;
  /// Every rank's owned particles on rank 0 in the order of their global ids (the named fields,
  /// all when empty); an empty set on the other ranks. Collective.
  ParticleSet<D> gather_on_root(const std::vector<std::string>& names = {}) const;
  Index owned_index(Index gid) const { return scene::owned_index<D>(c_.solid.stepper->particles(), halo_->owned(), gid); }
  const par::Communicator& communicator() const { return comm_; }

 private:
  void build(const ParticleSet<D>& share, bool first);

  par::Communicator comm_;
  CaseSpec spec_;
  Real reach_ = 0, kernel_radius_ = 0;
  exec::Backend backend_;
  par::Decomposition<D> dec_;
  // (declared before the case: its steppers hold the halo, so it outlives them)
  std::unique_ptr<par::GhostLayer> halo_;
  WaterCase<D> c_;
  ParticleSet<D> initial_velocities_;  // the first build's local v and kinds (the stage's restore)
  int rebalances_ = 0;
  long steps_since_check_ = 0;
  Index particles_ = 0;
};

extern template class RankedWaterScene<2>;
extern template class RankedWaterScene<3>;

}  // namespace geosph::scene
