#pragma once
// The benchmark's gather pass: kernel-summation density over a CSR list, one launch.
#include "geosph/core/neighbours/neighbour_list.hpp"

namespace geosph::bench {
template <int D, class Space>
void density_pass(Space, exec::View<const Vec<D>> x, exec::View<const Real> m, Real radius,
                  const nbr::NeighbourList& list, exec::View<Real> rho);
}
