#pragma once
// What the MPI tests share (tests/mpi): particle ids, jittered lattices and the reordered copy
// whose difference from a one-rank run is the round-off scale the ranks are held to.
#include <random>
#include <vector>

#include "geosph/core/particles/particle_set.hpp"
#include "geosph/core/particles/select.hpp"

namespace ranks_test {

inline constexpr const char* gid_field = "gid";

/// Adds field `gid` = the particle's index: its name across migrations.
template <int D>
void number_particles(geosph::ParticleSet<D>& ps) {
  auto gid = ps.template add<geosph::Index>(gid_field);
  for (geosph::Index i = 0; i < ps.size(); ++i) gid[i] = i;
}

/// Moves every particle (X and x alike) by up to `amplitude` spacings d in each axis, from a
/// fixed seed: off the regular lattice, where a stale ghost would go unseen (the kernel's support
/// then reaches only the first ghost layer, whose neighbourhoods are complete).
template <int D>
void jitter(geosph::ParticleSet<D>& ps, unsigned seed, double amplitude, double d) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  auto X = ps.template get<geosph::Vec<D>>(geosph::field::ref_position);
  auto x = ps.template get<geosph::Vec<D>>(geosph::field::position);
  for (geosph::Index i = 0; i < ps.size(); ++i) {
    for (int k = 0; k < D; ++k) X[i][k] += geosph::Real(u(rng) * d);
    x[i] = X[i];
  }
}

/// The same particles in reverse order: on one rank, every neighbour sum in another order and
/// nothing else changed, so its difference from the reference is the round-off scale.
template <int D>
geosph::ParticleSet<D> reversed_order(const geosph::ParticleSet<D>& ps) {
  std::vector<geosph::Index> r(std::size_t(ps.size()));
  for (geosph::Index i = 0; i < ps.size(); ++i) r[std::size_t(i)] = ps.size() - 1 - i;
  return geosph::select_particles(ps, r);
}

}  // namespace ranks_test
