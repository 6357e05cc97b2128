// Cuda space: Thrust's CUDA system, its temporary storage from a cache (below).
#include <cstddef>
#include <map>
#include <mutex>

#include <thrust/execution_policy.h>

#include "algorithms_impl.hpp"
#include "geosph/core/exec/cuda_check.hpp"

namespace geosph::exec {

namespace {
/// Thrust's temporary storage kept for the next call. Without it each reduction, count and scan
/// (several a step in a contact scene: the U list's checks) and each sort (every U list build)
/// makes a cudaMalloc and a cudaFree, which waits for the whole device, around its kernels. The
/// cache keeps every block it handed out and gives a free one of at least the size asked and at
/// most twice it (a sort of 1e6 keys asks for the same sizes at each build); what it holds stays
/// allocated until the process ends (a few of the sizes a run asks: tens of MB at 1e6 particles).
class CachedAllocator {
 public:
  using value_type = char;
  char* allocate(std::ptrdiff_t bytes) {
    std::lock_guard<std::mutex> lock(m_);
    const std::size_t n = std::size_t(bytes);
    auto it = free_.lower_bound(n);
    if (it != free_.end() && it->first <= 2 * n + 256) {
      char* p = it->second;
      used_.emplace(p, it->first);
      free_.erase(it);
      return p;
    }
    void* p = nullptr;
    if (cudaMalloc(&p, n) != cudaSuccess) {
      // Out of memory with blocks cached: give them back and try once more.
      cudaGetLastError();
      release_locked();
      GEOSPH_CUDA_CHECK(cudaMalloc(&p, n));
    }
    used_.emplace(static_cast<char*>(p), n);
    return static_cast<char*>(p);
  }
  void deallocate(char* p, std::size_t) {
    std::lock_guard<std::mutex> lock(m_);
    const auto it = used_.find(p);
    if (it == used_.end()) return;
    free_.emplace(it->second, p);
    used_.erase(it);
  }

 private:
  void release_locked() {
    for (auto& [bytes, p] : free_) cudaFree(p);
    free_.clear();
  }
  std::mutex m_;
  std::multimap<std::size_t, char*> free_;  // by size
  std::map<char*, std::size_t> used_;
};

// (Never destroyed: the CUDA runtime may be torn down before static destructors run.)
CachedAllocator& cached() {
  static CachedAllocator* a = new CachedAllocator;
  return *a;
}
auto policy() { return thrust::cuda::par(cached()); }
}  // namespace

template <>
void sort_by_key(Cuda, View<std::uint64_t> keys, View<Index> values) {
  detail::sort_by_key_impl(policy(), keys, values);
}
template <>
std::int64_t exclusive_scan(Cuda, View<const Index> in, View<Index> out) {
  return detail::exclusive_scan_impl(policy(), MemorySpace::device, in, out);
}
template <>
Real reduce_sum(Cuda, View<const Real> v) {
  return detail::reduce_sum_impl(policy(), v);
}
template <>
Real reduce_max(Cuda, View<const Real> v) {
  return detail::reduce_max_impl(policy(), v);
}
template <>
Index reduce_max(Cuda, View<const Index> v) {
  return detail::reduce_max_impl(policy(), v);
}
template <>
std::int64_t count_nonzero(Cuda, View<const Index> v) {
  return detail::count_nonzero_impl(policy(), v);
}

}  // namespace geosph::exec
