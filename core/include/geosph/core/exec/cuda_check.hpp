#pragma once
// Error checking for CUDA runtime calls: every call's status is checked, failures throw with the
// file, line and CUDA's own message.
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#define GEOSPH_CUDA_CHECK(expr)                                                                  \
  do {                                                                                           \
    cudaError_t geosph_err_ = (expr);                                                            \
    if (geosph_err_ != cudaSuccess)                                                              \
      throw std::runtime_error(std::string("CUDA error at ") + __FILE__ + ":" +                  \
                               std::to_string(__LINE__) + ": " + #expr + ": " +                 \
                               cudaGetErrorString(geosph_err_));                                 \
  } while (0)
