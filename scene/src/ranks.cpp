// RankedSolidScene (ranks.hpp): a dry case's solid on MPI ranks, rebalanced as the mass moves.
#include "geosph/scene/ranks.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/exec/with_backend.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/core/particles/shapes.hpp"
#include "geosph/scene/solid_case.hpp"

namespace geosph::scene {

template <int D>
RankedSolidScene<D>::RankedSolidScene(const par::Communicator& comm, const CaseSpec& spec, const ParticleSet<D>& share, Real reach,
                                      exec::Backend backend)
    : comm_(comm), spec_(spec), reach_(reach), backend_(backend) {
  kernel_radius_ = CubicSpline<D>::from_spacing(Real(spec.demo.spacing), Real(spec.demo.radius_factor)).radius();
  if (!(reach >= kernel_radius_))
    throw std::invalid_argument("ranks: a halo reaching " + std::to_string(reach) + " m, less than the kernel's radius " +
                                std::to_string(kernel_radius_) + " m");
  // A load's region must hold particles of its body somewhere (make_solid_case checks that on one
  // rank; here each rank holds a part): counted over the ranks, refused on every rank alike.
  const auto& loads = spec.in<D>().loads;
  if (!loads.empty()) {
    const auto x = share.template get<Vec<D>>(geosph::field::position);
    const auto body = share.template get<Index>(geosph::field::body);
    std::vector<double> loaded(loads.size(), 0.0);
    for (Index i = 0; i < share.size(); ++i) {
      Index k_last = -1;
      for (std::size_t k = 0; k < loads.size(); ++k)  // later tables win, as in make_solid_case
        if (loads[k].body == body[i] && shapes::contains(loads[k].region, x[i])) k_last = Index(k);
      if (k_last >= 0) loaded[std::size_t(k_last)] += 1;
    }
    loaded = comm_.sum(loaded);
    for (std::size_t k = 0; k < loads.size(); ++k)
      if (loaded[k] == 0)
        throw std::invalid_argument("loads[" + std::to_string(k) + "] ('" + loads[k].name + "'): its region holds no particle of its body");
  }
  build(share, true);
}

template <int D>
void RankedSolidScene<D>::build(const ParticleSet<D>& share, bool first) {
  par::RankPart<D> part = par::split_over_ranks(comm_, share, reach_);
  dec_ = std::move(part.decomposition);
  ParticleSet<D>& local = part.local;
  if (first) {
    scene_ = make_solid_scene<D>(spec_, local, backend_, /*whole_set=*/false);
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
  const ParticleSet<D> h = scene_.solid.stepper->host_copy();
  std::vector<Index> keep(std::size_t(halo_->owned()));
  for (Index i = 0; i < halo_->owned(); ++i) keep[std::size_t(i)] = i;
  return select_particles(h, keep);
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
    const double moved = scene_.solid.stepper->halo_motion();
    if (2 * moved > 0.5 * double(reach_ - kernel_radius_)) rebalance();
  }
  scene_.step(dt);
}

template class RankedSolidScene<2>;
template class RankedSolidScene<3>;

}  // namespace geosph::scene
