#pragma once
// Connected components of a neighbour graph (CSR rows: row i's neighbours are nb[offs[i]] ...
// nb[offs[i + 1] - 1]) by union-find: one pass over the edges that joins the endpoints' trees
// (a compare-and-swap hooks the larger root under the smaller, finds halve their paths), one pass
// that points every row at its root; the same on every space. Rows whose label starts at -1 are
// "grounded": they join a ground that is less than every row, so at the end every row of a
// component that holds a grounded row is -1 and every row of the others holds its component's
// least index, whatever order the threads ran in. Used by the pore water's PPE to find the wet
// lumps that touch no Dirichlet row (fluid/src/water_impl.hpp, pin_floating_components).
//
// Two passes where min-label propagation took one pass pair a round, as many rounds as the
// graph's diameter in hops (about 50 a step on the 1e6 coupled block, 100 kernels and a host
// round trip every 4 rounds: docs/performance.md).
//
// Declared here, defined in detail/components_impl.hpp, instantiated per space by
// core/src/neighbours/components_host.cpp and components_cuda.cu.
#include "geosph/core/exec/memory.hpp"

namespace geosph::nbr {

/// Labels the components of the graph: `lab` holds on entry i for an ordinary row and -1 for a
/// grounded one, on return -1 for every row of a component with a grounded row and the
/// component's least index for the others. `parent` is scratch of n + 1 entries (slot 0 the
/// ground, slot i + 1 row i).
template <class Space>
void label_components(Space, Index n, exec::View<const Index> offs, exec::View<const Index> nb, exec::View<Index> lab,
                      exec::View<Index> parent);

}  // namespace geosph::nbr
