#include "device_memory.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/exec/cuda_check.hpp"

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

namespace {
__global__ void gather_words(std::uint32_t* dst, const std::uint32_t* src, const std::int32_t* indices, std::int64_t words,
                             std::int64_t per_element) {
  for (std::int64_t w = blockIdx.x * std::int64_t(blockDim.x) + threadIdx.x; w < words; w += std::int64_t(gridDim.x) * blockDim.x) {
    const std::int64_t k = w / per_element, c = w - k * per_element;
    dst[w] = src[std::int64_t(indices[k]) * per_element + c];
  }
}
}  // namespace

void device_gather(void* dst, const void* src, const std::int32_t* indices, std::int32_t n, std::size_t element_bytes) {
  const std::int64_t per = std::int64_t(element_bytes / 4), words = per * n;
  const int block = 256;
  const std::int64_t blocks = (words + block - 1) / block;
  gather_words<<<int(blocks < 65535 * 8 ? blocks : 65535 * 8), block>>>(static_cast<std::uint32_t*>(dst),
                                                                        static_cast<const std::uint32_t*>(src), indices, words, per);
  GEOSPH_CUDA_CHECK(cudaGetLastError());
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
