#pragma once
// Thrust implementations behind algorithms.hpp, parameterised by the Thrust execution policy.
// Included once per backend (algorithms_host.cpp, algorithms_cuda.cu).
#include <limits>

#include <thrust/count.h>
#include <thrust/extrema.h>
#include <thrust/functional.h>
#include <thrust/reduce.h>
#include <thrust/scan.h>
#include <thrust/sort.h>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/counters.hpp"

namespace geosph::exec::detail {

template <class Policy>
void sort_by_key_impl(const Policy& pol, View<std::uint64_t> keys, View<Index> values) {
  thrust::stable_sort_by_key(pol, keys.data(), keys.data() + keys.size(), values.data());
}

template <class Policy>
std::int64_t exclusive_scan_impl(const Policy& pol, MemorySpace mem, View<const Index> in,
                                 View<Index> out) {
  if (in.size() == 0) return 0;
  count_host_result();
  // The last input is read before the scan because in and out may alias.
  Index last_in = 0, last_out = 0;
  copy_bytes(MemorySpace::host, &last_in, mem, in.data() + in.size() - 1, sizeof(Index));
  thrust::exclusive_scan(pol, in.data(), in.data() + in.size(), out.data());
  copy_bytes(MemorySpace::host, &last_out, mem, out.data() + out.size() - 1, sizeof(Index));
  return std::int64_t(last_in) + std::int64_t(last_out);
}

template <class Policy>
Real reduce_sum_impl(const Policy& pol, View<const Real> v) {
  count_host_result();
  return thrust::reduce(pol, v.data(), v.data() + v.size(), Real(0));
}

template <class Policy, class T>
T reduce_max_impl(const Policy& pol, View<const T> v) {
  count_host_result();
  return thrust::reduce(pol, v.data(), v.data() + v.size(), std::numeric_limits<T>::lowest(),
                        thrust::maximum<T>());
}

template <class Policy>
std::int64_t count_nonzero_impl(const Policy& pol, View<const Index> v) {
  count_host_result();
  return v.size() - thrust::count(pol, v.data(), v.data() + v.size(), Index(0));
}

}  // namespace geosph::exec::detail
