// Cuda space: Thrust's CUDA system.
#include <thrust/execution_policy.h>

#include "algorithms_impl.hpp"
#include "geosph/core/exec/cuda_check.hpp"

namespace geosph::exec {

template <>
void sort_by_key(Cuda, View<std::uint64_t> keys, View<Index> values) {
  detail::sort_by_key_impl(thrust::device, keys, values);
}
template <>
std::int64_t exclusive_scan(Cuda, View<const Index> in, View<Index> out) {
  return detail::exclusive_scan_impl(thrust::device, MemorySpace::device, in, out);
}
template <>
Real reduce_sum(Cuda, View<const Real> v) {
  return detail::reduce_sum_impl(thrust::device, v);
}
template <>
Real reduce_max(Cuda, View<const Real> v) {
  return detail::reduce_max_impl(thrust::device, v);
}
template <>
Index reduce_max(Cuda, View<const Index> v) {
  return detail::reduce_max_impl(thrust::device, v);
}
template <>
std::int64_t count_nonzero(Cuda, View<const Index> v) {
  return detail::count_nonzero_impl(thrust::device, v);
}

}  // namespace geosph::exec
