#include "geosph/core/exec/memory.hpp"

#include "geosph/core/exec/counters.hpp"

#include <atomic>
#include <fstream>
#include <string>
#include <cstdlib>
#include <new>
#include <cstring>
#include <stdexcept>

#if defined(GEOSPH_HAVE_CUDA)
#include "device_memory.hpp"
#endif

namespace geosph::exec {

namespace {
std::atomic<MirrorMode> g_mirror_mode{MirrorMode::separate};
constexpr std::size_t host_alignment = 64;  // one cache line; also enough for AVX-512 loads

// Live and peak bytes per space (allocated_bytes). Relaxed atomics: allocations are rare (set-up,
// list growth), never in a pass.
struct Tally {
  std::atomic<std::size_t> live{0}, peak{0};
  void add(std::size_t b) {
    const std::size_t now = live.fetch_add(b, std::memory_order_relaxed) + b;
    std::size_t p = peak.load(std::memory_order_relaxed);
    while (now > p && !peak.compare_exchange_weak(p, now, std::memory_order_relaxed)) {
    }
  }
  void remove(std::size_t b) { live.fetch_sub(b, std::memory_order_relaxed); }
};
Tally g_tally[2];  // host, device
Tally& tally(MemorySpace s) { return g_tally[s == MemorySpace::host ? 0 : 1]; }

#if !defined(GEOSPH_HAVE_CUDA)
[[noreturn]] void no_cuda() {
  throw std::runtime_error("device memory requested, but this geosph was built without CUDA "
                           "(configure with the 'cuda' preset)");
}
#endif
}  // namespace

AllocatedBytes allocated_bytes(MemorySpace space) {
  const Tally& t = tally(space);
  return {t.live.load(std::memory_order_relaxed), t.peak.load(std::memory_order_relaxed)};
}

void reset_peak_bytes(MemorySpace space) {
  Tally& t = tally(space);
  t.peak.store(t.live.load(std::memory_order_relaxed), std::memory_order_relaxed);
}

void set_mirror_mode(MirrorMode m) { g_mirror_mode = m; }
MirrorMode mirror_mode() { return g_mirror_mode; }

void* allocate(MemorySpace space, std::size_t bytes) {
  if (space == MemorySpace::host) {
    const std::size_t rounded = (bytes + host_alignment - 1) / host_alignment * host_alignment;
    void* p = std::aligned_alloc(host_alignment, rounded);
    if (!p) throw std::bad_alloc();
    tally(space).add(bytes);
    return p;
  }
#if defined(GEOSPH_HAVE_CUDA)
  void* p = cuda_detail::device_malloc(bytes);
  tally(space).add(bytes);
  return p;
#else
  no_cuda();
#endif
}

void deallocate(MemorySpace space, void* p, std::size_t bytes) noexcept {
  if (p) tally(space).remove(bytes);
  if (space == MemorySpace::host) {
    std::free(p);
    return;
  }
#if defined(GEOSPH_HAVE_CUDA)
  cuda_detail::device_free(p);
#endif
}

void copy_bytes(MemorySpace dst_space, void* dst, MemorySpace src_space, const void* src,
                std::size_t bytes) {
  if (bytes == 0) return;
  if (dst_space == MemorySpace::host && src_space == MemorySpace::host) {
    std::memcpy(dst, src, bytes);
    return;
  }
  count_copy();  // host-to-host copies are plain memcpy and not counted
#if defined(GEOSPH_HAVE_CUDA)
  using cuda_detail::CopyKind;
  const CopyKind k = dst_space == MemorySpace::device
                         ? (src_space == MemorySpace::device ? CopyKind::d2d : CopyKind::h2d)
                         : CopyKind::d2h;
  cuda_detail::device_copy(dst, src, bytes, k);
#else
  no_cuda();
#endif
}

void gather_bytes(MemorySpace space, void* dst, const void* src, const Index* indices, Index n, std::size_t element_bytes) {
  if (n <= 0 || element_bytes == 0) return;
  if (element_bytes % 4 != 0) throw std::invalid_argument("exec::gather_bytes: elements of " + std::to_string(element_bytes) + " bytes (a multiple of 4 wanted)");
  if (space == MemorySpace::host) {
    char* out = static_cast<char*>(dst);
    const char* in = static_cast<const char*>(src);
    for (Index k = 0; k < n; ++k) std::memcpy(out + std::size_t(k) * element_bytes, in + std::size_t(indices[k]) * element_bytes, element_bytes);
    return;
  }
#if defined(GEOSPH_HAVE_CUDA)
  cuda_detail::device_gather(dst, src, indices, n, element_bytes);
#else
  no_cuda();
#endif
}

std::size_t available_bytes(MemorySpace space) {
  if (space == MemorySpace::host) {
    std::ifstream in("/proc/meminfo");
    std::string key;
    std::size_t kib = 0;
    std::string unit;
    while (in >> key >> kib >> unit)
      if (key == "MemAvailable:") return kib * 1024;
    return 0;
  }
#if defined(GEOSPH_HAVE_CUDA)
  return cuda_detail::device_free_bytes();
#else
  return 0;
#endif
}

void fill_bytes_zero(MemorySpace space, void* p, std::size_t bytes) {
  if (space == MemorySpace::host) {
    std::memset(p, 0, bytes);
    return;
  }
#if defined(GEOSPH_HAVE_CUDA)
  cuda_detail::device_zero(p, bytes);
#else
  no_cuda();
#endif
}

}  // namespace geosph::exec
