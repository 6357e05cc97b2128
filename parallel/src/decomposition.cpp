// Recursive coordinate bisection (decomposition.hpp).
#include "geosph/parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace geosph::par {

template <int D>
bool RankBox<D>::contains(const Vec<D>& x) const {
  for (int k = 0; k < D; ++k)
    if (!(x[k] >= lo[k] && x[k] < hi[k])) return false;
  return true;
}

template <int D>
Real RankBox<D>::distance(const Vec<D>& x) const {
  Real s = 0;
  for (int k = 0; k < D; ++k) {
    const Real e = x[k] < lo[k] ? lo[k] - x[k] : (x[k] >= hi[k] ? x[k] - hi[k] : Real(0));
    s += e * e;
  }
  return std::sqrt(s);
}

template <int D>
Decomposition<D>::Decomposition() {
  const Real inf = std::numeric_limits<Real>::infinity();
  nodes_.push_back(Node{0, 0, -1, -1, 0});
  boxes_.push_back(RankBox<D>{Vec<D>::Constant(-inf), Vec<D>::Constant(inf)});
}

template <int D>
int Decomposition<D>::owner(const Vec<D>& x) const {
  int n = 0;
  while (nodes_[std::size_t(n)].rank < 0) {
    const Node& c = nodes_[std::size_t(n)];
    n = x[c.axis] < c.cut ? c.lo : c.hi;
  }
  return nodes_[std::size_t(n)].rank;
}

namespace {

template <int D>
struct Builder {
  const Communicator& comm;
  const std::vector<Vec<D>>& x;
  const std::vector<Real>& w;
  std::vector<typename Decomposition<D>::Node>& nodes;
  std::vector<RankBox<D>>& boxes;

  double weight(Index i) const { return w.empty() ? 1.0 : double(w[std::size_t(i)]); }

  // Builds the subtree of ranks [r0, r1) over this rank's particles `idx` inside `box`; returns
  // its node. Every rank makes the same calls in the same order (the tree depends only on
  // reduced values), so the collectives match.
  int build(int r0, int r1, const std::vector<Index>& idx, const RankBox<D>& box) {
    const int me = int(nodes.size());
    nodes.emplace_back();
    if (r1 - r0 == 1) {
      nodes[std::size_t(me)].rank = r0;
      boxes[std::size_t(r0)] = box;
      return me;
    }
    const int n_lo = (r1 - r0) / 2;
    double total = 0;
    std::vector<double> lo(D, std::numeric_limits<double>::infinity()), hi(D, -std::numeric_limits<double>::infinity());
    for (Index i : idx) {
      total += weight(i);
      for (int k = 0; k < D; ++k) lo[std::size_t(k)] = std::min(lo[std::size_t(k)], double(x[std::size_t(i)][k])),
                                  hi[std::size_t(k)] = std::max(hi[std::size_t(k)], double(x[std::size_t(i)][k]));
    }
    total = comm.sum(total);
    lo = comm.min(lo);
    hi = comm.max(hi);
    // The particles' extent inside the box; an empty region is cut through the box's finite
    // middle (or at 0), a choice that only has to be the same on every rank.
    int axis = 0;
    double extent = -1;
    for (int k = 0; k < D; ++k)
      if (hi[std::size_t(k)] - lo[std::size_t(k)] > extent) extent = hi[std::size_t(k)] - lo[std::size_t(k)], axis = k;
    double cut;
    if (!(extent >= 0)) {
      const double a = double(box.lo[0]), b = double(box.hi[0]);
      cut = std::isfinite(a) && std::isfinite(b) ? 0.5 * (a + b) : (std::isfinite(a) ? a + 1 : (std::isfinite(b) ? b - 1 : 0));
      axis = 0;
    } else {
      // Bisection on the cut's coordinate for the weight below it: target = the low group's
      // share. Each step one reduction; 60 steps reach the coordinates' own resolution, and the
      // best cut seen is kept (between equal coordinates the share jumps).
      const double target = total * n_lo / (r1 - r0);
      double a = lo[std::size_t(axis)], b = hi[std::size_t(axis)];
      double best = 0.5 * (a + b), best_err = std::numeric_limits<double>::infinity();
      for (int it = 0; it < 60 && a < b; ++it) {
        const double c = 0.5 * (a + b);
        double below = 0;
        for (Index i : idx)
          if (double(x[std::size_t(i)][axis]) < c) below += weight(i);
        below = comm.sum(below);
        if (std::abs(below - target) < best_err) best_err = std::abs(below - target), best = c;
        if (below == target) break;
        (below < target ? a : b) = c;
      }
      cut = best;
    }
    std::vector<Index> left, right;
    for (Index i : idx) (double(x[std::size_t(i)][axis]) < Real(cut) ? left : right).push_back(i);
    RankBox<D> box_lo = box, box_hi = box;
    box_lo.hi[axis] = Real(cut);
    box_hi.lo[axis] = Real(cut);
    nodes[std::size_t(me)].axis = axis;
    nodes[std::size_t(me)].cut = Real(cut);
    const int l = build(r0, r0 + n_lo, left, box_lo);
    const int r = build(r0 + n_lo, r1, right, box_hi);
    nodes[std::size_t(me)].lo = l;
    nodes[std::size_t(me)].hi = r;
    return me;
  }
};

}  // namespace

template <int D>
Decomposition<D> Decomposition<D>::bisect(const Communicator& comm, const std::vector<Vec<D>>& x, const std::vector<Real>& weight) {
  if (!weight.empty() && weight.size() != x.size())
    throw std::invalid_argument("Decomposition::bisect: " + std::to_string(weight.size()) + " weights for " + std::to_string(x.size()) + " particles");
  Decomposition d;
  const RankBox<D> everywhere = d.boxes_.front();
  d.nodes_.clear();
  d.boxes_.assign(std::size_t(comm.size()), everywhere);
  std::vector<Index> all(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) all[i] = Index(i);
  Builder<D>{comm, x, weight, d.nodes_, d.boxes_}.build(0, comm.size(), all, d.box(0));
  return d;
}

template struct RankBox<2>;
template struct RankBox<3>;
template class Decomposition<2>;
template class Decomposition<3>;

}  // namespace geosph::par
