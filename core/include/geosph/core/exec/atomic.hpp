#pragma once
// atomic_add(target, v): target += v, safe against the other threads of the same pass adding to
// it. For passes that write one result to two particles (the solid's pairs-once force pass on
// the GPU: a pair's force goes to both of its particles). Device: the hardware's add (double on
// sm_60 and later); host: an OpenMP atomic (without OpenMP the host runs one thread, a plain add).
// The order in which the adds land is not fixed, so sums differ from run to run by round-off.
#include "geosph/core/types.hpp"

namespace geosph::exec {

template <class T>
GEOSPH_HD inline void atomic_add(T& target, T v) {
#if defined(__CUDA_ARCH__)
  atomicAdd(&target, v);
#else
#if defined(_OPENMP)
#pragma omp atomic
#endif
  target += v;
#endif
}

/// Component by component (each component on its own: another thread may add between them).
template <int D>
GEOSPH_HD inline void atomic_add(Vec<D>& target, const Vec<D>& v) {
  for (int k = 0; k < D; ++k) atomic_add<Real>(target[k], v[k]);
}

}  // namespace geosph::exec
