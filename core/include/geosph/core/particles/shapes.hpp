#pragma once
// Solid shapes that particles are generated in. Each shape knows its bounding box, whether a point
// lies inside, and its exact volume (area in 2D), so generated bodies carry the exact mass.
//
// 2D: box, disc, ring (disc with a concentric hole), polygon.
// 3D: box, cylinder, hollow cylinder (both along an axis x, y or z), extruded polygon (along z).
#include <string>
#include <variant>
#include <vector>

#include "geosph/core/types.hpp"

namespace geosph::shapes {

template <int D>
struct Box {
  Vec<D> min, max;
};

/// Disc (2D) or cylinder (3D, along `axis` from `base` over `length`), optionally hollow:
/// inner_radius 0 gives a full disc/cylinder, > 0 a ring / hollow cylinder.
template <int D>
struct Round {
  Vec<D> centre;  // 3D: centre of the base face
  Real radius = 0;
  Real inner_radius = 0;
  int axis = 2;       // 3D only
  Real length = 0;    // 3D only
};

/// Simple polygon (counter-clockwise or clockwise, not self-intersecting) in the x-y plane;
/// 3D: extruded along z from z0 to z1.
template <int D>
struct Polygon {
  std::vector<Vec2> vertices;
  Real z0 = 0, z1 = 0;  // 3D only
};

template <int D>
using Shape = std::variant<Box<D>, Round<D>, Polygon<D>>;

template <int D>
Box<D> bounds(const Shape<D>& s);
template <int D>
bool contains(const Shape<D>& s, const Vec<D>& p);
template <int D>
double volume(const Shape<D>& s);
/// A point the lattice is anchored to (box: its min corner; round: its axis; polygon: its first
/// vertex), so that symmetric shapes get symmetric particle sets.
template <int D>
Vec<D> lattice_anchor(const Shape<D>& s);
/// Throws std::invalid_argument with `what` in the message for degenerate shapes.
template <int D>
void validate(const Shape<D>& s, const std::string& what);

}  // namespace geosph::shapes
