#pragma once
// StridedView<M>: n small fixed-size matrices (or vectors) of reals whose layout is chosen at
// run time, read and written by value:
// - interleaved: a matrix's components one after another, then the next particle's (the layout
//   of the particle fields, and what the host's caches and vector loads like);
// - component-major: component c of particle i at c n + i (what a GPU warp, whose lanes are
//   consecutive particles, reads whole: one 8-byte load of 32 lanes is 256 contiguous bytes).
//
// Which layout is read where is fixed by the memory space (StridedView::in): device code reads
// component-major views, host code interleaved ones.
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
  /// The layout a memory space's passes read: component-major in device memory, interleaved in
  /// host memory. Device code reads only the first, host code only the second, and each is
  /// compiled for its own (GEOSPH_HD below).
  static StridedView in(MemorySpace space, Real* p, Index n) {
    return space == MemorySpace::device ? component_major(p, n) : interleaved(p);
  }

  /// Matrix i (M's own component order: Eigen's column-major storage). Device code gets a value
  /// (assembled from the components); host code a reference into the interleaved memory: a
  /// copy of F_j and P_j L_j a pair made the host's force pass twice as long (6.0 s against 3.1
  /// over the LAMMPS block's 200 steps on one core). The two signatures are the two compilation
  /// passes' of one __host__ __device__ function (nvcc compiles each for its side only).
  /// On the device both strides are read at run time. A version that knows the particle stride
  /// is 1 there (no address multiply a neighbour) was measured slower (thirty-second session,
  /// H100, Nsight Compute against this one in the same call: the gather 275 against 262 us, the
  /// pairs kernel 490 against 484 us at 128 registers against 125; the block's step 1.264
  /// against 1.249 ms): not kept (docs/performance.md "Thirty-second session").
#if defined(__CUDA_ARCH__)
  GEOSPH_HD M operator[](Index i) const {
    M m;
    const Real* p = data + std::ptrdiff_t(i) * particle_stride;
    for (int c = 0; c < components; ++c) m.data()[c] = p[std::ptrdiff_t(c) * component_stride];
    return m;
  }
#else
  GEOSPH_HD const M& operator[](Index i) const { return *reinterpret_cast<const M*>(data + std::ptrdiff_t(i) * components); }
#endif
  GEOSPH_HD void store(Index i, const M& m) const {
#if defined(__CUDA_ARCH__)
    Real* p = data + std::ptrdiff_t(i) * particle_stride;
    for (int c = 0; c < components; ++c) p[std::ptrdiff_t(c) * component_stride] = m.data()[c];
#else
    *reinterpret_cast<M*>(data + std::ptrdiff_t(i) * components) = m;
#endif
  }
};

}  // namespace geosph::exec
