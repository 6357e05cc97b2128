#pragma once
// Neighbour-list checks templated on the space: host spaces in neighbours_test.cpp, Cuda in
// tests/gpu/neighbours_gpu_test.cpp. Every check compares with a brute-force O(n^2) search.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/core/particles/reorder.hpp"

namespace geosph_test {
using namespace geosph;

template <int D>
std::vector<Vec<D>> random_points(int n, double side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, side);
  std::vector<Vec<D>> p(n);
  for (auto& x : p)
    for (int k = 0; k < D; ++k) x[k] = Real(u(rng));
  // A tight cluster too: many particles in one cell.
  for (int i = 0; i < n / 10; ++i)
    for (int k = 0; k < D; ++k) p[i][k] = Real(side * 0.5 + 1e-3 * u(rng));
  return p;
}

template <int D>
std::vector<Vec<D>> jittered_lattice(int per_side, double d, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * d, jitter * d);
  std::vector<Vec<D>> p;
  const int nz = D == 3 ? per_side : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < per_side; ++j)
      for (int i = 0; i < per_side; ++i) {
        Vec<D> x;
        x[0] = Real((i + 0.5) * d + u(rng));
        x[1] = Real((j + 0.5) * d + u(rng));
        if constexpr (D == 3) x[2] = Real((k + 0.5) * d + u(rng));
        p.push_back(x);
      }
  return p;
}

template <class T>
exec::Array<T> upload(exec::MemorySpace mem, const std::vector<T>& v) {
  exec::Array<T> h(exec::MemorySpace::host, Index(v.size()));
  std::copy(v.begin(), v.end(), h.data());
  exec::Array<T> d(mem, Index(v.size()));
  exec::deep_copy(d, h);
  return d;
}

/// CSR rows on the host as sorted vectors (order inside a row is the backend's business).
inline std::vector<std::vector<Index>> rows_of(const nbr::NeighbourList& l, bool sort_rows = true) {
  exec::Array<Index> off(exec::MemorySpace::host, l.n + 1), idx(exec::MemorySpace::host, Index(l.entries));
  exec::copy_bytes(exec::MemorySpace::host, off.data(), l.offsets.space(), l.offsets.data(),
                   sizeof(Index) * (l.n + 1));
  exec::copy_bytes(exec::MemorySpace::host, idx.data(), l.indices.space(), l.indices.data(),
                   sizeof(Index) * l.entries);
  std::vector<std::vector<Index>> rows(l.n);
  for (Index i = 0; i < l.n; ++i) {
    rows[i].assign(idx.data() + off.host(i), idx.data() + off.host(i + 1));
    if (sort_rows) std::sort(rows[i].begin(), rows[i].end());
  }
  return rows;
}

template <int D, class Pred>
std::vector<std::vector<Index>> brute_force(const std::vector<Vec<D>>& x, double radius, Pred pred) {
  std::vector<std::vector<Index>> rows(x.size());
  for (Index i = 0; i < Index(x.size()); ++i)
    for (Index j = 0; j < Index(x.size()); ++j)
      if (i != j && (x[i] - x[j]).squaredNorm() < Real(radius * radius) && pred(i, j)) rows[i].push_back(j);
  return rows;
}

template <class Space, int D>
nbr::NeighbourList list_for(const std::vector<Vec<D>>& pts, double radius) {
  auto x = upload(Space::memory, pts);
  nbr::CellList<D> cells;
  nbr::build_cell_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(radius), cells);
  nbr::NeighbourList l;
  nbr::build_neighbour_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(radius), nbr::AllPairs{}, cells, l);
  return l;
}

template <class Space, int D>
void check_matches_brute_force(const std::vector<Vec<D>>& pts, double radius) {
  const auto l = list_for<Space, D>(pts, radius);
  const auto ref = brute_force<D>(pts, radius, [](Index, Index) { return true; });
  EXPECT_EQ(rows_of(l), ref);
  std::int64_t total = 0;
  for (const auto& r : ref) total += Index(r.size());
  EXPECT_EQ(l.entries, total);
}

template <class Space, int D>
void check_same_body_predicate(unsigned seed) {
  const auto pts = random_points<D>(600, 1.0, seed);
  std::vector<Index> body(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) body[i] = Index(i % 3);
  auto x = upload(Space::memory, pts);
  auto b = upload(Space::memory, body);
  nbr::CellList<D> cells;
  nbr::build_cell_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(0.15), cells);
  nbr::NeighbourList l;
  nbr::build_neighbour_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(0.15),
                               nbr::SameBody{b.view()}, cells, l);
  EXPECT_EQ(rows_of(l), brute_force<D>(pts, 0.15, [&](Index i, Index j) { return body[i] == body[j]; }));
}

template <class Space, int D>
void check_verlet_skin() {
  const double d = 0.1, radius = 1.99 * d, skin = 0.3 * d;
  auto pts = jittered_lattice<D>(D == 3 ? 10 : 30, d, 0.2, 11);
  const auto at_build = pts;
  auto x = upload(Space::memory, pts);
  nbr::VerletList<D> ul{Real(radius), Real(skin)};
  EXPECT_TRUE(ul.update(Space{}, exec::View<const Vec<D>>(x.view()), nbr::AllPairs{}));
  // Move every particle by less than skin/2: no rebuild, and the list still holds every pair
  // within the radius (it holds pairs within radius + skin of the old positions).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : pts) {
    Vec<D> dir;
    for (int k = 0; k < D; ++k) dir[k] = Real(u(rng));
    p += Real(0.49 * skin) * dir.normalized();
  }
  x = upload(Space::memory, pts);
  EXPECT_FALSE(ul.update(Space{}, exec::View<const Vec<D>>(x.view()), nbr::AllPairs{}));
  const auto rows = rows_of(ul.list());
  const auto ref = brute_force<D>(pts, radius, [](Index, Index) { return true; });
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (Index j : ref[i])
      ASSERT_TRUE(std::binary_search(rows[i].begin(), rows[i].end(), j)) << i << " misses " << j;
  // One particle ends up just over skin/2 from where it was at the build: rebuild.
  pts[3] = at_build[3];
  pts[3][0] += Real(0.51 * skin);
  x = upload(Space::memory, pts);
  EXPECT_TRUE(ul.update(Space{}, exec::View<const Vec<D>>(x.view()), nbr::AllPairs{}));
  EXPECT_EQ(ul.builds(), 2);
}

/// VerletList::refilter: the predicate changed for a few flagged particles (their body changed,
/// SameBody) after the particles moved within the skin. The refiltered list must equal a full
/// list with the new predicate over the last build's cells (row order included: the contact passes
/// sum in it), and hold every pair within radius + skin of the positions at the build; a second
/// refilter after more changes likewise. Checked to fail when the rows near a flagged particle are
/// copied instead of walked (the flagged one's neighbours keep their stale rows).
template <class Space, int D>
void check_verlet_refilter() {
  const double d = 0.1, radius = 1.99 * d, skin = 0.3 * d;
  const auto pts = jittered_lattice<D>(D == 3 ? 10 : 30, d, 0.2, 13);
  const Index n = Index(pts.size());
  std::vector<Index> body(pts.size());
  for (Index i = 0; i < n; ++i) body[i] = pts[i][0] < Real(0.5) ? 0 : 1;  // two bodies
  auto x = upload(Space::memory, pts);
  auto b = upload(Space::memory, body);
  nbr::VerletList<D> ul{Real(radius), Real(skin)};
  ASSERT_TRUE(ul.update(Space{}, exec::View<const Vec<D>>(x.view()), nbr::SameBody{b.view()}));
  // Move within the skin (no rebuild), then change the body of a few particles.
  auto moved = pts;
  for (std::size_t i = 0; i < moved.size(); ++i) moved[i][1] += Real(0.2 * skin * std::sin(double(i)));
  x = upload(Space::memory, moved);
  ASSERT_FALSE(ul.update(Space{}, exec::View<const Vec<D>>(x.view()), nbr::SameBody{b.view()}));
  std::vector<Index> changed(pts.size(), 0);
  auto flip = [&](Index i) {
    body[i] = 1 - body[i];
    changed[i] = 1;
  };
  for (Index i = 7; i < n; i += 97) flip(i);
  auto check = [&](const char* when) {
    SCOPED_TRACE(when);
    b = upload(Space::memory, body);
    auto c = upload(Space::memory, changed);
    ul.refilter(Space{}, nbr::SameBody{b.view()}, exec::View<const Index>(c.view()));
    nbr::NeighbourList full;
    nbr::build_neighbour_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(radius + skin), nbr::SameBody{b.view()},
                                 ul.cells(), full);
    EXPECT_EQ(rows_of(ul.list(), false), rows_of(full, false));
    EXPECT_EQ(ul.list().entries, full.entries);
    EXPECT_EQ(rows_of(ul.list()), brute_force<D>(pts, radius + skin, [&](Index i, Index j) { return body[i] == body[j]; }));
    std::fill(changed.begin(), changed.end(), 0);
  };
  check("first refilter");
  for (Index i = 11; i < n; i += 53) flip(i);
  flip(0);
  flip(n - 1);
  check("second refilter");
  EXPECT_EQ(ul.builds(), 1);
  EXPECT_EQ(ul.refilters(), 2);
  // Flags for another particle count: refused.
  auto wrong = upload(Space::memory, std::vector<Index>(pts.size() + 1, 0));
  EXPECT_THROW(ul.refilter(Space{}, nbr::SameBody{b.view()}, exec::View<const Index>(wrong.view())), std::logic_error);
}

/// Reorder by cell, then check that fields follow the permutation and that the remapped list
/// equals a list built from the reordered positions.
template <class Space, int D>
void check_reorder_and_permute_list() {
  auto pts = random_points<D>(500, 1.0, 9);
  auto x = upload(Space::memory, pts);
  nbr::CellList<D> cells;
  nbr::build_cell_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(0.12), cells);
  nbr::NeighbourList before;
  nbr::build_neighbour_list<D>(Space{}, exec::View<const Vec<D>>(x.view()), Real(0.12), nbr::AllPairs{}, cells, before);

  ParticleSet<D> ps(Space::memory, Index(pts.size()));
  auto px = ps.template add<Vec<D>>(field::position);
  exec::copy_bytes(Space::memory, px.data(), Space::memory, x.data(), sizeof(Vec<D>) * pts.size());
  auto tag = ps.template add<Index>("tag");
  std::vector<Index> tags(pts.size());
  for (std::size_t i = 0; i < tags.size(); ++i) tags[i] = Index(1000 + i);
  auto tags_dev = upload(Space::memory, tags);
  exec::copy_bytes(Space::memory, tag.data(), Space::memory, tags_dev.data(), sizeof(Index) * tags.size());

  exec::View<const Index> perm{cells.order.data(), Index(pts.size())};
  reorder_particles(Space{}, ps, perm);
  exec::Array<Index> inverse(Space::memory, Index(pts.size()));
  invert_permutation(Space{}, perm, inverse.view());
  nbr::NeighbourList permuted;
  permute_list(Space{}, before, perm, exec::View<const Index>(inverse.view()), permuted);

  auto host = ps.to_host();
  std::vector<Index> order(pts.size());
  exec::copy_bytes(exec::MemorySpace::host, order.data(), Space::memory, cells.order.data(), sizeof(Index) * pts.size());
  std::vector<Vec<D>> reordered(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(host.template get<Index>("tag")[Index(i)], 1000 + order[i]);
    ASSERT_EQ(host.template get<Vec<D>>(field::position)[Index(i)], pts[order[i]]);
    reordered[i] = pts[order[i]];
  }
  EXPECT_EQ(rows_of(permuted), brute_force<D>(reordered, 0.12, [](Index, Index) { return true; }));
}

}  // namespace geosph_test
