#pragma once
// Checks on where the bodies of a scene start (issue 26): bodies that overlap, and a body far
// from all the others (usually a coordinate typed in the wrong unit, which also makes the
// neighbour grid's cells huge and the search quadratic).
#include <string>
#include <vector>

#include "geosph/core/particles/generate.hpp"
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

/// Throws std::invalid_argument naming the bodies when a particle of one body lies inside
/// another body's shape: shapes that overlap by half a spacing or more, whatever their lattices
/// (two lattices offset by d/2 in each axis keep their particles 0.71 d apart, which the distance
/// check of check_body_placement passes: a plate 7.5 spacings inside a disc started). Shapes that
/// only touch pass: a body's particles lie inside its own shape, the other shape's boundary at or
/// beyond them. `particles`: generate_bodies(bodies, ...), fields x and body.
template <int D>
void check_shape_overlap(const ParticleSet<D>& particles, const std::vector<BodySpec<D>>& bodies, Real spacing);

}  // namespace geosph
