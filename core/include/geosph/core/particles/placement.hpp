#pragma once
// Checks on where the bodies of a scene start (issue 26): bodies that overlap, and a body far
// from all the others (usually a coordinate typed in the wrong unit, which also makes the
// neighbour grid's cells huge and the search quadratic).
#include <string>
#include <vector>

#include "geosph/core/particles/particle_set.hpp"

namespace geosph {

/// Throws std::invalid_argument naming the bodies when
///  - particles of two different bodies start closer than half the spacing (their shapes
///    overlap: the collision stress would throw them apart at the first step), or
///  - a body's bounding box is farther from every other body's than `distant_factor` times the
///    larger of the two boxes' sizes (0 turns this check off).
/// `x`: the positions; `body`: the body index of each particle; `names[b]`: body b's name.
template <int D>
void check_body_placement(const ParticleSet<D>& particles, const std::vector<std::string>& names, Real spacing,
                          double distant_factor = 10.0);

}  // namespace geosph
