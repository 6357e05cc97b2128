#include "geosph/core/particles/shapes.hpp"

#include <cmath>
#include <stdexcept>

namespace geosph::shapes {

namespace {
constexpr double pi = 3.14159265358979323846;

double polygon_area(const std::vector<Vec2>& v) {
  double a = 0;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const Vec2& p = v[i];
    const Vec2& q = v[(i + 1) % n];
    a += double(p.x()) * q.y() - double(q.x()) * p.y();
  }
  return 0.5 * std::abs(a);
}

// Even-odd ray casting; points exactly on an edge are decided consistently by the half-open test.
bool polygon_contains(const std::vector<Vec2>& v, double x, double y) {
  bool inside = false;
  for (std::size_t i = 0, n = v.size(), j = n - 1; i < n; j = i++) {
    const double xi = v[i].x(), yi = v[i].y(), xj = v[j].x(), yj = v[j].y();
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

}  // namespace

template <int D>
Box<D> bounds(const Shape<D>& s) {
  if (auto b = std::get_if<Box<D>>(&s)) return *b;
  if (auto r = std::get_if<Round<D>>(&s)) {
    Box<D> b{r->centre, r->centre};
    for (int c = 0; c < D; ++c) {
      const bool along = D == 3 && c == r->axis;
      b.min[c] = along ? r->centre[c] : r->centre[c] - r->radius;
      b.max[c] = along ? r->centre[c] + r->length : r->centre[c] + r->radius;
    }
    return b;
  }
  const auto& p = std::get<Polygon<D>>(s);
  Box<D> b;
  b.min.setConstant(1e300);
  b.max.setConstant(-1e300);
  for (const auto& v : p.vertices)
    for (int c = 0; c < 2; ++c) {
      b.min[c] = std::min(b.min[c], v[c]);
      b.max[c] = std::max(b.max[c], v[c]);
    }
  if constexpr (D == 3) {
    b.min[2] = p.z0;
    b.max[2] = p.z1;
  }
  return b;
}

template <int D>
bool contains(const Shape<D>& s, const Vec<D>& p) {
  if (auto b = std::get_if<Box<D>>(&s)) {
    for (int c = 0; c < D; ++c)
      if (p[c] < b->min[c] || p[c] > b->max[c]) return false;
    return true;
  }
  if (auto r = std::get_if<Round<D>>(&s)) {
    double r2 = 0;
    for (int c = 0; c < D; ++c) {
      const double t = double(p[c]) - r->centre[c];
      if (D == 3 && c == r->axis) {
        if (t < 0 || t > r->length) return false;
      } else {
        r2 += t * t;
      }
    }
    return r2 <= double(r->radius) * r->radius && r2 >= double(r->inner_radius) * r->inner_radius;
  }
  const auto& poly = std::get<Polygon<D>>(s);
  if constexpr (D == 3)
    if (p[2] < poly.z0 || p[2] > poly.z1) return false;
  return polygon_contains(poly.vertices, p[0], p[1]);
}

template <int D>
double volume(const Shape<D>& s) {
  if (auto b = std::get_if<Box<D>>(&s)) {
    double v = 1;
    for (int c = 0; c < D; ++c) v *= double(b->max[c]) - b->min[c];
    return v;
  }
  if (auto r = std::get_if<Round<D>>(&s)) {
    const double a = pi * (double(r->radius) * r->radius - double(r->inner_radius) * r->inner_radius);
    return D == 2 ? a : a * r->length;
  }
  const auto& p = std::get<Polygon<D>>(s);
  const double a = polygon_area(p.vertices);
  return D == 2 ? a : a * (double(p.z1) - p.z0);
}

template <int D>
Vec<D> lattice_anchor(const Shape<D>& s) {
  if (auto b = std::get_if<Box<D>>(&s)) return b->min;
  if (auto r = std::get_if<Round<D>>(&s)) return r->centre;
  const auto& p = std::get<Polygon<D>>(s);
  Vec<D> a = Vec<D>::Zero();
  a[0] = p.vertices.empty() ? 0 : p.vertices[0].x();
  a[1] = p.vertices.empty() ? 0 : p.vertices[0].y();
  if constexpr (D == 3) a[2] = p.z0;
  return a;
}

template <int D>
void validate(const Shape<D>& s, const std::string& what) {
  auto bad = [&](const std::string& why) { throw std::invalid_argument(what + ": " + why); };
  if (auto b = std::get_if<Box<D>>(&s)) {
    for (int c = 0; c < D; ++c)
      if (!(b->max[c] > b->min[c])) bad("box max must exceed min in every direction");
  } else if (auto r = std::get_if<Round<D>>(&s)) {
    if (!(r->radius > 0)) bad("radius must be > 0");
    if (!(r->inner_radius >= 0 && r->inner_radius < r->radius))
      bad("inner radius must satisfy 0 <= inner_radius < radius");
    if (D == 3 && !(r->length > 0)) bad("length must be > 0");
    if (D == 3 && (r->axis < 0 || r->axis > 2)) bad("axis must be x, y or z");
  } else {
    const auto& p = std::get<Polygon<D>>(s);
    if (p.vertices.size() < 3) bad("a polygon needs at least 3 vertices");
    if (!(polygon_area(p.vertices) > 0)) bad("polygon has zero area");
    if (D == 3 && !(p.z1 > p.z0)) bad("extrusion needs z1 > z0");
  }
}

template Box<2> bounds(const Shape<2>&);
template Box<3> bounds(const Shape<3>&);
template bool contains(const Shape<2>&, const Vec<2>&);
template bool contains(const Shape<3>&, const Vec<3>&);
template double volume(const Shape<2>&);
template double volume(const Shape<3>&);
template Vec<2> lattice_anchor(const Shape<2>&);
template Vec<3> lattice_anchor(const Shape<3>&);
template void validate(const Shape<2>&, const std::string&);
template void validate(const Shape<3>&, const std::string&);

}  // namespace geosph::shapes
