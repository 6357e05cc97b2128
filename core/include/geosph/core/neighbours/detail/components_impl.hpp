#pragma once
// nbr::label_components (components.hpp): the union-find's passes. Included by the per-space
// instantiations (core/src/neighbours/components_host.cpp, components_cuda.cu) only.
#include "geosph/core/exec/atomic.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/neighbours/components.hpp"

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

#define GEOSPH_INSTANTIATE_COMPONENTS(SPACE)                                                              \
  template void geosph::nbr::label_components<SPACE>(SPACE, geosph::Index, geosph::exec::View<const geosph::Index>, \
                                                     geosph::exec::View<const geosph::Index>, geosph::exec::View<geosph::Index>, \
                                                     geosph::exec::View<geosph::Index>);
