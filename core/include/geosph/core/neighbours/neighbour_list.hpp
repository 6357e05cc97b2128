#pragma once
// Cell lists and CSR neighbour lists (method.md §2, architecture.md "Neighbours").
//
// A cell list sorts particles by the key of the cell (side >= search radius) they fall in; a
// neighbour list then stores, for each particle i, the indices j != i with |x_i - x_j| < radius
// that pass a pair predicate, in compressed-row form: row i is indices[offsets[i] .. offsets[i+1]).
// Rows list neighbours in cell-sorted order, which is the same on every backend (stable sort), so
// host and GPU lists are identical.
//
// Two uses: the total Lagrangian list T, built once from reference positions X, and the updated
// Lagrangian list U, built from current positions with a Verlet skin and rebuilt only when some
// particle has moved more than half the skin (VerletList).
#include <cstdint>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/types.hpp"

namespace geosph::nbr {

template <int D>
struct CellGrid {
  Vec<D> origin = Vec<D>::Zero();
  Real cell = 1;                                         // side length (>= search radius)
  Eigen::Matrix<Index, D, 1> dims = Eigen::Matrix<Index, D, 1>::Ones();
  GEOSPH_HD std::int64_t cells() const {
    std::int64_t c = 1;
    for (int k = 0; k < D; ++k) c *= dims[k];
    return c;
  }
};

template <int D>
struct CellList {
  CellGrid<D> grid;
  exec::Array<std::uint64_t> keys;  // cell key of each sorted slot
  exec::Array<Index> order;         // particle in each sorted slot (a permutation)
  exec::Array<Index> cell_start;    // first slot of each cell
  exec::Array<Index> cell_end;      // one past the last slot (== start for an empty cell)
  exec::Array<Vec<D>> sorted_x;     // positions in slot order: candidate reads within a cell are
                                    // contiguous instead of scattered over the whole set
  exec::Array<Real> scratch;        // bounding-box reductions (kept: no allocation per rebuild)
  std::size_t bytes() const {
    return exec::bytes_of(keys) + exec::bytes_of(order) + exec::bytes_of(cell_start) + exec::bytes_of(cell_end) +
           exec::bytes_of(sorted_x) + exec::bytes_of(scratch);
  }
};

struct NeighbourList {
  exec::Array<Index> offsets;  // n + 1 entries
  exec::Array<Index> indices;  // capacity >= entries
  Index n = 0;
  std::int64_t entries = 0;
  exec::View<const Index> offsets_view() const { return offsets.view(); }
  exec::View<const Index> indices_view() const { return indices.view(); }
  std::size_t bytes() const { return exec::bytes_of(offsets) + exec::bytes_of(indices); }
};

/// Every pair within the radius.
struct AllPairs {
  GEOSPH_HD bool operator()(Index, Index) const { return true; }
};

/// Pairs of the same body (the reference-configuration list T before damage masks entries).
struct SameBody {
  exec::View<const Index> body;
  GEOSPH_HD bool operator()(Index i, Index j) const { return body[i] == body[j]; }
};

/// Sort particles into cells of side >= `radius` covering all of x. Reuses the arrays of
/// `cells` when they are large enough.
template <int D, class Space>
void build_cell_list(Space, exec::View<const Vec<D>> x, Real radius, CellList<D>& cells);

/// CSR list of the pairs within `radius` that satisfy `pred`, from a cell list of the same x
/// built with at least that radius. Explicitly instantiated for AllPairs and SameBody; other
/// predicates include neighbour_list_impl.hpp in their own driver file.
template <int D, class Space, class Pred>
void build_neighbour_list(Space, exec::View<const Vec<D>> x, Real radius, const Pred& pred,
                          const CellList<D>& cells, NeighbourList& out);

/// Updated-Lagrangian list with a Verlet skin: the list holds pairs within radius + skin of the
/// positions at the last build, which contains every pair within `radius` until some particle has
/// moved more than skin / 2.
template <int D>
class VerletList {
 public:
  VerletList(Real radius, Real skin) : radius_(radius), skin_(skin) {}

  /// Rebuild when needed (or when `force`); returns true if it rebuilt.
  template <class Space, class Pred>
  bool update(Space, exec::View<const Vec<D>> x, const Pred& pred, bool force = false);

  /// The list again with a predicate that differs from the last one's only for pairs with a
  /// particle flagged in `changed` (nonzero): from the cells and positions of the last build (no
  /// new cell list, the skin's schedule kept), walking again only the rows of the flagged
  /// particles and of those within radius + skin of one of them, copying the others. Equals a
  /// full build with the new predicate at the last build's positions, row order included. For
  /// the contact list when a particle detaches (TLSolid::update_contact_list).
  template <class Space, class Pred>
  void refilter(Space, const Pred& pred, exec::View<const Index> changed);

  const NeighbourList& list() const { return list_; }
  const CellList<D>& cells() const { return cells_; }
  Real radius() const { return radius_; }
  Real skin() const { return skin_; }
  std::int64_t builds() const { return builds_; }
  std::int64_t refilters() const { return refilters_; }
  /// The list, its cell list and the positions at the last build.
  std::size_t bytes() const {
    return list_.bytes() + spare_.bytes() + cells_.bytes() + exec::bytes_of(x_at_build_) + exec::bytes_of(work_) +
           exec::bytes_of(dirty_);
  }

 private:
  Real radius_, skin_;
  NeighbourList list_;
  NeighbourList spare_;  // refilter's new list, swapped in (the old one is read while it is built)
  CellList<D> cells_;
  exec::Array<Vec<D>> x_at_build_;
  exec::Array<Real> work_;
  exec::Array<Index> dirty_;  // refilter's rows to walk
  std::int64_t builds_ = 0;
  std::int64_t refilters_ = 0;
};

}  // namespace geosph::nbr
