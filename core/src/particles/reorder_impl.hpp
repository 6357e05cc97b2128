#pragma once
// Drivers behind reorder.hpp, instantiated per space in reorder_host.cpp / reorder_cuda.cu.
#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/particles/reorder.hpp"

namespace geosph {

namespace detail {
template <class Space, class T>
void gather_array(Space space, exec::Array<T>& a, Index n, int components,
                  exec::View<const Index> perm) {
  exec::Array<T> out(Space::memory, a.size(), a.label());
  auto src = a.view();
  auto dst = out.view();
  exec::for_each(space, n * components, [=] GEOSPH_HD(Index k) {
    const Index i = k / components, c = k - i * components;
    dst[k] = src[perm[i] * components + c];
  });
  a = std::move(out);
}
}  // namespace detail

template <int D, class Space>
void reorder_particles(Space space, ParticleSet<D>& ps, exec::View<const Index> perm) {
  if (perm.size() != ps.size()) throw std::invalid_argument("reorder: permutation size differs");
  for (const auto& info : ps.fields()) {
    auto& f = ps.raw(info.name);
    if (info.type == FieldType::real)
      detail::gather_array(space, f.reals, ps.size(), info.components, perm);
    else
      detail::gather_array(space, f.indices, ps.size(), info.components, perm);
  }
}

template <class Space>
void invert_permutation(Space space, exec::View<const Index> perm, exec::View<Index> inverse) {
  exec::for_each(space, perm.size(), [=] GEOSPH_HD(Index i) { inverse[perm[i]] = i; });
}

template <class Space>
void permute_list(Space space, const nbr::NeighbourList& in, exec::View<const Index> perm,
                  exec::View<const Index> inverse, nbr::NeighbourList& out) {
  const Index n = in.n;
  const auto mem = Space::memory;
  out.n = n;
  out.entries = in.entries;
  out.offsets = exec::Array<Index>(mem, n + 1, "neighbour offsets");
  out.indices = exec::Array<Index>(mem, Index(in.entries), "neighbour indices");
  auto ioff = in.offsets_view();
  auto iidx = in.indices_view();
  auto ooff = out.offsets.view();
  auto oidx = out.indices.view();
  exec::for_each(space, n + 1, [=] GEOSPH_HD(Index i) {
    ooff[i] = i == n ? 0 : ioff[perm[i] + 1] - ioff[perm[i]];
  });
  exec::exclusive_scan(space, exec::View<const Index>{ooff.data(), n + 1}, ooff);
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) {
    const Index src = perm[i];
    Index k = ooff[i];
    for (Index s = ioff[src]; s < ioff[src + 1]; ++s) oidx[k++] = inverse[iidx[s]];
  });
}

}  // namespace geosph

#define GEOSPH_INSTANTIATE_REORDER(SPACE)                                                       \
  template void geosph::reorder_particles<2, SPACE>(SPACE, geosph::ParticleSet<2>&,             \
                                                    geosph::exec::View<const geosph::Index>);   \
  template void geosph::reorder_particles<3, SPACE>(SPACE, geosph::ParticleSet<3>&,             \
                                                    geosph::exec::View<const geosph::Index>);   \
  template void geosph::invert_permutation<SPACE>(SPACE, geosph::exec::View<const geosph::Index>, \
                                                  geosph::exec::View<geosph::Index>);           \
  template void geosph::permute_list<SPACE>(SPACE, const geosph::nbr::NeighbourList&,           \
                                            geosph::exec::View<const geosph::Index>,            \
                                            geosph::exec::View<const geosph::Index>,            \
                                            geosph::nbr::NeighbourList&);
