// nbr::propagate_min_labels (core/neighbours/components.hpp) on a graph of several kinds of
// component, per host space, against a breadth-first search: a component holding a grounded row
// (label -1) ends all -1, any other holds its least index; a long chain numbered so that the least
// index sits at one end checks that the rounds go on to the fixed point (not a fixed count).
#include <gtest/gtest.h>

#include <algorithm>
#include <queue>
#include <random>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/neighbours/components.hpp"
#include "geosph_test/backends.hpp"

using namespace geosph;

namespace {

template <class Space>
class NeighbourComponents : public ::testing::Test {};
TYPED_TEST_SUITE(NeighbourComponents, geosph_test::HostSpaces, geosph_test::SpaceNames);

TYPED_TEST(NeighbourComponents, GroundedComponentsAndLeastIndicesAsABreadthFirstSearch) {
  using Space = TypeParam;
  // Edges (undirected): a 4-row chain with a grounded row, a triangle, an isolated row, a chain
  // of 300 rows numbered from its far end, and a random sparse graph of 200 rows with two
  // grounded rows.
  const Index n = 4 + 3 + 1 + 300 + 200;
  std::vector<std::vector<Index>> adj(static_cast<std::size_t>(n));
  auto edge = [&](Index a, Index b) {
    adj[std::size_t(a)].push_back(b);
    adj[std::size_t(b)].push_back(a);
  };
  edge(0, 1), edge(1, 2), edge(2, 3);
  edge(4, 5), edge(5, 6), edge(6, 4);
  for (Index k = 0; k + 1 < 300; ++k) edge(8 + 299 - k, 8 + 299 - k - 1);  // 307-306-...-8
  std::mt19937 rng(3);
  std::uniform_int_distribution<Index> pick(308, n - 1);
  for (int e = 0; e < 180; ++e) edge(pick(rng), pick(rng));
  std::vector<Index> grounded = {2, 320, 450};

  std::vector<Index> offs{0}, nb;
  for (const auto& a : adj) {
    nb.insert(nb.end(), a.begin(), a.end());
    offs.push_back(Index(nb.size()));
  }
  // The reference: each component by BFS, -1 if it holds a grounded row, else its least index.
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
      for (Index j : adj[std::size_t(i)])
        if (want[std::size_t(j)] == -2) want[std::size_t(j)] = -3, q.push(j);
    }
    const bool g = std::any_of(comp.begin(), comp.end(), [&](Index i) { return std::count(grounded.begin(), grounded.end(), i) > 0; });
    const Index least = *std::min_element(comp.begin(), comp.end());
    for (Index i : comp) want[std::size_t(i)] = g ? -1 : least;
  }

  exec::Array<Index> o(Space::memory, Index(offs.size()), "offs"), b(Space::memory, Index(nb.size()), "nb");
  exec::Array<Index> lab(Space::memory, n, "lab"), next(Space::memory, n, "next"), changed(Space::memory, n, "changed");
  for (std::size_t k = 0; k < offs.size(); ++k) o.host(Index(k)) = offs[k];
  for (std::size_t k = 0; k < nb.size(); ++k) b.host(Index(k)) = nb[k];
  for (Index i = 0; i < n; ++i) lab.host(i) = std::count(grounded.begin(), grounded.end(), i) ? Index(-1) : i;
  const Index rounds = nbr::propagate_min_labels(Space{}, n, exec::View<const Index>(o.view()), exec::View<const Index>(b.view()),
                                                 lab.view(), next.view(), changed.view());
  for (Index i = 0; i < n; ++i) ASSERT_EQ(lab.host(i), want[std::size_t(i)]) << "row " << i;
  // Pointer jumping: the 300-row chain needs far fewer rounds than its length.
  EXPECT_LT(rounds, 60);
  EXPECT_GE(rounds, 2);
}

}  // namespace
