// RankedWaterScene (water_ranks.hpp): a coupled soil-water case on MPI ranks.
#include "geosph/scene/water_ranks.hpp"

#include "geosph/core/particles/select.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <vector>

namespace geosph::scene {

template <int D>
RankedWaterScene<D>::RankedWaterScene(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share, Real reach,
                                      exec::Backend backend)
    : comm_(comm), spec_(spec), reach_(reach), backend_(backend) {
  kernel_radius_ = halo_kernel_radius<D>(spec, reach);
  RankedSolidScene<D>::check_share(comm_, spec_, share);
  particles_ = Index(comm_.sum(std::int64_t(share.size())));
  build(share, true);
}

template <int D>
void RankedWaterScene<D>::build(const ParticleSet<D>& share, bool first) {
  par::RankPart<D> part = par::split_over_ranks(comm_, share, reach_);
  dec_ = std::move(part.decomposition);
  ParticleSet<D>& local = part.local;
  if (!local.has(global_id_field)) throw std::invalid_argument("ranks: the particles have no global id (add_global_ids)");
  if (first) {
    halo_ = std::move(part.halo);  // (the first build: no stepper holds an older one)
    c_ = make_water_case<D>(spec_, local, backend_, halo_.get());
    // (the builder added the particle kinds to `local`; the velocities are still the case's)
    initial_velocities_ = initial_velocities_of<D>(local);
  } else {
    // The particles carry their whole state (the water's among it): the solid and the water are
    // rebuilt from it as after an excavation; loads and the clock carry on.
    const double t = c_.coupled->time();
    const auto steps = c_.coupled->steps();
    c_.coupled.reset();
    c_.seepage.reset();
    c_.water.reset();
    c_.solid.stepper.reset();
    halo_ = std::move(part.halo);
    c_.halo = halo_.get();
    rebuild_water_case<D>(spec_, c_, local);
    c_.coupled->set_clock(t, steps);
    c_.solid.stable_dt = c_.solid.stepper->stable_dt(Real(spec_.solid.cfl));
  }
  steps_since_check_ = 0;
}

template <int D>
void RankedWaterScene<D>::rebalance() {
  const ParticleSet<D> mine = owned_fields<D>(c_.solid.stepper->particles(), halo_->owned(), {});
  build(mine, false);
  ++rebalances_;
}

template <int D>
bool RankedWaterScene<D>::run_geostatic_stage(Real dt) {
  if (rebalances_ > 0 || c_.coupled->steps() > 0) throw std::logic_error("ranks: the geostatic stage runs before the first step");
  if (spec_.water.geostatic_iterations <= 0 && spec_.in<D>().excavation.empty()) return false;
  const Index removed = geostatic_and_excavate<D>(spec_, c_, dt, [&] { return excavate(); });
  // (a case with an excavation has no initial velocities: case_file.cpp refuses them, and the
  // snapshot's local indices are the first build's)
  if (removed == 0 && spec_.water.geostatic_iterations > 0) restore_initial_velocities<D>(initial_velocities_, *c_.solid.stepper);
  // The stage's last rebuild kept the halo planned by the unsettled positions: plan it again.
  rebalance();
  return true;
}

template <int D>
Index RankedWaterScene<D>::excavate() {
  if (spec_.in<D>().excavation.empty()) return 0;
  const auto t0 = std::chrono::steady_clock::now();
  ParticleSet<D> mine = owned_fields<D>(c_.solid.stepper->particles(), halo_->owned(), {});
  const std::vector<Index> keep = excavation_keep<D>(spec_, mine, mine.size());
  // The removed global ids of every rank, on every rank (a cut is a small share of the set): a
  // kept particle's new id is its old one less the removed ids below it, the order one rank keeps.
  const auto gid = mine.template get<Index>(global_id_field);
  std::vector<std::int64_t> gone;
  for (Index i = 0, k = 0; i < mine.size(); ++i) {
    if (k < Index(keep.size()) && keep[std::size_t(k)] == i) {
      ++k;
      continue;
    }
    gone.push_back(gid[i]);
  }
  std::vector<std::int64_t> removed_ids = par::all_gather_values(comm_, gone);
  std::sort(removed_ids.begin(), removed_ids.end());
  const Index removed = Index(removed_ids.size());
  if (removed == 0) return 0;
  auto renumber = [&](Index g) -> Index {
    const auto it = std::lower_bound(removed_ids.begin(), removed_ids.end(), std::int64_t(g));
    if (it != removed_ids.end() && *it == g) return -1;
    return g - Index(it - removed_ids.begin());
  };
  ParticleSet<D> kept = select_particles<D>(mine, keep);
  {
    auto g = kept.template get<Index>(global_id_field);
    for (Index i = 0; i < kept.size(); ++i) g[i] = renumber(g[i]);
  }
  re_reference_after_excavation<D>(kept);
  for (auto& p : c_.probe_index) p = p >= 0 ? renumber(p) : -1;  // (global ids on ranks; -1: excavated)
  particles_ -= removed;
  const auto probes = c_.probe_index;
  build(kept, false);
  c_.probe_index = probes;
  c_.removed += removed;
  c_.excavation_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return removed;
}

template <int D>
ParticleSet<D> RankedWaterScene<D>::gather_on_root(const std::vector<std::string>& names) const {
  return scene::gather_on_root<D>(comm_, c_.solid.stepper->particles(), halo_->owned(), names);
}

template <int D>
void RankedWaterScene<D>::step(Real dt) {
  if (++steps_since_check_ >= check_every) {
    steps_since_check_ = 0;
    if (rebalance_due(c_.solid.stepper->halo_motion(), reach_, kernel_radius_)) rebalance();
  }
  c_.step(dt);
}

template class RankedWaterScene<2>;
template class RankedWaterScene<3>;

}  // namespace geosph::scene
