#pragma once
// CUDA runtime calls behind plain functions, so host translation units need no CUDA headers.
// Defined in device_memory.cu; present only in the CUDA build.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace geosph::exec::cuda_detail {
void* device_malloc(std::size_t bytes);
void device_free(void* p) noexcept;
enum class CopyKind { h2d, d2h, d2d };
void device_copy(void* dst, const void* src, std::size_t bytes, CopyKind kind);
void device_zero(void* p, std::size_t bytes);
/// exec::gather_bytes on the device (4-byte words, one thread a word; n * element_bytes / 4 < 2^31).
void device_gather(void* dst, const void* src, const std::int32_t* indices, std::int32_t n, std::size_t element_bytes);
int device_count() noexcept;
void set_device(int d);
/// Free bytes on the current device (cudaMemGetInfo), 0 if it cannot be asked.
std::size_t device_free_bytes() noexcept;
std::vector<std::string> describe_devices();
}  // namespace geosph::exec::cuda_detail
