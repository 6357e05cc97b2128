#pragma once
// A dry solid case on MPI ranks (docs/parallel.md "Cases on ranks"): the case's particles split
// by recursive bisection, each rank stepping its owned particles and the ghosts within `reach`
// of its box with the scene's solid and time loop (tools' programs, surface loads), and
// rebalanced as the mass moves: bisected again by the current positions, migrated, the halo
// planned again and the stepper rebuilt from the particles' full state (the clock kept). The T
// rows are checked complete after every rebuild (the solid's set_halo), the U set's halo each
// stress pass; rebalancing before the motion uses the halo's margin keeps contact within it.
#include <memory>

#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/scene/solid_scene.hpp"

namespace geosph::scene {

template <int D>
class RankedSolidScene {
 public:
  /// `share`: this rank's part of the case's particles as generate_particles made them (any
  /// split; the ranks together hold each particle once, at x = X). `reach`: the halo's width
  /// beyond each box, at least the kernel's radius (a few spacings more leave room for motion
  /// between rebalances). Collective; throws as make_solid_scene and set_halo do.
  RankedSolidScene(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share, Real reach,
                   exec::Backend backend);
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

 private:
  void build(const ParticleSet<D>& share, bool first);

  par::Communicator comm_;
  CaseSpec spec_;
  Real reach_ = 0, kernel_radius_ = 0;
  exec::Backend backend_;
  par::Decomposition<D> dec_;
  std::unique_ptr<par::GhostLayer> halo_;
  SolidScene<D> scene_;
  int rebalances_ = 0;
  long steps_since_check_ = 0;
};

extern template class RankedSolidScene<2>;
extern template class RankedSolidScene<3>;

}  // namespace geosph::scene
