#pragma once
// Sort, scan and reduce over views, through CCCL/Thrust: the OpenMP system for host spaces, the
// CUDA system for the Cuda space. Declared here, instantiated in algorithms_host.cpp and
// algorithms_cuda.cu, so callers need no Thrust headers.
#include <cstdint>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/exec/spaces.hpp"

namespace geosph::exec {

/// Stable sort of (keys, values) by key.
template <class Space>
void sort_by_key(Space, View<std::uint64_t> keys, View<Index> values);

/// out[i] = sum_{k<i} in[k]; returns the total. in and out may be the same view.
template <class Space>
std::int64_t exclusive_scan(Space, View<const Index> in, View<Index> out);

template <class Space>
Real reduce_sum(Space, View<const Real> v);
template <class Space>
Real reduce_max(Space, View<const Real> v);  // lowest Real for an empty view
template <class Space>
Index reduce_max(Space, View<const Index> v);  // lowest Index for an empty view
template <class Space>
std::int64_t count_nonzero(Space, View<const Index> v);

}  // namespace geosph::exec
