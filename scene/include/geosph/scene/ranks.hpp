#pragma once
// A dry solid case on MPI ranks (docs/parallel.md "Cases on ranks"): the case's particles split
// by recursive bisection, each rank stepping its owned particles and the ghosts within `reach`
// of its box with the scene's solid and time loop (tools' programs, surface loads), and
// rebalanced as the mass moves: bisected again by the current positions, migrated, the halo
// planned again and the stepper rebuilt from the particles' full state (the clock kept). The T
// rows are checked complete after every rebuild (the solid's set_halo), the U set's halo each
// stress pass; rebalancing before the motion uses the halo's margin keeps contact within it.
#include <memory>
#include <string>
#include <vector>

#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/scene/solid_scene.hpp"

namespace geosph::scene {

/// The particle's name across migrations: its index in the set the ranks were given (the case's
/// generated set, or a checkpoint's), so that a run on ranks writes its particles in one rank's
/// order (gather_on_root) and a checkpoint resumes on any number of ranks.
inline constexpr const char* global_id_field = "gid";
/// Fields that exist only on ranks (the global id, the T rows' lengths the solid checks after a
/// rebalance): not part of the case's state, left out of the checks of a resumed run's fields.
bool rank_only_field(const std::string& name);
/// Adds (or renumbers) field gid = the particle's index.
template <int D>
void add_global_ids(ParticleSet<D>& all);

// What the ranked scenes (RankedSolidScene, RankedWaterScene) share about one rank's set, whose
// first `owned` particles are the rank's own and the rest ghosts:
/// The owned particles' named fields (all when `names` is empty) and their global ids, on the
/// host (one copy of the owned prefix of each field; a device set is copied to the host first).
template <int D>
ParticleSet<D> owned_fields(const ParticleSet<D>& local, Index owned, const std::vector<std::string>& names);
/// Every rank's owned particles' named fields on rank 0, in the order of their global ids; an
/// empty set on the other ranks. Collective. A rank sends at most 2 GiB in one exchange (MPI's
/// int counts): the gather fails on every rank alike beyond that.
template <int D>
ParticleSet<D> gather_on_root(const par::Communicator& comm, const ParticleSet<D>& local, Index owned,
                              const std::vector<std::string>& names);
/// The local index of the owned particle with global id `gid`, or -1 when another rank owns it
/// (a search of the owned ids: a probe row's few lookups; a device set's ids are copied down).
template <int D>
Index owned_index(const ParticleSet<D>& local, Index owned, Index gid);
/// The global id of local particle i (owned or ghost).
template <int D>
Index global_id(const ParticleSet<D>& local, Index i);
/// The case's kernel radius, checked against a halo reaching `reach` beyond each box
/// (std::invalid_argument when the halo is narrower).
template <int D>
Real halo_kernel_radius(const CaseSpec& spec, Real reach);
/// Whether the particles, `moved` at most since the halo was planned, have used half its margin
/// (reach - kernel radius, of which the neighbour lists need twice the motion): time to rebalance.
inline bool rebalance_due(double moved, Real reach, Real kernel_radius) { return 2 * moved > 0.5 * double(reach - kernel_radius); }
/// The velocities and kinds of a freshly built local set, what a stage restores after it.
template <int D>
ParticleSet<D> initial_velocities_of(const ParticleSet<D>& local);

template <int D>
class RankedSolidScene {
 public:
  /// `share`: this rank's part of the case's particles as generate_particles made them (any
  /// split; the ranks together hold each particle once, at x = X). `reach`: the halo's width
  /// beyond each box, at least the kernel's radius (a few spacings more leave room for motion
  /// between rebalances). Collective; throws as make_solid_scene and set_halo do.
  RankedSolidScene(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share, Real reach,
                   exec::Backend backend);
  /// The checks on the whole set that the builder makes on one rank and cannot on a rank's part:
  /// every load's and region probe's region holds particles (counted over the ranks), a
  /// checkpoint's particles fit the case (each share checked, the verdict agreed). Collective;
  /// throws std::invalid_argument on every rank alike (the ranks that met the fault with its
  /// text), so a caller may catch it and agree without a rank left waiting. The constructor runs
  /// it first.
  static void check_share(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share);
  /// One step of the case's loop. Every `check_every` steps it asks how far the particles have
  /// moved since the halo was planned and rebalances first when that has used half the halo's
  /// margin for contact ((reach - kernel radius) / 2 of motion allowed).
  void step(Real dt);
  /// Bisect by the current positions, migrate, plan the halo, rebuild. Collective.
  void rebalance();

  /// The scene on this rank; its solid.stable_dt is the bound over all ranks.
  SolidScene<D>& scene() { return scene_; }
  solid::SolidStepper<D>& stepper() { return *scene_.solid.stepper; }
  const par::GhostLayer& halo() const { return *halo_; }
  const par::Decomposition<D>& decomposition() const { return dec_; }
  int rebalances() const { return rebalances_; }
  int check_every = 10;
  /// This rank's owned particles with their full state, on the host.
  ParticleSet<D> owned() const;
  /// Every rank's owned particles on rank 0, in the order of their global ids (field gid: the
  /// order of the set the ranks were given), every field; an empty set on the other ranks.
  /// Collective. (Rank 0 holds the whole set for it: the output of `mpirun geosph run`.)
  ParticleSet<D> gather_on_root() const;
  /// The same with only the named fields (and the global id): a snapshot's, not the whole state.
  /// A rank sends at most 2 GiB in one exchange (MPI's int counts): the gather fails on every
  /// rank alike beyond that (about 4e6 particles of the whole 3D state, 2e7 of x and v alone).
  ParticleSet<D> gather_on_root(const std::vector<std::string>& names) const;
  /// The case's self-weight stage on the ranks (run_self_weight_stage, the initial velocities
  /// from the particles as given), before the first step. Collective.
  bool run_self_weight_stage(Real dt);
  /// The global id of local particle i (owned or ghost).
  Index global_id(Index i) const { return scene::global_id<D>(scene_.solid.stepper->particles(), i); }
  /// The local index of the owned particle with global id `gid`, or -1 when another rank owns it.
  Index owned_index(Index gid) const { return scene::owned_index<D>(scene_.solid.stepper->particles(), halo_->owned(), gid); }
  const par::Communicator& communicator() const { return comm_; }

 private:
  void build(const ParticleSet<D>& share, bool first);

  par::Communicator comm_;
  CaseSpec spec_;
  Real reach_ = 0, kernel_radius_ = 0;
  exec::Backend backend_;
  par::Decomposition<D> dec_;
  std::unique_ptr<par::GhostLayer> halo_;
  SolidScene<D> scene_;
  ParticleSet<D> initial_velocities_;  // the first build's local v and kinds (the stage's restore)
  int rebalances_ = 0;
  long steps_since_check_ = 0;
};

extern template class RankedSolidScene<2>;
extern template class RankedSolidScene<3>;

}  // namespace geosph::scene
