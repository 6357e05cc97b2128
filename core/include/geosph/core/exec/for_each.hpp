#pragma once
// for_each(space, n, f): call f(i) for i in [0, n) in the given space.
//
// The last two parameters are the call site, for the pass times (pass_times.hpp): left to their
// defaults, which the compiler fills in where for_each is called.
//
// Include this header only in driver translation units: *.cpp instantiate the host spaces,
// *.cu the Cuda space (the Cuda overload exists only under nvcc, so a host file that tries to
// launch on the GPU fails to compile instead of failing at run time).
#include "geosph/core/exec/counters.hpp"
#include "geosph/core/exec/pass_times.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/types.hpp"

#if defined(__CUDACC__)
#include "geosph/core/exec/cuda_check.hpp"
#endif
#if defined(_OPENMP)
#include <omp.h>
#endif

namespace geosph::exec {

/// A hint for the CUDA compiler: at least `MinBlocks` 256-thread blocks per multiprocessor, so it
/// holds the kernel to 65536 / (256 MinBlocks) registers per thread (more threads in flight to
/// hide neighbour gathers, at the price of spills if the body needs more). 0: no hint. Host
/// spaces ignore it. Chosen per pass by measurement (docs/performance.md).
template <int MinBlocks>
struct MinBlocksPerSM {};

template <class F>
void for_each(Serial, Index n, const F& f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  count_pass();
  const detail::HostPassTimer timer(file, line);
  for (Index i = 0; i < n; ++i) f(i);
}

template <class F>
void for_each(OpenMP, Index n, const F& f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  count_pass();
  const detail::HostPassTimer timer(file, line);
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) f(i);
}

/// for_each_block(space, n, f): call f(begin, end) on contiguous blocks that cover [0, n), each
/// block on one host thread (Serial: one block; OpenMP: one a thread of the team, [n t / T,
/// n (t + 1) / T), possibly empty). A pass that computes a pair inside a block once and writes both of its particles needs
/// no atomics (the solid's pairs-once force pass). Host spaces only.
template <class F>
void for_each_block(Serial, Index n, const F& f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  count_pass();
  const detail::HostPassTimer timer(file, line);
  f(Index(0), n);
}

template <class F>
void for_each_block(OpenMP, Index n, const F& f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  count_pass();
  const detail::HostPassTimer timer(file, line);
#if defined(_OPENMP)
#pragma omp parallel
  {
    const Index t = omp_get_thread_num(), threads = omp_get_num_threads();
    f(n * t / threads, n * (t + 1) / threads);
  }
#else
  f(Index(0), n);
#endif
}

template <class Space, int MinBlocks, class F>
void for_each(Space space, Index n, const F& f, MinBlocksPerSM<MinBlocks>, const char* file = __builtin_FILE(),
              int line = __builtin_LINE()) {
  for_each(space, n, f, file, line);
}

#if defined(__CUDACC__)
namespace detail {
template <class F>
__global__ void for_each_kernel(Index n, F f) {
  for (Index i = blockIdx.x * blockDim.x + threadIdx.x; i < n; i += gridDim.x * blockDim.x) f(i);
}
template <int MinBlocks, class F>
__global__ void __launch_bounds__(Cuda::block, MinBlocks) for_each_kernel_bounded(Index n, F f) {
  for (Index i = blockIdx.x * blockDim.x + threadIdx.x; i < n; i += gridDim.x * blockDim.x) f(i);
}
inline int grid_for(Index n, int block) {
  // Enough blocks to fill the device several times over; the loop is grid-stride beyond that.
  return int((n + block - 1) / block < 65535 * 8 ? (n + block - 1) / block : 65535 * 8);
}
}  // namespace detail

template <class F>
void for_each(Cuda, Index n, const F& f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  if (n <= 0) return;
  count_pass();
  constexpr int block = Cuda::block;
  const bool timed = pass_times_on();
  if (timed) detail::cuda_pass_begin(detail::pass_site(file, line));
  detail::for_each_kernel<<<detail::grid_for(n, block), block>>>(n, f);
  if (timed) detail::cuda_pass_end();
  GEOSPH_CUDA_CHECK(cudaGetLastError());
}

template <int MinBlocks, class F>
void for_each(Cuda, Index n, const F& f, MinBlocksPerSM<MinBlocks>, const char* file = __builtin_FILE(),
              int line = __builtin_LINE()) {
  if constexpr (MinBlocks <= 0) {
    for_each(Cuda{}, n, f, file, line);
  } else {
    if (n <= 0) return;
    count_pass();
    constexpr int block = Cuda::block;
    const bool timed = pass_times_on();
    if (timed) detail::cuda_pass_begin(detail::pass_site(file, line));
    detail::for_each_kernel_bounded<MinBlocks><<<detail::grid_for(n, block), block>>>(n, f);
    if (timed) detail::cuda_pass_end();
    GEOSPH_CUDA_CHECK(cudaGetLastError());
  }
}
#endif

}  // namespace geosph::exec
