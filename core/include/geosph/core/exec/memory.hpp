#pragma once
// Buffers in host or device memory, trivially copyable views for kernels, and explicit mirrors.
//
// Array<T> owns memory in one MemorySpace. Kernels never see an Array, only a View<T> (pointer and
// size). Data moves between spaces only through deep_copy; a host mirror of a host array is a
// separate buffer in MirrorMode::separate (the default), so a missing copy in a driver shows up in
// the host build and in CI, not first on the GPU.
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/types.hpp"

namespace geosph::exec {

template <class T>
struct View {
  T* ptr = nullptr;
  Index n = 0;
  GEOSPH_HD T& operator[](Index i) const { return ptr[i]; }
  GEOSPH_HD Index size() const { return n; }
  GEOSPH_HD T* data() const { return ptr; }
  template <class U = T, std::enable_if_t<!std::is_const_v<U>, int> = 0>
  GEOSPH_HD operator View<const U>() const {
    return {ptr, n};
  }
};

// ---- raw memory, implemented in memory.cpp (host) and device_memory.cu (CUDA build) -----------
void* allocate(MemorySpace space, std::size_t bytes);
/// `bytes`: what allocate was asked for (the count of live bytes below).
void deallocate(MemorySpace space, void* p, std::size_t bytes) noexcept;
void copy_bytes(MemorySpace dst_space, void* dst, MemorySpace src_space, const void* src,
                std::size_t bytes);
void fill_bytes_zero(MemorySpace space, void* p, std::size_t bytes);
/// dst[k] = src[indices[k]] for k < n, elements of element_bytes (a multiple of 4), all three
/// arrays in `space`: the halo's send entries packed into one buffer on the device
/// (par::GhostLayer::refresh), instead of copying whole fields to the host.
void gather_bytes(MemorySpace space, void* dst, const void* src, const Index* indices, Index n, std::size_t element_bytes);
/// Bytes held by the live allocations of exec::allocate in one space, and the most they held at
/// once since the process started (or since reset_peak_bytes): every Array, hence every particle
/// field, neighbour list and solver array of geosph. Memory inside PETSc, hypre and std
/// containers is not in it. `geosph check` reports it per particle (docs/speed-accuracy.md).
struct AllocatedBytes {
  std::size_t live = 0, peak = 0;
};
AllocatedBytes allocated_bytes(MemorySpace space);
/// Sets the peak to the live bytes now (to measure the peak of one phase).
void reset_peak_bytes(MemorySpace space);
/// Bytes a new allocation in `space` can have now: the host's MemAvailable (/proc/meminfo), the
/// device's free memory (cudaMemGetInfo). 0 when it cannot be told (no /proc, no device).
std::size_t available_bytes(MemorySpace space);

enum class MirrorMode { separate, alias };
void set_mirror_mode(MirrorMode m);
MirrorMode mirror_mode();

template <class T>
class Array {
  // Elements are moved with memcpy/cudaMemcpy: plain data only. Eigen's fixed-size matrices are
  // not formally trivially copyable (user-provided copy constructor) but are plain arrays of
  // scalars with a trivial destructor, which is what matters here.
  static_assert(std::is_trivially_destructible_v<T> && std::is_standard_layout_v<T>,
                "Array holds plain data only");

 public:
  Array() = default;
  Array(MemorySpace space, Index n, std::string label = {})
      : space_(space), n_(n), label_(std::move(label)) {
    if (n < 0) throw std::invalid_argument("Array '" + label_ + "': negative size");
    if (n > 0) {
      ptr_ = static_cast<T*>(allocate(space, sizeof(T) * std::size_t(n)));
      fill_bytes_zero(space, ptr_, sizeof(T) * std::size_t(n));
    }
  }
  ~Array() { release(); }
  Array(const Array&) = delete;
  Array& operator=(const Array&) = delete;
  Array(Array&& o) noexcept { swap(o); }
  Array& operator=(Array&& o) noexcept {
    if (this != &o) {
      release();
      swap(o);
    }
    return *this;
  }

  View<T> view() { return {ptr_, n_}; }
  View<const T> view() const { return {ptr_, n_}; }
  Index size() const { return n_; }
  MemorySpace space() const { return space_; }
  const std::string& label() const { return label_; }
  bool owns() const { return owning_; }
  T* data() { return ptr_; }
  const T* data() const { return ptr_; }

  /// Element access on the host only (throws for device arrays: use a mirror).
  T& host(Index i) {
    check_host();
    return ptr_[i];
  }
  const T& host(Index i) const {
    check_host();
    return ptr_[i];
  }

 private:
  void check_host() const {
    if (space_ != MemorySpace::host)
      throw std::logic_error("Array '" + label_ + "': host access to device memory");
  }
  void release() noexcept {
    if (ptr_ && owning_) deallocate(space_, ptr_, sizeof(T) * std::size_t(n_));
    ptr_ = nullptr;
    n_ = 0;
  }
  void swap(Array& o) noexcept {
    std::swap(space_, o.space_);
    std::swap(ptr_, o.ptr_);
    std::swap(n_, o.n_);
    std::swap(label_, o.label_);
    std::swap(owning_, o.owning_);
  }
  template <class U>
  friend Array<U> alias_host(Array<U>& a);

  MemorySpace space_ = MemorySpace::host;
  T* ptr_ = nullptr;
  Index n_ = 0;
  std::string label_;
  bool owning_ = true;
};

/// Bytes an array holds (0 for a non-owning mirror: its owner counts them).
template <class T>
std::size_t bytes_of(const Array<T>& a) {
  return a.owns() ? sizeof(T) * std::size_t(a.size()) : 0;
}

/// One entry of what a stepper holds (SolidStepper::memory_use, PoreWater::memory_use): the
/// physics it serves ("particles", "solid", "contact", "loads", "pore water", "PPE", ...), what
/// it is (a field's name, an array's label) and its bytes. `geosph check` sums them by physics.
struct MemoryPart {
  std::string physics, what;
  std::size_t bytes = 0;
};

/// Copy all of src into dst (same size, any spaces).
template <class T>
void deep_copy(Array<T>& dst, const Array<T>& src) {
  if (dst.size() != src.size())
    throw std::invalid_argument("deep_copy '" + src.label() + "' -> '" + dst.label() +
                                "': sizes differ");
  if (dst.data() == src.data()) return;  // aliased mirror
  copy_bytes(dst.space(), dst.data(), src.space(), src.data(), sizeof(T) * std::size_t(src.size()));
}

template <class U>
Array<U> alias_host(Array<U>& a) {
  Array<U> m;
  m.space_ = MemorySpace::host;
  m.ptr_ = a.ptr_;
  m.n_ = a.n_;
  m.label_ = a.label_ + "(host mirror)";
  m.owning_ = false;
  return m;
}

/// A host array for `a`, not yet filled: call deep_copy. Aliases `a` only for host arrays in
/// MirrorMode::alias.
template <class T>
Array<T> create_host_mirror(Array<T>& a) {
  if (a.space() == MemorySpace::host && mirror_mode() == MirrorMode::alias) return alias_host(a);
  return Array<T>(MemorySpace::host, a.size(), a.label() + "(host mirror)");
}

/// Mirror and copy in one step (for output, tests).
template <class T>
Array<T> to_host(Array<T>& a) {
  Array<T> m = create_host_mirror(a);
  deep_copy(m, a);
  return m;
}

}  // namespace geosph::exec
