#pragma once
// Reordering particles for memory locality: after a reorder by cell, particles close in space are
// close in memory, so the neighbour gathers of the hot passes hit the same cache lines.
// new[i] = old[perm[i]] for every field; lists built on the old order are remapped with
// permute_list (or rebuilt).
#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/core/particles/particle_set.hpp"

namespace geosph {

/// Gather every field of `ps` through `perm` (a permutation of 0..n-1, in ps's memory space).
template <int D, class Space>
void reorder_particles(Space, ParticleSet<D>& ps, exec::View<const Index> perm);

/// The list of the reordered particles: row i is old row perm[i] with every j replaced by
/// inverse[j] (inverse[perm[i]] == i).
template <class Space>
void permute_list(Space, const nbr::NeighbourList& in, exec::View<const Index> perm,
                  exec::View<const Index> inverse, nbr::NeighbourList& out);

/// inverse[perm[i]] = i.
template <class Space>
void invert_permutation(Space, exec::View<const Index> perm, exec::View<Index> inverse);

}  // namespace geosph
