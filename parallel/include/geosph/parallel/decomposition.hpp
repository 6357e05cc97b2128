#pragma once
// Spatial domain decomposition by recursive coordinate bisection (RCB, docs/parallel.md).
//
// The ranks [0, P) are split in two groups of P/2 and P - P/2; the particles are cut by a plane
// normal to the longest side of their bounding box, placed so that each side holds its group's
// share of the weight; each side is cut again for its group, down to one rank. The result is a
// tree of cut planes whose leaves are the ranks' boxes. The boxes tile all of space (the outer
// faces reach to infinity), so every point has exactly one owner, found by walking the tree.
// Built collectively: every rank holds some of the particles and all ranks end with the same
// tree. Rebalancing as the mass moves is building it again from the current positions.
#include <vector>

#include "geosph/core/types.hpp"
#include "geosph/parallel/communicator.hpp"

namespace geosph::par {

template <int D>
struct RankBox {
  Vec<D> lo, hi;  // a point x is inside when lo <= x < hi in each axis (lo or hi may be +-inf)
  bool contains(const Vec<D>& x) const;
  /// Euclidean distance from x to the box (0 inside).
  Real distance(const Vec<D>& x) const;
};

template <int D>
class Decomposition {
 public:
  /// One rank owning all of space.
  Decomposition();
  int ranks() const { return int(boxes_.size()); }
  const RankBox<D>& box(int rank) const { return boxes_[std::size_t(rank)]; }
  /// The rank whose box holds x.
  int owner(const Vec<D>& x) const;

  /// A node of the cut tree: a leaf (rank >= 0) or a cut x[axis] < cut -> lo child, else hi.
  struct Node {
    int rank = -1, axis = 0, lo = -1, hi = -1;
    Real cut = 0;
  };
  const std::vector<Node>& nodes() const { return nodes_; }

  /// Recursive coordinate bisection of the particles at `x` (this rank's; weight 1 each when
  /// `weight` is empty) into comm.size() boxes. Collective.
  static Decomposition bisect(const Communicator& comm, const std::vector<Vec<D>>& x, const std::vector<Real>& weight = {});

 private:
  std::vector<Node> nodes_;
  std::vector<RankBox<D>> boxes_;
};

extern template class Decomposition<2>;
extern template class Decomposition<3>;

}  // namespace geosph::par
