#pragma once
// atomic_add(target, v): target += v, safe against the other threads of the same pass adding to
// it. For passes that write one result to two particles (the solid's pairs-once force pass on
// the GPU: a pair's force goes to both of its particles). Device: the hardware's add (double on
// sm_60 and later); host: an OpenMP atomic (without OpenMP the host runs one thread, a plain add).
// The order in which the adds land is not fixed, so sums differ from run to run by round-off.
// atomic_cas, relaxed_load and relaxed_store: for passes whose threads read and swing one another's
// entries (the union-find of core/neighbours/components.hpp).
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

/// If target == expected, target = desired, as one step against the other threads; returns the
/// value target held (== expected when the swap was made).
GEOSPH_HD inline Index atomic_cas(Index& target, Index expected, Index desired) {
#if defined(__CUDA_ARCH__)
  return atomicCAS(&target, expected, desired);
#else
  __atomic_compare_exchange_n(&target, &expected, desired, false, __ATOMIC_RELAXED, __ATOMIC_RELAXED);
  return expected;  // (the builtin leaves the value it found in expected)
#endif
}

/// A read of an entry other threads of the pass may write: read from memory every time (on the
/// device past the SM's L1, which is not kept coherent with the other SMs' writes).
GEOSPH_HD inline Index relaxed_load(const Index& source) {
#if defined(__CUDA_ARCH__)
  return *static_cast<const volatile Index*>(&source);
#else
  return __atomic_load_n(&source, __ATOMIC_RELAXED);
#endif
}

/// A write of an entry other threads of the pass may read (see relaxed_load).
GEOSPH_HD inline void relaxed_store(Index& target, Index v) {
#if defined(__CUDA_ARCH__)
  *static_cast<volatile Index*>(&target) = v;
#else
  __atomic_store_n(&target, v, __ATOMIC_RELAXED);
#endif
}

}  // namespace geosph::exec
