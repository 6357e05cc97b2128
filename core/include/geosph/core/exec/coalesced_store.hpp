#pragma once
// store_coalesced(field, i, n, v): field[i] = v, for a pass over [0, n) that stores a value of a
// few reals per particle (a 3x3 matrix: 72 bytes). Host: the plain store.
//
// GPU: the particle arrays are arrays of structs, so a warp storing one entry of its 32 matrices
// writes 8 bytes into each of 32 sectors of 32 bytes, and the next entry the same sectors again:
// nine store instructions, 288 partial sector writes for 72 sectors' worth of data. Nsight
// Compute showed the constitutive update bound by this at 75% of the L2's throughput (docs/
// performance.md "Roofline"). Here the warp's values go through shared memory and out as
// consecutive reals, each store instruction filling 8 whole sectors: a quarter of the sector
// writes. It relies on exec::for_each's launches: 256-thread blocks, lane l of a warp on the
// particle whose index is l mod 32 (so the warp's particles are consecutive and warp-aligned), and
// every lane of the pass calling it at the same point of the body (a lane that returned early
// would leave the others waiting): call it once per field on every path.
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/types.hpp"

namespace geosph::exec {

#if defined(__CUDA_ARCH__)
namespace detail {
/// Each warp's staging area in the block's shared memory: 32 values of up to 9 reals (one 3x3
/// matrix of doubles a lane; 18 KiB a block of 8 warps, exec::for_each's Cuda::block threads).
constexpr int stage_reals = 9;
__device__ inline Real* warp_stage() {
  __shared__ Real stage[Cuda::block * stage_reals];
  return stage + (threadIdx.x >> 5) * (32 * stage_reals);
}
}  // namespace detail
#endif

template <class T>
GEOSPH_HD inline void store_coalesced(View<T> field, Index i, Index n, const T& v) {
#if defined(__CUDA_ARCH__)
  static_assert(sizeof(T) % sizeof(Real) == 0 && sizeof(T) / sizeof(Real) <= detail::stage_reals,
                "store_coalesced: a value of at most 9 reals");
  constexpr int reals = int(sizeof(T) / sizeof(Real));
  const Index first = i & ~Index(31);  // the warp's first particle
  const int lanes = n - first < 32 ? int(n - first) : 32;
  const unsigned mask = lanes == 32 ? 0xffffffffu : ((1u << lanes) - 1u);
  const int lane = int(i - first);
  Real* stage = detail::warp_stage();
  const Real* in = reinterpret_cast<const Real*>(&v);
  for (int k = 0; k < reals; ++k) stage[lane * reals + k] = in[k];
  __syncwarp(mask);
  Real* out = reinterpret_cast<Real*>(field.data() + first);
  for (int w = lane; w < lanes * reals; w += lanes) out[w] = stage[w];
  __syncwarp(mask);  // (the stage is free for the next store)
#else
  (void)n;
  field[i] = v;
#endif
}

}  // namespace geosph::exec
