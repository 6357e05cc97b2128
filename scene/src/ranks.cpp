// RankedSolidScene (ranks.hpp): a dry case's solid on MPI ranks, rebalanced as the mass moves.
#include "geosph/scene/ranks.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/exec/with_backend.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/core/particles/shapes.hpp"
#include "geosph/scene/solid_case.hpp"

namespace geosph::scene {

bool rank_only_field(const std::string& name) { return name == global_id_field || name == solid::field::tl_row_count; }

template <int D>
void add_global_ids(ParticleSet<D>& all) {
  auto gid = all.has(global_id_field) ? all.template get<Index>(global_id_field) : all.template add<Index>(global_id_field);
  for (Index i = 0; i < all.size(); ++i) gid[i] = i;
}

template <int D>
ParticleSet<D> owned_fields(const ParticleSet<D>& live, Index m, const std::vector<std::string>& names) {
  // The owned particles are the set's first ones (the ghosts follow): one copy of that prefix of
  // each field wanted, from the stepper's own host set (a device set is copied to the host first).
  const ParticleSet<D> copied = live.space() == exec::MemorySpace::host ? ParticleSet<D>() : live.to_host();
  const ParticleSet<D>& ps = live.space() == exec::MemorySpace::host ? live : copied;
  ParticleSet<D> out(exec::MemorySpace::host, m);
  for (const auto& info : ps.fields()) {
    if (!names.empty() && info.name != global_id_field && std::find(names.begin(), names.end(), info.name) == names.end()) continue;
    out.add_raw(info);
    const auto& src = ps.raw(info.name);
    auto& dst = out.raw(info.name);
    const std::size_t count = std::size_t(m) * std::size_t(info.components);
    if (info.type == FieldType::real)
      exec::copy_bytes(exec::MemorySpace::host, dst.reals.data(), exec::MemorySpace::host, src.reals.data(), count * sizeof(Real));
    else
      exec::copy_bytes(exec::MemorySpace::host, dst.indices.data(), exec::MemorySpace::host, src.indices.data(), count * sizeof(Index));
  }
  return out;
}

template <int D>
ParticleSet<D> gather_on_root(const par::Communicator& comm, const ParticleSet<D>& local, Index owned,
                              const std::vector<std::string>& names) {
  const ParticleSet<D> mine = owned_fields<D>(local, owned, names);  // the named fields (all when none) and the global id
  ParticleSet<D> all = par::migrate(comm, mine, std::vector<int>(std::size_t(mine.size()), 0));
  if (comm.rank() != 0) return all;
  const auto gid = all.template get<Index>(global_id_field);
  std::vector<Index> order(std::size_t(all.size()), -1);
  for (Index i = 0; i < all.size(); ++i) {
    const Index g = gid[i];
    if (g < 0 || g >= all.size() || order[std::size_t(g)] >= 0)
      throw std::logic_error("ranks: the gathered particles' global ids are not 0..n-1 once each (at " + std::to_string(g) + ")");
    order[std::size_t(g)] = i;
  }
  return select_particles(all, order);
}

template <int D>
Index owned_index(const ParticleSet<D>& ps, Index owned, Index gid) {
  const auto g = ps.template get<Index>(global_id_field);
  if (ps.space() == exec::MemorySpace::host) {
    for (Index i = 0; i < owned; ++i)
      if (g[i] == gid) return i;
    return -1;
  }
  // A GPU rank's ids copied down for the search (a probe row's few lookups).
  std::vector<Index> ids(static_cast<std::size_t>(owned));
  exec::copy_bytes(exec::MemorySpace::host, ids.data(), ps.space(), g.data(), sizeof(Index) * ids.size());
  const auto it = std::find(ids.begin(), ids.end(), gid);
  return it == ids.end() ? Index(-1) : Index(it - ids.begin());
}

template <int D>
Index global_id(const ParticleSet<D>& ps, Index i) {
  Index g = -1;
  exec::copy_bytes(exec::MemorySpace::host, &g, ps.space(), ps.template get<Index>(global_id_field).data() + i, sizeof(Index));
  return g;
}

template <int D>
Real halo_kernel_radius(const CaseSpec& spec, Real reach) {
  const Real radius = CubicSpline<D>::from_spacing(Real(spec.demo.spacing), Real(spec.demo.radius_factor)).radius();
  if (!(reach >= radius))
    throw std::invalid_argument("ranks: a halo reaching " + std::to_string(reach) + " m, less than the kernel's radius " +
                                std::to_string(radius) + " m");
  return radius;
}

template <int D>
ParticleSet<D> initial_velocities_of(const ParticleSet<D>& local) {
  return owned_fields<D>(local, local.size(), {geosph::field::velocity, solid::field::kinematic});
}

template <int D>
RankedSolidScene<D>::RankedSolidScene(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share, Real reach,
                                      exec::Backend backend)
    : comm_(comm), spec_(spec), reach_(reach), backend_(backend) {
  kernel_radius_ = halo_kernel_radius<D>(spec, reach);
  check_share(comm_, spec_, share);
  build(share, true);
}

template <int D>
void RankedSolidScene<D>::check_share(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share) {
  // A checkpoint's particles: each rank checks its share; the first fault's text stays with the
  // rank that met it, the verdict is every rank's.
  std::string fault;
  if (share.has(solid::field::kinematic)) try {
      check_checkpoint_particles<D>(spec, share);
    } catch (const std::invalid_argument& e) {
      fault = e.what();
    }
  // A load's region must hold particles of its body somewhere, a region probe's deformable
  // particles (make_solid_case checks that on one rank; here each rank holds a part): counted
  // over the ranks, refused on every rank alike.
  const auto& loads = spec.in<D>().loads;
  const auto& regions = spec.in<D>().region_probes;
  std::vector<double> held(loads.size() + regions.size() + 1, 0.0);
  held.back() = fault.empty() ? 0.0 : 1.0;
  if (fault.empty() && (!loads.empty() || !regions.empty())) {
    const auto x = share.template get<Vec<D>>(geosph::field::position);
    const auto body = share.template get<Index>(geosph::field::body);
    for (Index i = 0; i < share.size(); ++i) {
      Index k_last = -1;
      for (std::size_t k = 0; k < loads.size(); ++k)  // later tables win, as in make_solid_case
        if (loads[k].body == body[i] && shapes::contains(loads[k].region, x[i])) k_last = Index(k);
      if (k_last >= 0) held[std::size_t(k_last)] += 1;
      const auto b = std::size_t(body[i]);
      const bool deformable = b < spec.body_extra.size() && !spec.body_extra[b].tool && !spec.body_extra[b].membrane;
      for (std::size_t k = 0; k < regions.size() && deformable; ++k)
        if (shapes::contains(regions[k].region, x[i])) held[loads.size() + k] += 1;
    }
  }
  held = comm.sum(held);
  if (held.back() > 0)
    throw std::invalid_argument(fault.empty() ? "another rank's part of the checkpoint does not fit the case (its message names why)" : fault);
  for (std::size_t k = 0; k < loads.size(); ++k)
    if (held[k] == 0)
      throw std::invalid_argument("loads[" + std::to_string(k) + "] ('" + loads[k].name + "'): its region holds no particle of its body");
  for (std::size_t k = 0; k < regions.size(); ++k)
    if (held[loads.size() + k] == 0)
      throw std::invalid_argument("region_probes[" + std::to_string(k) + "] ('" + regions[k].name + "'): its region holds no sample particle");
}

template <int D>
void RankedSolidScene<D>::build(const ParticleSet<D>& share, bool first) {
  par::RankPart<D> part = par::split_over_ranks(comm_, share, reach_);
  dec_ = std::move(part.decomposition);
  ParticleSet<D>& local = part.local;
  if (first) {
    if (!local.has(global_id_field)) throw std::invalid_argument("ranks: the particles have no global id (add_global_ids)");
    scene_ = make_solid_scene<D>(spec_, local, backend_, /*whole_set=*/false);
    // (the builder added the particle kinds to `local`; the velocities are still the case's)
    initial_velocities_ = initial_velocities_of<D>(local);
  } else {
    // The particles carry their whole state: the stepper is rebuilt from it as after an
    // excavation (make_solid_stepper keeps every field); tools, loads and the clock carry on.
    const double t = scene_.loop->time();
    const auto steps = scene_.loop->steps();
    scene_.loop.reset();
    scene_.solid.stepper = make_solid_stepper<D>(spec_, local, backend_);
    scene_.loop = exec::with_backend(backend_, [&](auto space) {
      return coupling::make_coupled_stepper<D, decltype(space)>(*scene_.solid.stepper, nullptr);
    });
    scene_.loop->set_loads(scene_.solid.loads);
    scene_.loop->set_clock(t, steps);
  }
  halo_ = std::move(part.halo);
  scene_.solid.stepper->set_halo(halo_.get());
  // The bound the builder took from this rank's particles alone; over the ranks now, so that
  // every rank steps the same dt.
  scene_.solid.stable_dt = scene_.solid.stepper->stable_dt(Real(spec_.solid.cfl));
  steps_since_check_ = 0;
}

template <int D>
ParticleSet<D> RankedSolidScene<D>::owned() const {
  return owned_fields<D>(scene_.solid.stepper->particles(), halo_->owned(), {});
}

template <int D>
ParticleSet<D> RankedSolidScene<D>::gather_on_root() const {
  return gather_on_root({});
}

template <int D>
ParticleSet<D> RankedSolidScene<D>::gather_on_root(const std::vector<std::string>& names) const {
  return scene::gather_on_root<D>(comm_, scene_.solid.stepper->particles(), halo_->owned(), names);
}

template <int D>
bool RankedSolidScene<D>::run_self_weight_stage(Real dt) {
  if (rebalances_ > 0 || scene_.loop->steps() > 0)
    throw std::logic_error("ranks: the self-weight stage runs before the first step");
  return scene::run_self_weight_stage<D>(spec_, scene_, initial_velocities_, dt);
}

template <int D>
void RankedSolidScene<D>::rebalance() {
  const ParticleSet<D> mine = owned();
  build(mine, false);
  ++rebalances_;
}

template <int D>
void RankedSolidScene<D>::step(Real dt) {
  if (++steps_since_check_ >= check_every) {
    steps_since_check_ = 0;
    if (rebalance_due(scene_.solid.stepper->halo_motion(), reach_, kernel_radius_)) rebalance();
  }
  scene_.step(dt);
}

template void add_global_ids(ParticleSet<2>&);
template void add_global_ids(ParticleSet<3>&);
template ParticleSet<2> owned_fields(const ParticleSet<2>&, Index, const std::vector<std::string>&);
template ParticleSet<2> gather_on_root(const par::Communicator&, const ParticleSet<2>&, Index, const std::vector<std::string>&);
template Index owned_index(const ParticleSet<2>&, Index, Index);
template Index global_id(const ParticleSet<2>&, Index);
template Real halo_kernel_radius<2>(const CaseSpec&, Real);
template ParticleSet<2> initial_velocities_of(const ParticleSet<2>&);
template ParticleSet<3> owned_fields(const ParticleSet<3>&, Index, const std::vector<std::string>&);
template ParticleSet<3> gather_on_root(const par::Communicator&, const ParticleSet<3>&, Index, const std::vector<std::string>&);
template Index owned_index(const ParticleSet<3>&, Index, Index);
template Index global_id(const ParticleSet<3>&, Index);
template Real halo_kernel_radius<3>(const CaseSpec&, Real);
template ParticleSet<3> initial_velocities_of(const ParticleSet<3>&);
template class RankedSolidScene<2>;
template class RankedSolidScene<3>;

}  // namespace geosph::scene
