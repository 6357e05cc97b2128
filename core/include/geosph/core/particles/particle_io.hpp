#pragma once
// Particle sets to and from the writers: the fields of a host set as io::FieldRefs, and a host set
// rebuilt from a checkpoint.
#include <string>
#include <vector>

#include "geosph/core/io/checkpoint.hpp"
#include "geosph/core/io/field.hpp"
#include "geosph/core/particles/particle_set.hpp"

namespace geosph {

/// Views of the named fields of a host set (all fields when `names` is empty). An unknown name
/// throws std::invalid_argument listing the fields the set has.
template <int D>
std::vector<io::FieldRef> field_refs(const ParticleSet<D>& host, const std::vector<std::string>& names = {});

/// A host set holding every field of the checkpoint (which must be of dimension D).
template <int D>
ParticleSet<D> particles_from_checkpoint(const io::Checkpoint& c, const std::string& source);

}  // namespace geosph
