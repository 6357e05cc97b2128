#pragma once
// StridedView<M>: n small fixed-size matrices (or vectors) of reals whose layout is chosen at
// run time, read and written by value:
// - interleaved: a matrix's components one after another, then the next particle's (the layout
//   of the particle fields, and what the host's caches and vector loads like);
// - component-major: component c of particle i at c n + i (what a GPU warp, whose lanes are
//   consecutive particles, reads whole: one 8-byte load of 32 lanes is 256 contiguous bytes).
//
// Why (issue 20): the GPU's force pass reads P_j L_j and F_j of every neighbour. Interleaved, a
// warp's load of one component spans 32 x 72 bytes: Nsight Compute counted 18.9 L1 tag requests
// per 8-byte load instruction of that pass (ncu source counters, docs/performance.md), against 2
// for a contiguous one; the bytes are the same, the L1's work per load nine times as much.
#include <cstddef>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/types.hpp"

namespace geosph::exec {

template <class M>
struct StridedView {
  static constexpr int components = int(M::RowsAtCompileTime * M::ColsAtCompileTime);
  Real* data = nullptr;
  Index particle_stride = 0, component_stride = 0;

  /// n matrices one after another (an Array<M> or a particle field's reals).
  static StridedView interleaved(Real* p) { return {p, Index(components), 1}; }
  /// components * n reals, component-major, for n particles.
  static StridedView component_major(Real* p, Index n) { return {p, 1, n}; }

  /// Matrix i (M's own component order: Eigen's column-major storage).
  GEOSPH_HD M operator[](Index i) const {
    M m;
    const Real* p = data + std::ptrdiff_t(i) * particle_stride;
    for (int c = 0; c < components; ++c) m.data()[c] = p[std::ptrdiff_t(c) * component_stride];
    return m;
  }
  GEOSPH_HD void store(Index i, const M& m) const {
    Real* p = data + std::ptrdiff_t(i) * particle_stride;
    for (int c = 0; c < components; ++c) p[std::ptrdiff_t(c) * component_stride] = m.data()[c];
  }
};

}  // namespace geosph::exec
