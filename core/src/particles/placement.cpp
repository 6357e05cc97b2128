#include "geosph/core/particles/placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace geosph {

namespace {

template <int D>
struct Box {
  std::array<double, D> lo, hi;
  Box() {
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
  }
  bool empty() const { return lo[0] > hi[0]; }
  double size() const {
    double s = 0;
    for (int k = 0; k < D; ++k) s = std::max(s, hi[k] - lo[k]);
    return s;
  }
  // Euclidean distance between two boxes (0 where they touch or overlap).
  double gap(const Box& o) const {
    double g2 = 0;
    for (int k = 0; k < D; ++k) {
      const double g = std::max({0.0, o.lo[k] - hi[k], lo[k] - o.hi[k]});
      g2 += g * g;
    }
    return std::sqrt(g2);
  }
};

/// Each body's particle box (empty for a body without particles).
template <int D>
std::vector<Box<D>> body_boxes(exec::View<const Vec<D>> x, exec::View<const Index> body, Index n, std::size_t bodies) {
  std::vector<Box<D>> boxes(bodies);
  for (Index i = 0; i < n; ++i) {
    const Index b = body[i];
    if (b < 0 || std::size_t(b) >= boxes.size()) continue;
    for (int k = 0; k < D; ++k) {
      boxes[std::size_t(b)].lo[k] = std::min(boxes[std::size_t(b)].lo[k], double(x[i][k]));
      boxes[std::size_t(b)].hi[k] = std::max(boxes[std::size_t(b)].hi[k], double(x[i][k]));
    }
  }
  return boxes;
}

std::string at(const double* p, int d) {
  return d == 2 ? fmt::format("({:.4g}, {:.4g})", p[0], p[1]) : fmt::format("({:.4g}, {:.4g}, {:.4g})", p[0], p[1], p[2]);
}

}  // namespace

template <int D>
void check_body_placement(const ParticleSet<D>& ps, const std::vector<std::string>& names, Real spacing,
                          double distant_factor) {
  const Index n = ps.size();
  if (n == 0 || names.size() < 2) return;
  const auto x = ps.template get<Vec<D>>("x");
  const auto body = ps.template get<Index>("body");
  auto name = [&](Index b) { return b >= 0 && std::size_t(b) < names.size() ? names[std::size_t(b)] : std::to_string(b); };

  // Overlap: particles of two bodies closer than d/2 (0.499 d: shapes that merely touch can put
  // particles exactly d/2 apart, which rounding must not turn into a refusal). Only a particle
  // within d/2 of another body's box can have such a partner (the partner lies in that box), so
  // the check runs over those candidates alone: in most scenes the bodies' boxes lie apart or meet
  // along a face, and the whole set was 0.5 s of a 512,000-particle set-up on one core
  // (blocks-contact-3d at d = 12.5 mm, twenty-third session). Cells of d/2 over the candidates,
  // sorted by their integer coordinates; each candidate looks at the 3^D cells around its own. One
  // lattice puts at most one particle of a body in a cell, so this is O(m log m) in the candidates.
  const double h = 0.5 * double(spacing), h2 = (0.998 * h) * (0.998 * h);
  const std::vector<Box<D>> boxes = body_boxes<D>(x, body, n, names.size());
  std::vector<Index> candidates;
  for (Index i = 0; i < n; ++i) {
    const Index b = body[i];
    bool near = b < 0 || std::size_t(b) >= boxes.size();  // (a body without a name: always checked)
    for (std::size_t o = 0; !near && o < boxes.size(); ++o) {
      if (Index(o) == b || boxes[o].empty()) continue;
      bool inside = true;
      for (int k = 0; inside && k < D; ++k)
        inside = double(x[i][k]) >= boxes[o].lo[k] - h && double(x[i][k]) <= boxes[o].hi[k] + h;
      near = inside;
    }
    if (near) candidates.push_back(i);
  }
  std::array<double, D> lo;
  lo.fill(std::numeric_limits<double>::infinity());
  for (const Index i : candidates)
    for (int k = 0; k < D; ++k) lo[k] = std::min(lo[k], double(x[i][k]));
  using Cell = std::array<std::int64_t, D>;
  auto cell_of = [&](Index i) {
    Cell c;
    for (int k = 0; k < D; ++k) c[k] = std::int64_t(std::floor((double(x[i][k]) - lo[k]) / h));
    return c;
  };
  std::vector<std::pair<Cell, Index>> cells(candidates.size());
  for (std::size_t m = 0; m < candidates.size(); ++m) cells[m] = {cell_of(candidates[m]), candidates[m]};
  std::sort(cells.begin(), cells.end());
  for (const Index i : candidates) {
    const Cell c = cell_of(i);
    const int span = D == 2 ? 9 : 27;
    for (int s = 0; s < span; ++s) {
      Cell nc = c;
      int r = s;
      for (int k = 0; k < D; ++k, r /= 3) nc[k] += r % 3 - 1;
      auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(nc, Index(-1)));
      for (; it != cells.end() && it->first == nc; ++it) {
        const Index j = it->second;
        if (j <= i || body[j] == body[i]) continue;
        double r2 = 0;
        for (int k = 0; k < D; ++k) r2 += (double(x[i][k]) - double(x[j][k])) * (double(x[i][k]) - double(x[j][k]));
        if (r2 < h2) {
          double p[3] = {double(x[i][0]), double(x[i][1]), D > 2 ? double(x[i][D - 1]) : 0.0};
          throw std::invalid_argument(fmt::format(
              "bodies '{}' and '{}' overlap at the start: particles {:.3g} m apart near {}, less than half the "
              "spacing ({:g} m); move one of them, or make one body with [[material_regions]]",
              name(body[i]), name(body[j]), std::sqrt(r2), at(p, D), double(spacing)));
        }
      }
    }
  }

  // Distance: each body's box against the nearest other body's.
  if (distant_factor <= 0) return;
  for (std::size_t a = 0; a < boxes.size(); ++a) {
    if (boxes[a].empty()) continue;
    double nearest = std::numeric_limits<double>::infinity(), allowed = 0;
    std::size_t which = a;
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      if (b == a || boxes[b].empty()) continue;
      const double g = boxes[a].gap(boxes[b]);
      if (g < nearest) {
        nearest = g;
        which = b;
        allowed = distant_factor * std::max({boxes[a].size(), boxes[b].size(), double(spacing)});
      }
    }
    if (which != a && nearest > allowed)
      throw std::invalid_argument(fmt::format(
          "body '{}' starts {:.4g} m from the nearest other body ('{}'), more than {:g} times the larger of the two "
          "({:.4g} m): a coordinate in the wrong unit? (set case.allow_distant_bodies = true if it is meant)",
          names[a], nearest, names[which], distant_factor, allowed / distant_factor));
  }
}

// Inside `s` by at least `margin` along every axis: a lattice whose body's size is a half-integer
// multiple of d puts its outer row exactly on its shape's boundary, which a touching neighbour's
// `contains` (boundary included) would count as inside; d/4 of depth tells touching from
// overlapping by half a spacing.
template <int D>
bool inside_by(const shapes::Shape<D>& s, const Vec<D>& p, Real margin) {
  if (!shapes::contains(s, p)) return false;
  for (int k = 0; k < D; ++k)
    for (const Real sign : {Real(-1), Real(1)}) {
      Vec<D> q = p;
      q[k] += sign * margin;
      if (!shapes::contains(s, q)) return false;
    }
  return true;
}

template <int D>
void check_shape_overlap(const ParticleSet<D>& ps, const std::vector<BodySpec<D>>& bodies, Real spacing) {
  const Index n = ps.size();
  if (n == 0 || bodies.size() < 2) return;
  const auto x = ps.template get<Vec<D>>("x");
  const auto body = ps.template get<Index>("body");
  // Each body's particle box, a prefilter: a particle outside another body's box widened by the
  // largest gap its lattice can leave to its shape's boundary is outside that shape.
  std::vector<Box<D>> boxes = body_boxes<D>(x, body, n, bodies.size());
  for (auto& box : boxes) {
    // (a lattice leaves less than a spacing between its outer particles and its shape's boundary)
    const double grow = box.empty() ? 0 : 2 * double(spacing);
    for (int k = 0; k < D; ++k) box.lo[k] -= grow, box.hi[k] += grow;
  }
  for (Index i = 0; i < n; ++i) {
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (Index(b) == body[i] || boxes[b].empty()) continue;
      bool near = true;
      for (int k = 0; k < D && near; ++k) near = double(x[i][k]) >= boxes[b].lo[k] && double(x[i][k]) <= boxes[b].hi[k];
      if (!near || !inside_by(bodies[b].shape, x[i], Real(0.25) * spacing)) continue;
      const Index a = body[i];
      double p[3] = {double(x[i][0]), double(x[i][1]), D > 2 ? double(x[i][D - 1]) : 0.0};
      const std::string na = a >= 0 && std::size_t(a) < bodies.size() ? bodies[std::size_t(a)].name : std::to_string(a);
      throw std::invalid_argument(fmt::format(
          "bodies '{}' and '{}' overlap at the start: a particle of '{}' at {} lies inside the shape of '{}'; move one "
          "of them, or make one body with [[material_regions]]",
          na, bodies[b].name, na, at(p, D), bodies[b].name));
    }
  }
}

template void check_shape_overlap(const ParticleSet<2>&, const std::vector<BodySpec<2>>&, Real);
template void check_shape_overlap(const ParticleSet<3>&, const std::vector<BodySpec<3>>&, Real);
template void check_body_placement(const ParticleSet<2>&, const std::vector<std::string>&, Real, double);
template void check_body_placement(const ParticleSet<3>&, const std::vector<std::string>&, Real, double);

}  // namespace geosph
