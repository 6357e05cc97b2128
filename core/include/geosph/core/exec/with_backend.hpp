#pragma once
// Run-time backend choice -> compile-time space: f(Serial{}), f(exec::OpenMP{}) or
// f(exec::Cuda{}). The Cuda branch only names templates that the *_cuda.cu files instantiate, so
// this header works in plain .cpp files.
#include <stdexcept>

#include "geosph/core/exec/spaces.hpp"

namespace geosph::exec {

template <class F>
auto with_backend(exec::Backend b, F&& f) {
  switch (b) {
    case exec::Backend::serial: return f(Serial{});
    case exec::Backend::openmp: return f(exec::OpenMP{});
    case exec::Backend::cuda:
#if defined(GEOSPH_HAVE_CUDA)
      return f(exec::Cuda{});
#else
      break;
#endif
  }
  throw std::logic_error("backend '" + exec::to_string(b) + "' is not in this build");
}

}  // namespace geosph::exec
