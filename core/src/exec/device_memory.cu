#include "device_memory.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/exec/cuda_check.hpp"
#include "geosph/core/exec/for_each.hpp"

namespace geosph::exec::cuda_detail {

void* device_malloc(std::size_t bytes) {
  void* p = nullptr;
  GEOSPH_CUDA_CHECK(cudaMalloc(&p, bytes));
  return p;
}

void device_free(void* p) noexcept { cudaFree(p); }

void device_copy(void* dst, const void* src, std::size_t bytes, CopyKind kind) {
  const cudaMemcpyKind k = kind == CopyKind::h2d   ? cudaMemcpyHostToDevice
                           : kind == CopyKind::d2h ? cudaMemcpyDeviceToHost
                                                   : cudaMemcpyDeviceToDevice;
  GEOSPH_CUDA_CHECK(cudaMemcpy(dst, src, bytes, k));
}

void device_zero(void* p, std::size_t bytes) { GEOSPH_CUDA_CHECK(cudaMemset(p, 0, bytes)); }

void device_gather(void* dst, const void* src, const std::int32_t* indices, std::int32_t n, std::size_t element_bytes) {
  // 4-byte words, one a thread, through exec::for_each's launch (its block size, grid and check).
  const std::int32_t per = std::int32_t(element_bytes / 4);
  auto* out = static_cast<std::uint32_t*>(dst);
  const auto* in = static_cast<const std::uint32_t*>(src);
  exec::for_each(Cuda{}, per * n, [=] __device__(Index w) {
    const Index k = w / per, c = w - k * per;
    out[w] = in[std::int64_t(indices[k]) * per + c];
  });
}

std::size_t device_free_bytes() noexcept {
  std::size_t free = 0, total = 0;
  if (cudaMemGetInfo(&free, &total) != cudaSuccess) {
    cudaGetLastError();
    return 0;
  }
  return free;
}

int device_count() noexcept {
  int n = 0;
  if (cudaGetDeviceCount(&n) != cudaSuccess) {
    cudaGetLastError();  // clear the sticky "no device" error
    return 0;
  }
  return n;
}

void set_device(int d) { GEOSPH_CUDA_CHECK(cudaSetDevice(d)); }

std::vector<std::string> describe_devices() {
  std::vector<std::string> out;
  const int n = device_count();
  for (int i = 0; i < n; ++i) {
    cudaDeviceProp p{};
    if (cudaGetDeviceProperties(&p, i) != cudaSuccess) continue;
    out.push_back(std::to_string(i) + ": " + p.name + ", sm_" + std::to_string(p.major) + std::to_string(p.minor) +
                  ", " + std::to_string(p.multiProcessorCount) + " SMs, " +
                  std::to_string(double(p.totalGlobalMem) / (1024.0 * 1024 * 1024)).substr(0, 5) + " GiB");
  }
  return out;
}

}  // namespace geosph::exec::cuda_detail

namespace geosph::exec {
void fence(Cuda) { GEOSPH_CUDA_CHECK(cudaDeviceSynchronize()); }
}  // namespace geosph::exec
