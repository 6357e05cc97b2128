#pragma once
// nbr::label_components (core/neighbours/components.hpp) against a breadth-first search, as one
// body per space (tests/unit/core/neighbours/components_test.cpp: host spaces;
// tests/gpu/neighbours_gpu_test.cpp: the GPU). A component holding a grounded row (label -1) ends
// all -1, any other holds its least index, whatever order the threads' hooks landed in.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <queue>
#include <random>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/neighbours/components.hpp"

namespace geosph_test {

using geosph::Index;

/// An undirected graph as adjacency lists, with its grounded rows.
struct LabelGraph {
  std::vector<std::vector<Index>> adj;
  std::vector<char> grounded;
  void edge(Index a, Index b) {
    adj[std::size_t(a)].push_back(b);
    adj[std::size_t(b)].push_back(a);
  }
};

/// The reference: each component by BFS, -1 if it holds a grounded row, else its least index.
inline std::vector<Index> labels_by_bfs(const LabelGraph& g) {
  const Index n = Index(g.adj.size());
  std::vector<Index> want(std::size_t(n), -2);
  for (Index s = 0; s < n; ++s) {
    if (want[std::size_t(s)] != -2) continue;
    std::vector<Index> comp;
    std::queue<Index> q;
    q.push(s);
    want[std::size_t(s)] = -3;
    while (!q.empty()) {
      const Index i = q.front();
      q.pop();
      comp.push_back(i);
      for (Index j : g.adj[std::size_t(i)])
        if (want[std::size_t(j)] == -2) want[std::size_t(j)] = -3, q.push(j);
    }
    const bool gr = std::any_of(comp.begin(), comp.end(), [&](Index i) { return g.grounded[std::size_t(i)] != 0; });
    const Index least = *std::min_element(comp.begin(), comp.end());
    for (Index i : comp) want[std::size_t(i)] = gr ? -1 : least;
  }
  return want;
}

/// label_components on the space; the labels copied back.
template <class Space>
std::vector<Index> labels_on(const LabelGraph& g) {
  using namespace geosph;
  const Index n = Index(g.adj.size());
  std::vector<Index> offs{0}, nb;
  for (const auto& a : g.adj) {
    nb.insert(nb.end(), a.begin(), a.end());
    offs.push_back(Index(nb.size()));
  }
  const auto mem = Space::memory, host = exec::MemorySpace::host;
  exec::Array<Index> ho(host, Index(offs.size()), "offs"), hb(host, Index(nb.size()), "nb"), hl(host, n, "lab");
  std::copy(offs.begin(), offs.end(), ho.data());
  std::copy(nb.begin(), nb.end(), hb.data());
  for (Index i = 0; i < n; ++i) hl.data()[i] = g.grounded[std::size_t(i)] ? Index(-1) : i;
  exec::Array<Index> o(mem, ho.size(), "offs"), b(mem, hb.size(), "nb"), lab(mem, n, "lab"), parent(mem, n + 1, "parent");
  exec::deep_copy(o, ho), exec::deep_copy(b, hb), exec::deep_copy(lab, hl);
  nbr::label_components(Space{}, n, exec::View<const Index>(o.view()), exec::View<const Index>(b.view()), lab.view(),
                        parent.view());
  exec::deep_copy(hl, lab);
  return std::vector<Index>(hl.data(), hl.data() + n);
}

/// Edges (undirected): a 4-row chain with a grounded row, a triangle, an isolated row, a chain of
/// 300 rows numbered from its far end, a random sparse graph of 200 rows with two grounded rows.
inline LabelGraph small_mixed_graph() {
  LabelGraph g;
  const Index n = 4 + 3 + 1 + 300 + 200;
  g.adj.resize(std::size_t(n));
  g.grounded.assign(std::size_t(n), 0);
  g.edge(0, 1), g.edge(1, 2), g.edge(2, 3);
  g.edge(4, 5), g.edge(5, 6), g.edge(6, 4);
  for (Index k = 0; k + 1 < 300; ++k) g.edge(8 + 299 - k, 8 + 299 - k - 1);  // 307-306-...-8
  std::mt19937 rng(3);
  std::uniform_int_distribution<Index> pick(308, n - 1);
  for (int e = 0; e < 180; ++e) g.edge(pick(rng), pick(rng));
  for (Index i : {2, 320, 450}) g.grounded[std::size_t(i)] = 1;
  return g;
}

/// A 3D lattice of m^3 rows joined to its 26 neighbours, grounded on its top layer, with the
/// edges that cross the faces of three boxes cut (two boxes off the top float, one touching it
/// is grounded) and the rows numbered in a random order, so that many threads hook into the same
/// trees at once and a component's least index lies anywhere in it.
inline LabelGraph lattice_with_lumps(int m, unsigned seed) {
  LabelGraph g;
  const Index n = Index(m) * m * m;
  g.adj.resize(std::size_t(n));
  g.grounded.assign(std::size_t(n), 0);
  std::vector<Index> number(static_cast<std::size_t>(n));
  std::iota(number.begin(), number.end(), Index(0));
  std::shuffle(number.begin(), number.end(), std::mt19937(seed));
  const auto id = [&](int x, int y, int z) { return number[std::size_t((Index(z) * m + y) * m + x)]; };
  struct Box { int lo[3], hi[3]; };  // rows lo <= c < hi
  const Box boxes[3] = {{{2, 2, 2}, {9, 8, 7}}, {{m / 2, 3, m / 2 - 4}, {m / 2 + 5, 9, m / 2 + 1}}, {{3, m - 8, m - 5}, {10, m - 2, m}}};
  const auto box_of = [&](const int c[3]) {
    for (int b = 0; b < 3; ++b) {
      bool in = true;
      for (int k = 0; k < 3; ++k) in = in && c[k] >= boxes[b].lo[k] && c[k] < boxes[b].hi[k];
      if (in) return b;
    }
    return -1;
  };
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) {
        const int c[3] = {x, y, z};
        if (z == m - 1) g.grounded[std::size_t(id(x, y, z))] = 1;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int d[3] = {x + dx, y + dy, z + dz};
              if (dx == 0 && dy == 0 && dz == 0) continue;
              if (d[0] < 0 || d[1] < 0 || d[2] < 0 || d[0] >= m || d[1] >= m || d[2] >= m) continue;
              if (box_of(c) != box_of(d)) continue;  // the cut
              g.adj[std::size_t(id(x, y, z))].push_back(id(d[0], d[1], d[2]));  // (each row lists its own side)
            }
      }
  return g;
}

template <class Space>
void check_labels_as_a_breadth_first_search() {
  const LabelGraph small = small_mixed_graph();
  const auto want = labels_by_bfs(small);
  const auto got = labels_on<Space>(small);
  for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << "small graph, row " << i;
  // The empty graph and one isolated row.
  EXPECT_TRUE(labels_on<Space>(LabelGraph{}).empty());
  LabelGraph one;
  one.adj.resize(1), one.grounded.assign(1, 0);
  EXPECT_EQ(labels_on<Space>(one), std::vector<Index>{0});
}

template <class Space>
void check_lattice_lumps_in_any_thread_order() {
  for (unsigned seed : {1u, 2u}) {
    const LabelGraph g = lattice_with_lumps(32, seed);
    const auto want = labels_by_bfs(g);
    // The fixture holds what the test means: two floating lumps (7x6x5 and 5x6x5 rows), the rest
    // grounded.
    std::vector<Index> floating;
    for (Index l : want)
      if (l >= 0) floating.push_back(l);
    std::sort(floating.begin(), floating.end());
    ASSERT_EQ(floating.size(), std::size_t(7 * 6 * 5 + 5 * 6 * 5));
    ASSERT_EQ(std::unique(floating.begin(), floating.end()) - floating.begin(), 2);
    for (int rep = 0; rep < 3; ++rep) {
      const auto got = labels_on<Space>(g);
      for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << "seed " << seed << ", run " << rep << ", row " << i;
    }
  }
}

}  // namespace geosph_test
