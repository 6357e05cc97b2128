#pragma once
#include "gather.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/kernel/summation.hpp"

namespace geosph::bench {
template <int D, class Space>
void density_pass(Space space, exec::View<const Vec<D>> x, exec::View<const Real> m, Real radius,
                  const nbr::NeighbourList& list, exec::View<Real> rho) {
  const DensitySummation<D> sum{x, m, CubicSpline<D>(radius)};
  const Index* off = list.offsets.data();
  const Index* nb = list.indices.data();
  exec::for_each(space, x.size(), [=] GEOSPH_HD(Index i) { rho[i] = sum(i, nb, off[i], off[i + 1]); });
  exec::fence(space);
}
}  // namespace geosph::bench

#define GEOSPH_INSTANTIATE_BENCH_GATHER(SPACE)                                                         \
  template void geosph::bench::density_pass<3, SPACE>(SPACE, geosph::exec::View<const geosph::Vec<3>>, \
                                                      geosph::exec::View<const geosph::Real>, geosph::Real, \
                                                      const geosph::nbr::NeighbourList&, geosph::exec::View<geosph::Real>);
