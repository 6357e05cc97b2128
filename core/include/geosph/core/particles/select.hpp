#pragma once
// A subset of a host particle set (e.g. the particles kept after an excavation).
#include <vector>

#include "geosph/core/particles/particle_set.hpp"

namespace geosph {

/// The particles `keep` (indices into `ps`, any order, no repeats) with every field, in that
/// order, on the host. Values are copied bit for bit. Throws std::invalid_argument for an index
/// out of range or repeated, std::logic_error when `ps` is not in host memory.
template <int D>
ParticleSet<D> select_particles(const ParticleSet<D>& ps, const std::vector<Index>& keep);

}  // namespace geosph
