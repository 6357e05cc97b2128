#pragma once
// Lattice particles inside shapes. Particles sit at the centres of a cubic (square) lattice of
// spacing d anchored on the shape (lattice_anchor + (k + 1/2) d), so a box whose sides are
// multiples of d is filled exactly and discs/rings are symmetric about their axes.
//
// Mass and volume are exact: every particle of a body gets V0 = volume(shape) / N and
// m = rho V0, so the body's total mass is rho * volume(shape) whatever the lattice cuts off.
#include <vector>

#include "geosph/core/particles/particle_set.hpp"
#include "geosph/core/particles/shapes.hpp"

namespace geosph {

template <int D>
struct BodyParticles {
  std::vector<Vec<D>> x;
  Real volume_each = 0;
  Real mass_each = 0;
};

/// Particles of one body. Throws std::invalid_argument (message starting with `what`) if the shape
/// is degenerate or holds no lattice point.
template <int D>
BodyParticles<D> generate_lattice(const shapes::Shape<D>& shape, Real spacing, Real density,
                                  const std::string& what);

/// One body as it enters a scene.
template <int D>
struct BodySpec {
  shapes::Shape<D> shape;
  Real density = 0;
  Index id = 0;
  std::string name;
};

/// A host particle set with the standard fields x, X, v, m, V0 and body for all bodies, in
/// body order.
template <int D>
ParticleSet<D> generate_bodies(const std::vector<BodySpec<D>>& bodies, Real spacing);

}  // namespace geosph
