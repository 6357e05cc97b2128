// Host spaces: Thrust's sequential (Serial) and OpenMP (OpenMP) systems.
#include <thrust/system/cpp/execution_policy.h>
#include <thrust/system/omp/execution_policy.h>

#include "algorithms_impl.hpp"

namespace geosph::exec {

namespace {
const auto& policy(Serial) { return thrust::cpp::par; }
const auto& policy(OpenMP) { return thrust::omp::par; }
}  // namespace

template <class Space>
void sort_by_key(Space s, View<std::uint64_t> keys, View<Index> values) {
  detail::sort_by_key_impl(policy(s), keys, values);
}
template <class Space>
std::int64_t exclusive_scan(Space s, View<const Index> in, View<Index> out) {
  return detail::exclusive_scan_impl(policy(s), MemorySpace::host, in, out);
}
template <class Space>
Real reduce_sum(Space s, View<const Real> v) {
  return detail::reduce_sum_impl(policy(s), v);
}
template <class Space>
Real reduce_max(Space s, View<const Real> v) {
  return detail::reduce_max_impl(policy(s), v);
}
template <class Space>
Index reduce_max(Space s, View<const Index> v) {
  return detail::reduce_max_impl(policy(s), v);
}
template <class Space>
std::int64_t count_nonzero(Space s, View<const Index> v) {
  return detail::count_nonzero_impl(policy(s), v);
}

#define GEOSPH_INSTANTIATE(S)                                                 \
  template void sort_by_key(S, View<std::uint64_t>, View<Index>);             \
  template std::int64_t exclusive_scan(S, View<const Index>, View<Index>);    \
  template Real reduce_sum(S, View<const Real>);                              \
  template Real reduce_max(S, View<const Real>);                              \
  template Index reduce_max(S, View<const Index>);                            \
  template std::int64_t count_nonzero(S, View<const Index>);
GEOSPH_INSTANTIATE(Serial)
GEOSPH_INSTANTIATE(OpenMP)
#undef GEOSPH_INSTANTIATE

}  // namespace geosph::exec
