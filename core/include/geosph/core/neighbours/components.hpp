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
// A template over the space, with GEOSPH_HD lambdas: include it only where the space's code is
// compiled (a *_impl.hpp driver, instantiated by a *_host.cpp and a *_cuda.cu).
#include "geosph/core/exec/atomic.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/exec/memory.hpp"

namespace geosph::nbr {

namespace detail {

/// The root of slot x's tree, halving the path on the way (each slot passed is pointed at its
/// grandparent). Every slot's parent is at most the slot itself (hooks put the larger root under
/// the smaller), so any ancestor written by any thread is a valid parent.
GEOSPH_HD inline Index find_root(exec::View<Index> parent, Index x) {
  Index p = exec::relaxed_load(parent[x]);
  while (p != x) {
    const Index g = exec::relaxed_load(parent[p]);
    if (g != p) exec::relaxed_store(parent[x], g);
    x = p;
    p = g;
  }
  return x;
}

/// Joins the trees of slots a and b: the larger root is hooked under the smaller by a
/// compare-and-swap, tried again from the new roots when another thread hooked it first.
GEOSPH_HD inline void join(exec::View<Index> parent, Index a, Index b) {
  Index ra = find_root(parent, a), rb = find_root(parent, b);
  while (ra != rb) {
    if (ra > rb) {
      const Index t = ra;
      ra = rb;
      rb = t;
    }
    if (exec::atomic_cas(parent[rb], rb, ra) == rb) return;
    ra = find_root(parent, ra);
    rb = find_root(parent, rb);
  }
}

}  // namespace detail

/// Labels the components of the graph: `lab` holds on entry i for an ordinary row and -1 for a
/// grounded one, on return -1 for every row of a component with a grounded row and the
/// component's least index for the others. `parent` is scratch of n + 1 entries (slot 0 the
/// ground, slot i + 1 row i).
template <class Space>
void label_components(Space, Index n, exec::View<const Index> offs, exec::View<const Index> nb, exec::View<Index> lab,
                      exec::View<Index> parent) {
  exec::for_each(Space{}, n + 1, [=] GEOSPH_HD(Index s) { parent[s] = s == 0 || lab[s - 1] < 0 ? Index(0) : s; });
  exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
    for (Index k = offs[i]; k < offs[i + 1]; ++k)
      if (nb[k] != i) detail::join(parent, i + 1, nb[k] + 1);
  });
  exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { lab[i] = detail::find_root(parent, i + 1) - 1; });
}

}  // namespace geosph::nbr
