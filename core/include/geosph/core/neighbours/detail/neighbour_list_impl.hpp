#pragma once
// Definitions behind neighbour_list.hpp. Include only in driver files (*.cpp for host spaces,
// *.cu for Cuda) that instantiate them.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/atomic.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"

namespace geosph::nbr {

namespace detail {

/// Grow-only reallocation: keeps the array when it is large enough.
template <class T>
void ensure(exec::Array<T>& a, exec::MemorySpace space, Index n, const char* label) {
  if (a.size() < n || a.space() != space) a = exec::Array<T>(space, n, label);
}

template <int D>
GEOSPH_HD Eigen::Matrix<Index, D, 1> cell_of(const CellGrid<D>& g, const Vec<D>& x) {
  Eigen::Matrix<Index, D, 1> c;
  for (int k = 0; k < D; ++k) {
    Index ck = Index(floor((x[k] - g.origin[k]) / g.cell));
    c[k] = ck < 0 ? 0 : (ck >= g.dims[k] ? g.dims[k] - 1 : ck);
  }
  return c;
}

template <int D>
GEOSPH_HD std::uint64_t key_of(const CellGrid<D>& g, const Eigen::Matrix<Index, D, 1>& c) {
  std::uint64_t key = std::uint64_t(c[D - 1]);
  for (int k = D - 2; k >= 0; --k) key = key * std::uint64_t(g.dims[k]) + std::uint64_t(c[k]);
  return key;
}

/// Calls f(j, x_j) for every particle j in the 3^D cells around x (including i itself).
template <int D, class F>
GEOSPH_HD void for_each_candidate(const CellGrid<D>& g, const Index* start, const Index* end,
                                  const Index* order, const Vec<D>* sorted_x, const Vec<D>& x, F&& f) {
  const auto c = cell_of(g, x);
  Eigen::Matrix<Index, D, 1> lo, hi;
  for (int k = 0; k < D; ++k) {
    lo[k] = c[k] > 0 ? c[k] - 1 : 0;
    hi[k] = c[k] + 1 < g.dims[k] ? c[k] + 1 : g.dims[k] - 1;
  }
  Eigen::Matrix<Index, D, 1> q;
  if constexpr (D == 2) {
    for (q[1] = lo[1]; q[1] <= hi[1]; ++q[1])
      for (q[0] = lo[0]; q[0] <= hi[0]; ++q[0]) {
        const auto key = key_of(g, q);
        for (Index s = start[key], e = end[key]; s < e; ++s) f(order[s], sorted_x[s]);
      }
  } else {
    for (q[2] = lo[2]; q[2] <= hi[2]; ++q[2])
      for (q[1] = lo[1]; q[1] <= hi[1]; ++q[1])
        for (q[0] = lo[0]; q[0] <= hi[0]; ++q[0]) {
          const auto key = key_of(g, q);
          for (Index s = start[key], e = end[key]; s < e; ++s) f(order[s], sorted_x[s]);
        }
  }
}

/// Calls f(j) for every j != i within sqrt(r2) of xi (particle i's position in the cells) that
/// passes pred(i, j), in the cells' order: one row of a neighbour list.
template <int D, class Pred, class F>
GEOSPH_HD void for_each_in_row(const CellGrid<D>& g, const Index* start, const Index* end, const Index* order,
                               const Vec<D>* xs, Index i, const Vec<D>& xi, Real r2, const Pred& pred, F&& f) {
  for_each_candidate(g, start, end, order, xs, xi, [&](Index j, const Vec<D>& xj) {
    if (j != i && (xj - xi).squaredNorm() < r2 && pred(i, j)) f(j);
  });
}

}  // namespace detail

template <int D, class Space>
void build_cell_list(Space space, exec::View<const Vec<D>> x, Real radius, CellList<D>& cells) {
  const Index n = x.size();
  const auto mem = Space::memory;
  if (!(radius > 0)) throw std::invalid_argument("cell list: search radius must be > 0");
  CellGrid<D> g;
  g.cell = radius;
  if (n > 0) {
    // Bounding box, one component at a time through the backend's max-reduction.
    detail::ensure(cells.scratch, mem, n, "cell-list bounds");
    auto t = exec::View<Real>{cells.scratch.data(), n};
    double extent[D];
    for (int k = 0; k < D; ++k) {
      exec::for_each(space, n, [=] GEOSPH_HD(Index i) { t[i] = x[i][k]; });
      // max() drops NaN, a sum does not: this is the check that no position is NaN or inf.
      if (!std::isfinite(exec::reduce_sum(space, exec::View<const Real>(t))))
        throw std::runtime_error("cell list: non-finite particle position");
      const Real hi = exec::reduce_max(space, exec::View<const Real>(t));
      exec::for_each(space, n, [=] GEOSPH_HD(Index i) { t[i] = -x[i][k]; });
      const Real lo = -exec::reduce_max(space, exec::View<const Real>(t));
      g.origin[k] = lo;
      extent[k] = double(hi) - double(lo);
      // Finite positions near +-1e308 (a damaged checkpoint, a blow-up) overflow the extent: no
      // grid can hold them, and the cell counts below would be undefined (fuzzing, issue 26).
      if (!std::isfinite(extent[k]))
        throw std::runtime_error("cell list: the particle positions span more than a double can hold");
    }
    // Particles spread far apart (fragments thrown off a sample, a run blowing up) would make a
    // dense grid huge: enlarge the cells instead, so that there are at most ~4n + 65536 cells and
    // at most 2^20 per axis. Cells only grow, so the 3^D stencil still covers the radius.
    const double limit = 4.0 * n + 65536.0;
    double cell = radius, count = 1;
    for (int k = 0; k < D; ++k) {
      cell = std::max(cell, extent[k] / double(1 << 20));
    }
    for (int k = 0; k < D; ++k) count *= std::floor(extent[k] / cell) + 1;
    if (count > limit) cell *= std::pow(count / limit, 1.0 / D) * 1.0001;
    g.cell = Real(cell);
    for (int k = 0; k < D; ++k) g.dims[k] = Index(std::floor(extent[k] / cell)) + 1;
  }
  cells.grid = g;
  const auto ncell = Index(g.cells());
  detail::ensure(cells.keys, mem, n, "cell keys");
  detail::ensure(cells.order, mem, n, "cell order");
  detail::ensure(cells.cell_start, mem, ncell, "cell start");
  detail::ensure(cells.cell_end, mem, ncell, "cell end");
  detail::ensure(cells.sorted_x, mem, n, "cell-sorted positions");
  auto keys = cells.keys.view();
  auto order = cells.order.view();
  auto start = cells.cell_start.view();
  auto end = cells.cell_end.view();
  auto xs = cells.sorted_x.view();
  exec::for_each(space, ncell, [=] GEOSPH_HD(Index c) { start[c] = end[c] = 0; });
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) {
    keys[i] = detail::key_of(g, detail::cell_of(g, x[i]));
    order[i] = i;
  });
  exec::sort_by_key(space, exec::View<std::uint64_t>{keys.data(), n}, exec::View<Index>{order.data(), n});
  exec::for_each(space, n, [=] GEOSPH_HD(Index s) {
    const auto k = keys[s];
    if (s == 0 || keys[s - 1] != k) start[k] = s;
    if (s == n - 1 || keys[s + 1] != k) end[k] = s + 1;
    xs[s] = x[order[s]];
  });
}

template <int D, class Space, class Pred>
void build_neighbour_list(Space space, exec::View<const Vec<D>> x, Real radius, const Pred& pred,
                          const CellList<D>& cells, NeighbourList& out) {
  const Index n = x.size();
  const auto mem = Space::memory;
  if (cells.grid.cell < radius * Real(0.999999))
    throw std::logic_error("neighbour list: cell list built for a smaller radius");
  const CellGrid<D> g = cells.grid;
  const Index* start = cells.cell_start.data();
  const Index* end = cells.cell_end.data();
  const Index* order = cells.order.data();
  const Vec<D>* xs = cells.sorted_x.data();
  const Real r2 = radius * radius;

  detail::ensure(out.offsets, mem, n + 1, "neighbour offsets");
  out.n = n;
  auto offsets = out.offsets.view();
  // Both passes walk particles in cell order (slot s holds particle order[s]), so neighbouring
  // threads read the same cells.
  exec::for_each(space, n + 1, [=] GEOSPH_HD(Index s) {
    if (s == n) {
      offsets[n] = 0;
      return;
    }
    const Index i = order[s];
    const Vec<D> xi = xs[s];
    Index count = 0;
    detail::for_each_in_row(g, start, end, order, xs, i, xi, r2, pred, [&](Index) { ++count; });
    offsets[i] = count;
  });
  const std::int64_t total =
      exec::exclusive_scan(space, exec::View<const Index>{offsets.data(), n + 1}, offsets);
  if (total > std::int64_t(std::numeric_limits<Index>::max()))
    throw std::runtime_error("neighbour list: " + std::to_string(total) +
                             " entries exceed the 32-bit index range");
  out.entries = total;
  // 10% headroom so that small fluctuations of the count do not reallocate every rebuild.
  if (out.indices.size() < total || out.indices.space() != mem)
    out.indices = exec::Array<Index>(mem, Index(total + total / 10 + 16), "neighbour indices");
  auto idx = out.indices.view();
  exec::for_each(space, n, [=] GEOSPH_HD(Index s) {
    const Index i = order[s];
    const Vec<D> xi = xs[s];
    Index k = offsets[i];
    detail::for_each_in_row(g, start, end, order, xs, i, xi, r2, pred, [&](Index j) { idx[k++] = j; });
  });
}

template <int D>
template <class Space, class Pred>
bool VerletList<D>::update(Space space, exec::View<const Vec<D>> x, const Pred& pred, bool force) {
  const Index n = x.size();
  const auto mem = Space::memory;
  bool rebuild = force || builds_ == 0 || x_at_build_.size() != n || x_at_build_.space() != mem;
  if (!rebuild && n > 0) {
    detail::ensure(work_, mem, n, "verlet displacement");
    auto w = work_.view();
    auto x0 = x_at_build_.view();
    exec::for_each(space, n, [=] GEOSPH_HD(Index i) { w[i] = (x[i] - x0[i]).squaredNorm(); });
    const Real max_d2 = exec::reduce_max(space, exec::View<const Real>{w.data(), n});
    rebuild = !(max_d2 <= Real(0.25) * skin_ * skin_);  // NaN positions force a rebuild (and its error)
  }
  if (!rebuild) return false;
  build_cell_list(space, x, radius_ + skin_, cells_);
  build_neighbour_list(space, x, radius_ + skin_, pred, cells_, list_);
  if (x_at_build_.size() != n || x_at_build_.space() != mem)
    x_at_build_ = exec::Array<Vec<D>>(mem, n, "verlet positions");
  auto x0 = x_at_build_.view();
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) { x0[i] = x[i]; });
  ++builds_;
  return true;
}

template <int D>
template <class Space, class Pred>
void VerletList<D>::refilter(Space space, const Pred& pred, exec::View<const Index> changed) {
  const Index n = list_.n;
  const auto mem = Space::memory;
  if (builds_ == 0 || changed.size() != n || x_at_build_.size() != n || x_at_build_.space() != mem)
    throw std::logic_error("Verlet list: refilter before a build of the same particles");
  if (n == 0) return;
  const CellGrid<D> g = cells_.grid;
  const Index* start = cells_.cell_start.data();
  const Index* end = cells_.cell_end.data();
  const Index* order = cells_.order.data();
  const Vec<D>* xs = cells_.sorted_x.data();
  const Real reach = radius_ + skin_, r2 = reach * reach;
  // The rows to walk again: a changed particle's and those of the particles within reach of it
  // at the build (the rows in which it can appear). Every other row's pairs see the predicate
  // unchanged and are copied. (Threads may mark one entry together; they all write 1.)
  detail::ensure(dirty_, mem, n, "verlet rows to walk");
  auto dirty = exec::View<Index>{dirty_.data(), n};
  auto x0 = x_at_build_.view();
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) { dirty[i] = 0; });
  exec::for_each(space, n, [=] GEOSPH_HD(Index p) {
    if (changed[p] == 0) return;
    exec::relaxed_store(dirty[p], 1);
    detail::for_each_in_row(g, start, end, order, xs, p, x0[p], r2, AllPairs{},
                            [&](Index j) { exec::relaxed_store(dirty[j], 1); });
  });
  detail::ensure(spare_.offsets, mem, n + 1, "neighbour offsets");
  spare_.n = n;
  auto old_off = list_.offsets_view();
  auto old_idx = list_.indices_view();
  auto off = spare_.offsets.view();
  // In the particles' order (a row's entries do not depend on the order the rows are made in;
  // the copied rows, most of them, are then read and written in sequence), from the positions
  // at the build: x0[i] is the build's sorted_x of i's slot, the same number.
  exec::for_each(space, n + 1, [=] GEOSPH_HD(Index i) {
    if (i == n) {
      off[n] = 0;
      return;
    }
    Index count = 0;
    if (dirty[i])
      detail::for_each_in_row(g, start, end, order, xs, i, x0[i], r2, pred, [&](Index) { ++count; });
    else
      count = old_off[i + 1] - old_off[i];
    off[i] = count;
  });
  const std::int64_t total = exec::exclusive_scan(space, exec::View<const Index>{off.data(), n + 1}, off);
  if (total > std::int64_t(std::numeric_limits<Index>::max()))
    throw std::runtime_error("neighbour list: " + std::to_string(total) + " entries exceed the 32-bit index range");
  spare_.entries = total;
  if (spare_.indices.size() < total || spare_.indices.space() != mem)
    spare_.indices = exec::Array<Index>(mem, Index(total + total / 10 + 16), "neighbour indices");
  auto idx = spare_.indices.view();
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) {
    Index k = off[i];
    if (dirty[i]) {
      detail::for_each_in_row(g, start, end, order, xs, i, x0[i], r2, pred, [&](Index j) { idx[k++] = j; });
    } else {
      for (Index e = old_off[i], stop = old_off[i + 1]; e < stop; ++e) idx[k++] = old_idx[e];
    }
  });
  std::swap(list_, spare_);
  ++refilters_;
}

}  // namespace geosph::nbr

/// Explicit instantiations of the neighbour builders for one space (used by the driver files).
#define GEOSPH_INSTANTIATE_NEIGHBOURS(SPACE, D)                                                  \
  template void geosph::nbr::build_cell_list<D, SPACE>(SPACE, geosph::exec::View<const geosph::Vec<D>>, \
                                                       geosph::Real, geosph::nbr::CellList<D>&);  \
  template void geosph::nbr::build_neighbour_list<D, SPACE, geosph::nbr::AllPairs>(             \
      SPACE, geosph::exec::View<const geosph::Vec<D>>, geosph::Real, const geosph::nbr::AllPairs&, \
      const geosph::nbr::CellList<D>&, geosph::nbr::NeighbourList&);                            \
  template void geosph::nbr::build_neighbour_list<D, SPACE, geosph::nbr::SameBody>(             \
      SPACE, geosph::exec::View<const geosph::Vec<D>>, geosph::Real, const geosph::nbr::SameBody&, \
      const geosph::nbr::CellList<D>&, geosph::nbr::NeighbourList&);                            \
  template bool geosph::nbr::VerletList<D>::update<SPACE, geosph::nbr::AllPairs>(               \
      SPACE, geosph::exec::View<const geosph::Vec<D>>, const geosph::nbr::AllPairs&, bool);       \
  template bool geosph::nbr::VerletList<D>::update<SPACE, geosph::nbr::SameBody>(               \
      SPACE, geosph::exec::View<const geosph::Vec<D>>, const geosph::nbr::SameBody&, bool);           \
  template void geosph::nbr::VerletList<D>::refilter<SPACE, geosph::nbr::SameBody>(             \
      SPACE, const geosph::nbr::SameBody&, geosph::exec::View<const geosph::Index>);
