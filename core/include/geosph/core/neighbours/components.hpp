#pragma once
// Connected components of a neighbour graph (CSR rows: row i's neighbours are nb[offs[i]] ...
// nb[offs[i + 1] - 1]), by min-label propagation with pointer jumping: each round one neighbour
// pass and one gather, no atomics, the same on every space. Rows whose label starts at -1 are
// "grounded": the -1 spreads through their component (the lower label always wins), so at the
// fixed point every row of a component that holds a grounded row is -1 and every row of the
// others holds its component's least index. Used by the pore water's PPE to find the wet lumps
// that touch no Dirichlet row (fluid/src/water_impl.hpp, pin_floating_components).
//
// A template over the space, with GEOSPH_HD lambdas: include it only where the space's code is
// compiled (a *_impl.hpp driver, instantiated by a *_host.cpp and a *_cuda.cu).
#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/exec/memory.hpp"

namespace geosph::nbr {

/// Propagates the labels `lab` (set by the caller: i for an ordinary row, -1 for a grounded one)
/// to the fixed point; `next` and `changed` are scratch of n entries. The loop's end is a count,
/// a host round trip, so it is taken every `per_count` rounds only (rounds at the fixed point
/// change nothing). Returns the rounds run.
template <class Space>
Index propagate_min_labels(Space, Index n, exec::View<const Index> offs, exec::View<const Index> nb,
                           exec::View<Index> lab, exec::View<Index> next, exec::View<Index> changed,
                           Index per_count = 4) {
  Index round = 0;
  for (; round < n; ++round) {
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
      Index m = lab[i];
      if (m >= 0)
        for (Index k = offs[i]; k < offs[i + 1]; ++k) m = lab[nb[k]] < m ? lab[nb[k]] : m;
      next[i] = m;
    });
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {  // pointer jumping
      const Index l = next[i] >= 0 ? next[next[i]] : Index(-1);
      changed[i] = l != lab[i] ? 1 : 0;
      lab[i] = l;
    });
    if ((round + 1) % per_count == 0 && exec::count_nonzero(Space{}, exec::View<const Index>(changed)) == 0) break;
  }
  return round + 1;
}

}  // namespace geosph::nbr
